"""The house's measures (issue 17, "one room per concept"): the largest source
file, the longest function (the Rust core, the bindings, and the Python
package), and in how many source files each default of the Scenario and each
metric name of the core's METRIC_TABLE is declared. Run from anywhere:

    python tools/house_counts.py [--root REPO]

``--root`` measures another checkout (e.g. main's, to compare before and
after). It reads files only: the defaults come from
``docs/scenario-defaults.json``, which tools/scenario_keys.py generates from
the core and tests/test_scenario_docs.py keeps current.

A default is "declared" in a file when a line there assigns its key (the last
part of its dotted path, case-insensitive) a literal of the same value:
``dt: 1e-4`` (a Rust struct literal), ``dt: float = 1e-4`` (a dataclass),
``"dt": 1e-4`` or ``dt=1e-4``; ``[0.6; 2]``, ``(0.6, 0.6)`` and
``(a, b) * 2`` are read as lists, a Rust enum's unit variant
(``Mode::Continuous``) as its snake_case name, ``PI`` / ``math.pi`` as pi, and
a Rust field serde renames (``big_lambda1`` for ``Lambda1``) by either name.
Values passed positionally (control/rbf.rs's ``NetworkConfig::grid(obs, 0.4)``) are not
seen: a count is a lower bound. A metric name is declared where it is written
as a string literal. Comments, docstrings, Rust ``#[cfg(test)]``
modules and the test directories are not sources. tests/test_house.py keeps
the limits with the scanner below: 400 lines a file (the core, the bindings
and the Python package), 60 a function (the core, the bindings, the
real-time loop and ``heli reproduce``).
"""

from __future__ import annotations

import argparse
import ast
import io
import json
import math
import re
import tokenize
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
#: The Rust sources the limits apply to: the core and the bindings.
RUST_DIRS = ("crates/heli_core/src", "crates/heli_py/src")
PYTHON_DIR = "python/heli"
#: ``heli reproduce``, whose functions keep the Rust sources' limit.
REPRODUCE_DIR = "python/heli/reproduce"
#: The default scenario, generated from the core (tools/scenario_keys.py).
DEFAULTS = "docs/scenario-defaults.json"


# --- Rust: comments and literals blanked, functions by brace matching -------

def _skip_string(src: str, i: int) -> int:
    """The index after the string literal whose opening quote is at i."""
    i += 1
    while i < len(src) and src[i] != '"':
        i += 2 if src[i] == "\\" else 1
    return i + 1


def _raw_string_end(src: str, i: int) -> int | None:
    """The index after a raw string r#"..."# starting at i (the r), or None."""
    m = re.compile(r'r(#*)"').match(src, i)
    if not m:
        return None
    end = src.find('"' + m.group(1), m.end())
    return len(src) if end < 0 else end + 1 + len(m.group(1))


_CHAR = re.compile(r"'(?:\\u\{[0-9a-fA-F]+\}|\\x[0-9a-fA-F]{2}|\\.|[^\\'\n])'")


def blank_rust(src: str, strings: bool = True) -> str:
    """``src`` with comments (and, if ``strings``, string and char literals'
    contents) replaced by spaces, newlines kept: line numbers and braces in
    code stay where they were, braces in comments and literals are gone."""
    out = list(src)

    def blank(a: int, b: int) -> None:
        for k in range(a, min(b, len(src))):
            if out[k] != "\n":
                out[k] = " "

    i = 0
    while i < len(src):
        c = src[i]
        if src.startswith("//", i):
            end = src.find("\n", i)
            end = len(src) if end < 0 else end
            blank(i, end)
            i = end
        elif src.startswith("/*", i):
            depth, j = 1, i + 2
            while j < len(src) and depth:
                if src.startswith("/*", j):
                    depth, j = depth + 1, j + 2
                elif src.startswith("*/", j):
                    depth, j = depth - 1, j + 2
                else:
                    j += 1
            blank(i, j)
            i = j
        elif c == "r" and (i == 0 or not (src[i - 1].isalnum() or src[i - 1] == "_")) \
                and (end := _raw_string_end(src, i)) is not None:
            if strings:
                blank(i + 1, end)
            i = end
        elif c == '"':
            end = _skip_string(src, i)
            if strings:
                blank(i + 1, end - 1)
            i = end
        elif c == "'" and (m := _CHAR.match(src, i)):
            if strings:
                blank(i + 1, m.end() - 1)
            i = m.end()
        else:
            i += 1
    return "".join(out)


