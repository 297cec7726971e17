"""The module graphs of the Rust crates and the Python package, built from
the sources as text (nothing is imported or compiled), and their import
cycles. tests/test_house.py keeps both acyclic. Run from anywhere:

    python tools/import_graph.py [--root REPO]

Python: a module is a file of ``python/heli`` (a package is its
``__init__.py``); an edge is every ``import`` or ``from ... import``
anywhere in the file (at module level, in a function, under
``TYPE_CHECKING``: a deferred import still ties the two modules), to the
module named, or to the submodule when the imported name is one.

Rust: a module is a file of a crate's ``src`` (``a.rs`` beside ``a/`` is the
module ``a``; ``lib.rs`` the crate); an edge is every path in code (comments,
strings and ``#[cfg(test)]`` modules left out) that starts ``crate::``,
``super::``, ``self::`` or a child module the file declares, to the longest
module that path names. A ``mod child;`` declaration alone is containment,
not an edge; ``pub use child::Name`` is one."""

from __future__ import annotations

import argparse
import ast
import importlib.util
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PYTHON_PACKAGE = "python/heli"
RUST_CRATES = ("crates/heli_core/src", "crates/heli_py/src")

Graph = dict[str, set[str]]


def _house():
    """tools/house_counts.py, for its Rust comment and test-module blanking."""
    if "house_counts" in sys.modules:
        return sys.modules["house_counts"]
    spec = importlib.util.spec_from_file_location("house_counts", Path(__file__).with_name("house_counts.py"))
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules["house_counts"] = module
    spec.loader.exec_module(module)
    return module


# --- Python -------------------------------------------------------------------

def _python_modules(package: Path) -> dict[str, Path]:
    """Dotted module name -> file, for every .py of the package (and a name
    for each compiled or stubbed module beside them, such as heli._core)."""
    base = package.parent
    out = {}
    for p in sorted(package.rglob("*.py")):
        parts = p.relative_to(base).with_suffix("").parts
        out[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = p
    for p in sorted(package.rglob("*.pyi")):
        out.setdefault(".".join(p.relative_to(base).with_suffix("").parts), p)
    return out


def _resolve(name: str, p: Path, node: ast.ImportFrom) -> str:
    if not node.level:
        return node.module or ""
    package = name if p.name == "__init__.py" else name.rpartition(".")[0]
    for _ in range(node.level - 1):
        package = package.rpartition(".")[0]
    return f"{package}.{node.module}" if node.module else package


def python_graph(root: Path = ROOT) -> Graph:
    modules = _python_modules(root / PYTHON_PACKAGE)
    graph: Graph = {m: set() for m in modules}
    for name, p in modules.items():
        if p.suffix != ".py":
            continue
        for node in ast.walk(ast.parse(p.read_text())):
            targets: list[str] = []
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = _resolve(name, p, node)
                targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in modules else base for a in node.names]
            for t in targets:
                while t and t not in modules:  # import a.b.c names the deepest module of the package
                    t = t.rpartition(".")[0]
                if t and t != name:
                    graph[name].add(t)
    return graph


# --- Rust ---------------------------------------------------------------------

_MOD = re.compile(r"^\s*(?:pub(?:\([^)]*\))?\s+)?mod\s+(\w+)\s*;", re.M)
_PATH = re.compile(r"(?<![\w:])((?:crate|super|self|[a-z_][a-z0-9_]*)(?:::[A-Za-z_]\w*)+)")
_USE_GROUP = re.compile(r"\buse\s+((?:crate|super|self|[a-z_]\w*)(?:::\w+)*)::\{([^;]*)\}\s*;", re.S)


def _rust_modules(src: Path) -> dict[str, Path]:
    out = {"crate": src / "lib.rs"}
    for p in sorted(src.rglob("*.rs")):
        rel = p.relative_to(src).with_suffix("").parts
        if rel == ("lib",):
            continue
        out["::".join(("crate",) + (rel[:-1] if rel[-1] == "mod" else rel))] = p
    return out


def _paths(code: str) -> list[tuple[int, str]]:
    """Every path in ``code`` with its offset, a ``use a::{b::C, d}`` group
    expanded."""
    found = [(m.start(), m.group(1)) for m in _PATH.finditer(code)]
    for m in _USE_GROUP.finditer(code):
        for item in re.split(r"[,\s{}]+", m.group(2)):
            if item and item not in ("self", "*"):
                found.append((m.start(), f"{m.group(1)}::{item}"))
    return found


def _absolute(path: str, here: str, children: set[str]) -> str | None:
    head, _, rest = path.partition("::")
    if head == "crate":
        return path
    if head == "self":
        return f"{here}::{rest}"
    if head == "super":
        parent = here.rpartition("::")[0] or "crate"
        return _absolute(rest, parent, set()) if rest.startswith(("super::", "self::")) else f"{parent}::{rest}"
    if head in children:
        return f"{here}::{path}"
    return None


_INLINE_MOD = re.compile(r"\bmod\s+(\w+)\s*\{")


def _inline_modules(code: str) -> list[tuple[int, int, str]]:
    """(start, end, name) of every inline ``mod name { ... }`` of ``code``
    (comments and strings blanked), by brace matching."""
    out = []
    for m in _INLINE_MOD.finditer(code):
        depth, i = 0, m.end() - 1
        for i in range(m.end() - 1, len(code)):
            depth += {"{": 1, "}": -1}.get(code[i], 0)
            if depth == 0:
                break
        out.append((m.start(), i, m.group(1)))
    return out


def _scope(name: str, at: int, inline: list[tuple[int, int, str]]) -> str:
    """The module a path at offset ``at`` is written in: the file's, or an
    inline module of it (whose ``super`` is the file's module)."""
    return "::".join([name, *(n for a, b, n in inline if a <= at < b)])


def rust_graph(src: Path) -> Graph:
    house = _house()
    modules = _rust_modules(src)
    graph: Graph = {m: set() for m in modules}
    for name, p in modules.items():
        code = house.blank_rust(house.without_test_modules(p.read_text()))
        children = set(_MOD.findall(code))
        inline = _inline_modules(code)
        for at, path in _paths(code):
            target = _absolute(path, _scope(name, at, inline), children)
            while target and target not in modules:
                target = target.rpartition("::")[0]
            if target and target != name:
                graph[name].add(target)
    return graph


# --- cycles -------------------------------------------------------------------

def cycles(graph: Graph) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan),
    each sorted, in order of their first module."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    sys.setrecursionlimit(max(sys.getrecursionlimit(), 10 * len(graph) + 100))
    for v in sorted(graph):
        if v not in index:
            visit(v)
    return sorted(out)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--root", type=Path, default=ROOT, help="the checkout to read")
    root = parser.parse_args().root.resolve()
    graphs = {PYTHON_PACKAGE: python_graph(root), **{c: rust_graph(root / c) for c in RUST_CRATES}}
    for label, graph in graphs.items():
        found = cycles(graph)
        edges = sum(len(v) for v in graph.values())
        print(f"{label}: {len(graph)} modules, {edges} imports, {len(found)} cycles")
        for c in found:
            print("  cycle: " + " <-> ".join(c))


if __name__ == "__main__":
    main()
