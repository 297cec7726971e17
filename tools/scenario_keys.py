"""The scenario's keys, their defaults and their meanings, read from the
core: the meanings from the doc comments of the Rust configuration structs
(``crates/heli_core/src``, every ``pub struct`` that serde reads), the
defaults from ``heli._core.default_scenario()``. Run from the repository root:

    python tools/scenario_keys.py          # writes the two files below
    python tools/scenario_keys.py --check  # exit 1 if either is stale

It writes ``python/heli/config/keys.json`` (dotted key -> meaning, which the
Python dataclasses show in ``help()``), the generated block of
``docs/scenario.md`` (between its ``<!-- keys -->`` markers: every key with
its default and meaning) and ``docs/scenario-defaults.json`` (the default
scenario whole). tests/test_scenario_docs.py runs ``--check``."""

from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "crates" / "heli_core" / "src"
KEYS = ROOT / "python" / "heli" / "config" / "keys.json"
DOC = ROOT / "docs" / "scenario.md"
#: The default scenario as JSON, for the tools that read files only
#: (tools/house_counts.py) and for users who want it whole.
DEFAULTS = ROOT / "docs" / "scenario-defaults.json"
BEGIN, END = "<!-- keys -->", "<!-- /keys -->"

_STRUCT = re.compile(r"pub struct (\w+)\s*\{")
_ENUM = re.compile(r"pub enum (\w+)\s*\{")
_VARIANT = re.compile(r"^\s*([A-Z]\w*)\s*,?\s*$")
_FIELD = re.compile(r"^\s*pub (\w+):\s*([^,]+),\s*$")
_RENAME = re.compile(r'#\[serde\(rename\s*=\s*"(\w+)"\)\]')


def structs(src: Path = SRC) -> dict[str, list[tuple[str, str, str]]]:
    """Struct name -> [(key as serde spells it, Rust type, doc comment)]."""
    out: dict[str, list[tuple[str, str, str]]] = {}
    for path in sorted(src.rglob("*.rs")):
        lines = path.read_text().splitlines()
        for i, line in enumerate(lines):
            m = _STRUCT.search(line)
            if not m or line.lstrip().startswith("//"):
                continue
            fields, doc, rename, shared = [], [], None, ""
            for body in lines[i + 1:]:
                stripped = body.strip()
                if stripped.startswith("}"):
                    break
                if stripped.startswith("///"):
                    doc.append(stripped[3:].strip())
                elif (r := _RENAME.search(stripped)) is not None:
                    rename = r.group(1)
                elif (f := _FIELD.match(body)) is not None:
                    # a field declared on the next line after another, with no
                    # doc of its own, shares that one's ("rtol" and "atol")
                    shared = " ".join(doc) if doc else shared
                    fields.append((rename or f.group(1), f.group(2).strip(), shared))
                    doc, rename = [], None
                elif not stripped.startswith("#["):
                    doc, rename, shared = [], None, ""
            out.setdefault(m.group(1), fields)
    return out


def _snake(name: str) -> str:
    return re.sub(r"(?<!^)([A-Z])", r"_\1", name).lower()


def enums(src: Path = SRC) -> dict[str, list[str]]:
    """Enum name -> its variants as serde spells them (snake case, or a
    variant's own rename)."""
    out: dict[str, list[str]] = {}
    for path in sorted(src.rglob("*.rs")):
        lines = path.read_text().splitlines()
        for i, line in enumerate(lines):
            m = _ENUM.search(line)
            if not m or line.lstrip().startswith("//"):
                continue
            variants, rename = [], None
            for body in lines[i + 1:]:
                stripped = body.strip()
                if stripped.startswith("}"):
                    break
                if (r := _RENAME.search(stripped)) is not None:
                    rename = r.group(1)
                elif (v := _VARIANT.match(body)) is not None:
                    variants.append(rename or _snake(v.group(1)))
                    rename = None
            out.setdefault(m.group(1), variants)
    return out