@dataclass(frozen=True)
class Span:
    """A named stretch of a file: lines ``start`` to ``start + lines - 1``."""

    path: str
    name: str
    start: int
    lines: int


def _close(code: str, open_at: int) -> int:
    """The index of the brace closing the one at ``open_at`` (in blanked code)."""
    depth = 0
    for j in range(open_at, len(code)):
        if code[j] == "{":
            depth += 1
        elif code[j] == "}":
            depth -= 1
            if depth == 0:
                return j
    raise ValueError(f"unbalanced braces from offset {open_at}")


def _body_open(code: str, after: int) -> int | None:
    """The index of the ``{`` opening the body of the fn whose signature starts
    at ``after``; None for a declaration without a body (``;`` first, outside
    brackets: ``[f64; 2]`` in a signature is not its end)."""
    depth = 0
    for j in range(after, len(code)):
        ch = code[j]
        if ch in "([":
            depth += 1
        elif ch in ")]":
            depth -= 1
        elif depth == 0 and ch == "{":
            return j
        elif depth == 0 and ch == ";":
            return None
    return None


def rust_functions(src: str, path: str = "<string>") -> list[Span]:
    """Every ``fn`` with a body, measured from its ``fn`` line to the line of
    its closing brace (both included)."""
    code = blank_rust(src)
    spans = []
    for m in re.finditer(r"\bfn\s+([A-Za-z_]\w*)", code):
        open_at = _body_open(code, m.end())
        if open_at is None:
            continue
        start = code.count("\n", 0, m.start()) + 1
        end = code.count("\n", 0, _close(code, open_at)) + 1
        spans.append(Span(path, m.group(1), start, end - start + 1))
    return spans


def without_test_modules(src: str) -> str:
    """``src`` with its ``#[cfg(test)]`` items blanked (they are tests, not sources)."""
    code = blank_rust(src)
    out = list(src)
    for m in re.finditer(r"#\[cfg\(test\)\]", code):
        nxt = re.compile(r"\s*(?:pub(?:\([^)]*\))?\s+)?mod\s+\w+\s*([{;])").match(code, m.end())
        if not nxt:
            continue
        end = _close(code, nxt.start(1)) + 1 if nxt.group(1) == "{" else nxt.end()
        for k in range(m.start(), end):
            if out[k] != "\n":
                out[k] = " "
    return "".join(out)


# --- Python ------------------------------------------------------------------

def python_functions(src: str, path: str = "<string>") -> list[Span]:
    """Every function and method, from its ``def`` line to its last line, its
    docstring left out (as a Rust function's doc comment is: the limits are
    on code, and the numpydoc sections of a function grow with its
    parameters)."""
    spans = []

    def docstring_lines(f: ast.FunctionDef | ast.AsyncFunctionDef) -> int:
        first = f.body[0]
        if isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant) \
                and isinstance(first.value.value, str):
            assert first.end_lineno is not None
            return first.end_lineno - first.lineno + 1
        return 0

    def visit(node: ast.AST, prefix: str) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef)):
                name = prefix + child.name
                assert child.end_lineno is not None
                spans.append(Span(path, name, child.lineno,
                                  child.end_lineno - child.lineno + 1 - docstring_lines(child)))
                visit(child, name + ".")
            elif isinstance(child, ast.ClassDef):
                visit(child, prefix + child.name + ".")
            else:
                visit(child, prefix)

    visit(ast.parse(src), "")
    return spans


