"""Each default is declared once, in the core, and documented there: the
Python sections take their defaults from ``_core.default_scenario()`` and
their meanings from the Rust doc comments (tools/scenario_keys.py writes
keys.json and docs/scenario.md's table from them, and this test checks both
are current), and ``help()`` of every section shows each field's meaning."""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys
from pathlib import Path

import pytest

import heli
from heli import _core
from heli.config.coerce import Section
from heli.config.defaults import CORE, default, meaning

ROOT = Path(__file__).resolve().parents[1]


def sections() -> dict[str, type]:
    """Every section class, by the dotted path of each place it is used."""
    out: dict[str, type] = {}

    def walk(node: Section, path: str) -> None:
        out[path] = type(node)
        for f in dataclasses.fields(node):  # type: ignore[arg-type]
            value = getattr(node, f.name)
            if isinstance(value, Section):
                walk(value, f"{path}.{f.name}" if path else f.name)
    walk(heli.Scenario(), "")
    return out


def _at(path: str):
    node = heli.Scenario()
    for key in path.split(".") if path else ():
        node = getattr(node, key)
    return node


def test_the_generated_files_are_current() -> None:
    out = subprocess.run([sys.executable, str(ROOT / "tools" / "scenario_keys.py"), "--check"],
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr


def test_every_key_has_a_meaning_from_the_core() -> None:
    core = json.loads(_core.default_scenario())
    keys = json.loads((ROOT / "python" / "heli" / "config" / "keys.json").read_text())

    def walk(table: dict, prefix: str = "") -> list[str]:
        return [k for key, v in table.items() for k in
                ([prefix + key] + (walk(v, f"{prefix}{key}.") if isinstance(v, dict) else []))]
    assert sorted(keys) == sorted(walk(core))
    assert [k for k, v in keys.items() if not v.strip()] == []


@pytest.mark.parametrize("path", list(sections()))
def test_every_section_holds_the_core_s_defaults_and_shows_their_meanings(path) -> None:
    """At every path, every value of a default scenario is the core's; the
    class's docstring (help()) and field metadata give the meaning at the
    path the class is declared for (its first use)."""
    cls, node = sections()[path], _at(path)
    own = next(p for p, c in sections().items() if c is cls) == path
    doc = cls.__doc__ or ""
    for f in dataclasses.fields(cls):
        where = f"{path}.{f.name}" if path else f.name
        value = getattr(node, f.name)
        if not isinstance(value, Section):
            assert value == default(where), where
        if own:
            assert f.metadata["meaning"] == meaning(where)
            assert f"{f.name} : " in doc and meaning(where)[:30] in " ".join(doc.split()), where


def test_no_section_states_a_default_of_its_own() -> None:
    """Every field's default is the core's marker in the source (replaced by
    the core's value), so no value is declared twice."""
    for path, cls in sections().items():
        for name, value in vars(cls).get("__dataclass_fields__", {}).items():
            assert value.default is not CORE, f"{path}.{name} kept the marker"
    src = (ROOT / "python" / "heli" / "config").glob("*.py")
    import re
    field = re.compile(r"^    [A-Za-z_]\w*: [^=\n]+ = (?!CORE$)(.+)$", re.M)
    found = {p.name: field.findall(p.read_text()) for p in src if p.name in
             ("plant.py", "signals.py", "control.py", "simulation.py", "scenario.py")}
    assert all(not v for v in found.values()), found