def keys(default: dict, table: dict[str, list[tuple[str, str, str]]], root: str = "Scenario",
         prefix: str = "") -> dict[str, str]:
    """Dotted key -> meaning for every key of ``default`` (sections too),
    following the struct ``root`` and the structs its fields hold."""
    fields = {key: (ty, doc) for key, ty, doc in table[root]}
    options = enums()
    missing = set(default) - set(fields)
    if missing:
        raise SystemExit(f"{root}: keys with no Rust field: {sorted(missing)}")
    out = {}
    for key, value in default.items():
        ty, doc = fields[key]
        if ty in options:
            doc = f"{doc} One of: {', '.join(repr(v) for v in options[ty])}.".strip()
        out[prefix + key] = doc
        if isinstance(value, dict):
            out.update(keys(value, table, ty, f"{prefix}{key}."))
    return out


def block(default: dict, meanings: dict[str, str]) -> str:
    """The generated part of docs/scenario.md: a table per section."""
    out = [BEGIN, "", "Every key, its default and its meaning, generated from the core by",
           "`python tools/scenario_keys.py` (the defaults are the Rust `Default`s, the meanings",
           "their doc comments).", ""]

    def section(name: str, table: dict) -> None:
        rows = [(k, v) for k, v in table.items() if not isinstance(v, dict)]
        if rows:
            out.extend([f"### `[{name}]`" if name else "### top level", "",
                        "| key | default | meaning |", "|---|---|---|"])
            for k, v in rows:
                path = f"{name}.{k}" if name else k
                text = meanings[path].replace("|", "\\|")
                out.append(f"| `{k}` | `{json.dumps(v)}` | {text} |")
            out.append("")
        for k, v in table.items():
            if isinstance(v, dict):
                section(f"{name}.{k}" if name else k, v)

    section("", default)
    out.append(END)
    return "\n".join(out)


def _core_module():
    """The compiled core alone, without the package (whose configuration
    reads the keys.json that this tool writes)."""
    import importlib.machinery
    import importlib.util

    spec = importlib.util.find_spec("heli")
    assert spec is not None and spec.submodule_search_locations, "heli is not installed"
    for folder in spec.submodule_search_locations:
        for path in Path(folder).glob("_core*.so"):
            loader = importlib.machinery.ExtensionFileLoader("heli._core", str(path))
            core = importlib.util.spec_from_loader("heli._core", loader)
            assert core is not None
            module = importlib.util.module_from_spec(core)
            loader.exec_module(module)
            return module
    raise SystemExit("heli's compiled core (heli/_core*.so) is not found: pip install . first")


def generated() -> tuple[str, str, str]:
    """(keys.json, docs/scenario.md, docs/scenario-defaults.json) texts as
    the core has them now."""
    default = json.loads(_core_module().default_scenario())
    meanings = keys(default, structs())
    doc = DOC.read_text()
    if BEGIN not in doc or END not in doc:
        raise SystemExit(f"{DOC} has no {BEGIN} ... {END} block")
    head, rest = doc.split(BEGIN, 1)
    tail = rest.split(END, 1)[1]
    return (json.dumps(meanings, indent=1) + "\n", head + block(default, meanings) + tail,
            json.dumps(default, indent=1) + "\n")


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--check", action="store_true", help="exit 1 if a generated file is stale")
    args = p.parse_args()
    files = dict(zip((KEYS, DOC, DEFAULTS), generated()))
    stale = [path for path, text in files.items() if not path.exists() or path.read_text() != text]
    if args.check:
        for path in stale:
            print(f"stale: {path.relative_to(ROOT)} (run python tools/scenario_keys.py)")
        return 1 if stale else 0
    for path, text in files.items():
        path.write_text(text)
    print("wrote " + ", ".join(str(path.relative_to(ROOT)) for path in files))
    return 0


if __name__ == "__main__":
    sys.exit(main())