def _prose(node: ast.AST) -> bool:
    """A string literal of words (a message, a title, a quotation of the
    paper), not a key: its text has white space."""
    if isinstance(node, ast.JoinedStr):
        return any(_prose(v) for v in node.values)
    return isinstance(node, ast.Constant) and isinstance(node.value, str) and any(c.isspace() for c in node.value)


def python_code(src: str) -> str:
    """``src`` without comments, docstrings and prose strings (blanked, lines
    kept): a value quoted in a message or a title is not a declaration."""
    lines = src.splitlines(keepends=True)
    drop: list[tuple[int, int, int, int]] = []
    for tok in tokenize.generate_tokens(io.StringIO(src).readline):
        if tok.type == tokenize.COMMENT:
            drop.append((*tok.start, *tok.end))
    for node in ast.walk(ast.parse(src)):
        body = getattr(node, "body", None)
        if isinstance(body, list) and body and isinstance(body[0], ast.Expr) \
                and isinstance(body[0].value, ast.Constant) and isinstance(body[0].value.value, str):
            d = body[0]
            assert d.end_lineno is not None and d.end_col_offset is not None
            drop.append((d.lineno, d.col_offset, d.end_lineno, d.end_col_offset))
        if isinstance(node, (ast.Constant, ast.JoinedStr)) and _prose(node):
            assert node.end_lineno is not None and node.end_col_offset is not None
            drop.append((node.lineno, node.col_offset, node.end_lineno, node.end_col_offset))
    chars = [list(line) for line in lines]
    for r0, c0, r1, c1 in drop:
        for r in range(r0, r1 + 1):
            row = chars[r - 1]
            a = c0 if r == r0 else 0
            b = c1 if r == r1 else len(row)
            for k in range(a, b):
                if row[k] != "\n":
                    row[k] = " "
    return "".join("".join(row) for row in chars)


# --- the sources -------------------------------------------------------------

def rust_files(root: Path) -> list[Path]:
    return sorted(p for d in RUST_DIRS for p in (root / d).rglob("*.rs"))


def python_files(root: Path) -> list[Path]:
    return sorted((root / PYTHON_DIR).rglob("*.py"))


def declaration_sources(root: Path) -> dict[str, str]:
    """Every non-test source under crates/ and python/heli, comments (and Rust
    test modules, Python docstrings) blanked, keyed by its relative path."""
    out = {}
    for p in sorted((root / "crates").rglob("*.rs")):
        rel = p.relative_to(root).as_posix()
        if "/src/" in rel:
            out[rel] = blank_rust(without_test_modules(p.read_text()), strings=False)
    for p in python_files(root):
        out[p.relative_to(root).as_posix()] = python_code(p.read_text())
    return out


def longest(spans: list[Span]) -> Span:
    return max(spans, key=lambda s: (s.lines, s.path, s.name))


# --- literals ----------------------------------------------------------------

_NUMBER = re.compile(r"-?(?:\d[\d_]*)(?:\.\d[\d_]*|\.(?![\w.]))?(?:[eE][-+]?\d+)?(?:_?f64|_?f32|_?u64|_?usize|_?i64)?")


def _bracket_end(text: str, i: int) -> int:
    pairs = {"(": ")", "[": "]"}
    depth = 0
    for j in range(i, len(text)):
        if text[j] in pairs:
            depth += 1
        elif text[j] in ")]":
            depth -= 1
            if depth == 0:
                return j + 1
    return len(text)


def _split_top(text: str, sep: str) -> list[str]:
    parts, depth, cur = [], 0, ""
    for ch in text:
        if ch in "([":
            depth += 1
        elif ch in ")]":
            depth -= 1
        if ch == sep and depth == 0:
            parts.append(cur)
            cur = ""
        else:
            cur += ch
    parts.append(cur)
    return parts


def literal(text: str) -> Any:
    """The value of the literal that ``text`` starts with, or None: numbers,
    strings, booleans, lists ``[..]`` / ``(..)`` (with Rust's ``[v; n]`` and
    a trailing ``* n`` repetition)."""
    text = text.lstrip()
    if text[:1] in "([":
        end = _bracket_end(text, 0)
        inner = text[1:end - 1]
        if ";" in inner and text[0] == "[":
            head, count = _split_top(inner, ";")[:2]
            value, n = literal(head), literal(count)
            items = [value] * n if isinstance(n, int) and value is not None else None
        else:
            parts = [p for p in _split_top(inner, ",") if p.strip()]
            items = [literal(p) for p in parts]
            if any(v is None for v in items):
                return None
        rep = re.compile(r"\s*\*\s*(\d+)").match(text, end)
        return items * int(rep.group(1)) if items is not None and rep else items
    if m := re.match(r'"([^"\\]*)"|\'([^\'\\]*)\'', text):
        return m.group(1) if m.group(1) is not None else m.group(2)
    if m := re.match(r"(true|false|True|False)\b", text):
        return m.group(1).lower() == "true"
    if re.match(r"(?:std::f64::consts::PI|f64::consts::PI|math\.pi|np\.pi)\b", text):
        return math.pi
    if m := re.match(r"[A-Z]\w*::([A-Z]\w*)\b(?!\s*[({:])", text):  # a Rust enum's unit variant
        return re.sub(r"(?<!^)(?=[A-Z])", "_", m.group(1)).lower()  # as serde's snake_case names it
    if m := _NUMBER.match(text):
        raw = re.sub(r"_?(f64|f32|u64|usize|i64)$", "", m.group(0)).replace("_", "")
        return float(raw) if any(c in raw for c in ".eE") else int(raw)
    return None


def same(a: Any, b: Any) -> bool:
    """Whether two defaults are the same value (1 == 1.0; a list equals a
    scalar only if every entry is that scalar, as a broadcast declares it)."""
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    if isinstance(b, list) and not isinstance(a, list):
        return bool(b) and all(same(a, y) for y in b)
    if isinstance(a, bool) or isinstance(b, bool):
        return type(a) is type(b) and a == b
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return float(a) == float(b)
    return a == b


def leaves(tree: Any, path: str = "") -> Iterator[tuple[str, Any]]:
    """The scenario's (dotted path, value) leaves; lists of numbers are one leaf."""
    if isinstance(tree, dict):
        for k, v in tree.items():
            yield from leaves(v, f"{path}.{k}" if path else k)
    else:
        yield path, tree


def rust_names(sources: dict[str, str]) -> dict[str, set[str]]:
    """The Rust field names of the keys serde renames (``#[serde(rename =
    "Lambda1")] pub big_lambda1``): key -> fields."""
    out: dict[str, set[str]] = {}
    field = re.compile(r'#\[serde\(rename\s*=\s*"(\w+)"\)\]\s*(?:#\[[^\]]*\]\s*)*pub(?:\([^)]*\))?\s+(\w+)\s*:')
    for rel, text in sources.items():
        if rel.endswith(".rs"):
            for m in field.finditer(text):
                out.setdefault(m.group(1), set()).add(m.group(2))
    return out


def declared_in(key: str, value: Any, sources: dict[str, str], aliases: set[str] = frozenset(),
                lowered: dict[str, str] | None = None) -> list[str]:
    """The files where a line assigns ``key`` (or one of its ``aliases``, the
    Rust fields serde renames to it) a literal equal to ``value``
    (``lowered``: the sources in lower case, to pass over a file that never
    names the key without scanning it)."""
    spelled = sorted({key, *aliases})
    names = "|".join(re.escape(k) for k in spelled)
    pattern = re.compile(r"(?<![\w.])[\"']?(?:" + names + r")[\"']?\s*(?::[^=\n:]*?=(?!=)|:(?!:)|=(?!=))\s*",
                         re.IGNORECASE)
    found = []
    for rel, text in sources.items():
        if lowered is not None and not any(k.lower() in lowered[rel] for k in spelled):
            continue
        for m in pattern.finditer(text):
            got = literal(text[m.end():m.end() + 400])
            if got is not None and same(got, value):
                found.append(rel)
                break
    return found


def declarations(scenario: dict[str, Any], sources: dict[str, str]) -> list[tuple[str, Any, list[str]]]:
    """(dotted path, default, the files of ``sources`` declaring it) for
    every default of ``scenario``: by its key (``P11=500.0``, ``P11: f64``'s
    literal) or by its whole path (``"observer.P11": 500.0``)."""
    renamed = rust_names(sources)
    lowered = {rel: text.lower() for rel, text in sources.items()}
    out = []
    for path, value in leaves(scenario):
        key = path.rsplit(".", 1)[-1]
        out.append((path, value, declared_in(key, value, sources, renamed.get(key, set()) | {path}, lowered)))
    return out


def metric_names(root: Path) -> list[str]:
    """The names of the core's METRIC_TABLE, in order (a checkout from before
    the core's folders keeps the table in src/metrics.rs)."""
    src_dir = root / "crates/heli_core/src"
    table_file = src_dir / "simulator/metric_table.rs"
    src = (table_file if table_file.exists() else src_dir / "metrics.rs").read_text()
    table = src[src.index("pub const METRIC_TABLE"):]
    table = table[:table.index("];")]
    return re.findall(r'info\(\s*"(\w+)"', table)


def quoted_in(name: str, sources: dict[str, str]) -> list[str]:
    pattern = re.compile(r"[\"']" + re.escape(name) + r"[\"']")
    return [rel for rel, text in sources.items() if pattern.search(text)]


# --- the report --------------------------------------------------------------

def report(root: Path, scenario: dict[str, Any]) -> str:
    lines = []
    sizes = {p.relative_to(root).as_posix(): len(p.read_text().splitlines())
             for p in rust_files(root) + python_files(root)}
    for label, prefix in (("core", RUST_DIRS[0]), ("bindings", RUST_DIRS[1]), ("python", PYTHON_DIR)):
        mine = {k: v for k, v in sizes.items() if k.startswith(prefix)}
        top = max(mine, key=lambda k: (mine[k], k))
        lines.append(f"largest file ({label}): {top} {mine[top]} lines")
    for label, prefix in (("core", RUST_DIRS[0]), ("bindings", RUST_DIRS[1])):
        spans = [s for p in (root / prefix).rglob("*.rs")
                 for s in rust_functions(p.read_text(), p.relative_to(root).as_posix())]
        s = longest(spans)
        lines.append(f"longest fn ({label}): {s.path}:{s.start} {s.name} {s.lines} lines")
    spans = [s for p in python_files(root) for s in python_functions(p.read_text(), p.relative_to(root).as_posix())]
    s = longest(spans)
    lines.append(f"longest function (python): {s.path}:{s.start} {s.name} {s.lines} lines")
    s = longest([s for s in spans if s.path.startswith(REPRODUCE_DIR + "/")])
    lines.append(f"longest function (reproduce): {s.path}:{s.start} {s.name} {s.lines} lines")

    sources = declaration_sources(root)
    lines.append("")
    lines.append("defaults: files declaring the literal (path = value: count files)")
    counts = []
    for path, value, files in declarations(scenario, sources):
        counts.append(len(files))
        lines.append(f"  {path} = {json.dumps(value)}: {len(files)} {' '.join(files)}")
    lines.append("  " + _histogram(counts, "defaults"))
    lines.append("")
    lines.append("metric names: files writing the name as a string literal")
    counts = []
    for name in metric_names(root):
        files = quoted_in(name, sources)
        counts.append(len(files))
        lines.append(f"  {name}: {len(files)} {' '.join(files)}")
    lines.append("  " + _histogram(counts, "metric names"))
    return "\n".join(lines)


def _histogram(counts: list[int], what: str) -> str:
    by = {n: counts.count(n) for n in sorted(set(counts))}
    return f"{len(counts)} {what}; by number of files: " + ", ".join(f"{n}: {k}" for n, k in by.items())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--root", type=Path, default=ROOT, help="the checkout to measure")
    args = parser.parse_args()
    root = args.root.resolve()
    print(report(root, json.loads((root / DEFAULTS).read_text())))


if __name__ == "__main__":
    main()
