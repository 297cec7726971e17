"""The house keeps its rooms small and its arrows one way (issues 17, 27):
no Rust source of the core or the bindings and no Python file of the
package over MAX_FILE_LINES lines, no Rust function there over MAX_FN_LINES,
no function of the real-time loop's package over MAX_REALTIME_FN_LINES nor
of ``heli reproduce`` over MAX_FN_LINES; each float default of the core
declared once (in the Rust ``Default``), with a short list of named
exceptions; and no import cycle in the package or the crates. The scanners
are tools/house_counts.py's and tools/import_graph.py's (which print the
counts), each checked first on sources whose answer is known."""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT / "tests") not in sys.path:
    sys.path.insert(0, str(ROOT / "tests"))

from tool_modules import tool  # noqa: E402

#: The limits of issue 17's "done when", the function's tightened by issue 27:
#: a file a newcomer reads in one go, a function that fits on a screen.
MAX_FILE_LINES = 400
MAX_FN_LINES = 60
#: The real-time loop's functions: each period's steps are named, not inlined.
MAX_REALTIME_FN_LINES = 60
#: Python files over MAX_FILE_LINES when the package's check came in, each
#: split along its concepts since: the set stays empty.
PYTHON_FILES_OVER: set[str] = set()


house = tool("house_counts")

SYNTHETIC = '''\
/// A doc with a brace { and fn fake() { in it.
pub fn one(x: [f64; 2]) -> [f64; 2] {
    let s = "}}} fn not_a_fn() {";
    let c = '}';
    let r = r#"{ "quoted" }"#;
    x
}

trait T {
    fn declared(&self) -> f64;
    fn provided<'a>(&'a self, y: &'a str) -> &'a str {
        /* a } block /* nested { */ comment */
        y
    }
}

fn outer() {
    fn inner() {
        let _ = '\\'';
    }
    inner();
    if true {
        let v = vec![1, 2, 3];
    }
}
'''


def test_the_rust_scanner_measures_a_known_source() -> None:
    spans = {s.name: (s.start, s.lines) for s in house.rust_functions(SYNTHETIC)}
    # braces and "fn" in comments, strings, chars and raw strings are not code;
    # a declaration without a body is not a function; lifetimes are not chars
    assert spans == {"one": (2, 6), "provided": (11, 4), "outer": (17, 9), "inner": (18, 3)}, spans


def test_the_test_modules_are_not_sources() -> None:
    src = "fn a() {\n}\n#[cfg(test)]\nmod tests {\n    fn b() { let s = \"}\"; }\n}\nfn c() {}\n"
    blanked = house.without_test_modules(src)
    assert [s.name for s in house.rust_functions(blanked)] == ["a", "c"]
    assert blanked.count("\n") == src.count("\n")


def test_the_python_scanner_measures_a_known_source() -> None:
    src = "def f():\n    return 1\n\n\nclass C:\n    def m(self):\n        def g():\n            pass\n        return g\n"
    spans = {s.name: (s.start, s.lines) for s in house.python_functions(src)}
    assert spans == {"f": (1, 2), "C.m": (6, 4), "C.m.g": (7, 2)}, spans
    documented = 'def h(x):\n    """Twice x.\n\n    Parameters\n    ----------\n    x : int\n    """\n    return 2 * x\n'
    assert [(s.name, s.lines) for s in house.python_functions(documented)] == [("h", 2)]  # a docstring is not code


def test_the_counts_read_declarations_and_literals() -> None:
    assert house.literal("[0.6; 2],") == [0.6, 0.6]
    assert house.literal("(0.2, 0.25) * 2, width") == [0.2, 0.25, 0.2, 0.25]
    assert house.literal('"grid" # x') == "grid"
    assert house.literal("1e-4_f64") == 1e-4
    assert house.literal("ControllerKind::NoFaultCompensation,") == "no_fault_compensation"
    assert house.literal("std::f64::consts::PI }") == house.math.pi
    sources = {
        "a.rs": "Self { lam: [0.6; 2], tf: 10.0 }",
        "b.py": "    lam: _PerChannel = (0.6, 0.6)\n    Tf: float = 10.0",
        "c.py": "x = {'lam': 0.5}\nlam_min = 0.6",
    }
    assert house.declared_in("lam", [0.6, 0.6], sources) == ["a.rs", "b.py"]
    assert house.declared_in("Tf", 10.0, sources) == ["a.rs", "b.py"]
    renamed = {"r.rs": '#[serde(rename = "Lambda1")]\n    pub big_lambda1: f64,\n... big_lambda1: 15.0,'}
    assert house.rust_names(renamed) == {"Lambda1": {"big_lambda1"}}
    assert house.declared_in("Lambda1", 15.0, renamed, {"big_lambda1"}) == ["r.rs"]


def _rust_sources() -> list[Path]:
    files = house.rust_files(ROOT)
    assert len(files) > 20, "the scan found the sources"
    return files


def test_no_core_or_bindings_file_is_over_the_limit() -> None:
    long = {p.relative_to(ROOT).as_posix(): n for p in _rust_sources()
            if (n := len(p.read_text().splitlines())) > MAX_FILE_LINES}
    assert long == {}, f"split these along their concepts (at most {MAX_FILE_LINES} lines): {long}"


def test_no_core_or_bindings_function_is_over_the_limit() -> None:
    spans = [s for p in _rust_sources() for s in house.rust_functions(p.read_text(), p.relative_to(ROOT).as_posix())]
    assert len(spans) > 300, "the scan found the functions"
    long = [f"{s.path}:{s.start} {s.name} ({s.lines} lines)" for s in spans if s.lines > MAX_FN_LINES]
    assert long == [], f"split these into named steps (at most {MAX_FN_LINES} lines): {long}"


def test_no_python_function_is_over_the_limit() -> None:
    """The whole package, the real-time loop and ``heli reproduce`` among it."""
    files = house.python_files(ROOT)
    spans = [s for p in files for s in house.python_functions(p.read_text(), p.relative_to(ROOT).as_posix())]
    assert len(spans) > 800, "the scan found the functions"
    realtime = [s for s in spans if s.path.startswith("python/heli/realtime/")]
    assert len(realtime) > 50
    long = [f"{s.path}:{s.start} {s.name} ({s.lines} lines)" for s in spans
            if s.lines > (MAX_REALTIME_FN_LINES if s in realtime else MAX_FN_LINES)]
    assert long == [], f"split these into named steps (at most {MAX_FN_LINES} lines): {long}"


def test_no_python_file_is_over_the_limit() -> None:
    files = house.python_files(ROOT)
    assert len(files) > 50, "the scan found the package"
    long = {p.relative_to(ROOT).as_posix(): n for p in files
            if (n := len(p.read_text().splitlines())) > MAX_FILE_LINES}
    assert set(long) <= PYTHON_FILES_OVER, \
        f"split these along their concepts (at most {MAX_FILE_LINES} lines): {long}"


def test_no_reproduce_function_is_over_the_limit() -> None:
    files = sorted((ROOT / "python" / "heli" / "reproduce").rglob("*.py"))
    spans = [s for p in files for s in house.python_functions(p.read_text(), p.relative_to(ROOT).as_posix())]
    assert len(spans) > 150, "the scan found the functions"
    long = [f"{s.path}:{s.start} {s.name} ({s.lines} lines)" for s in spans if s.lines > MAX_FN_LINES]
    assert long == [], f"split these into named steps (at most {MAX_FN_LINES} lines): {long}"


# --- each default declared once (issue 27) ------------------------------------

#: Float defaults of the core that python/heli writes beside their key on
#: purpose, (file, key) -> why. At most MAX_RESTATED, none in two files.
RESTATED_ON_PURPOSE = {
    ("python/heli/identify/start.py", "theta0"): "the fit starts level, whatever plant it is given",
    ("python/heli/identify/start.py", "bias"): "the fit starts with no bias, whatever plant it is given",
    ("python/heli/identify/start.py", "Dq"): "the fit starts with no pivot friction",
    ("python/heli/config/presets.py", "Tf"): "Case 3.1 is the paper's fault at Tf = 10 s, named so",
    ("python/heli/config/experiments.py", "t_end"): "two experiments undo the base's 60 s",
    ("python/heli/config/experiments.py", "x0"): "the free decay starts level, not on the base's stop",
}
#: A key of another concept that shares a default's name and value.
SAME_NAME_ONLY = {
    ("python/heli/identify/formats.py", "offset"): "a recording column's offset, not the scenario's",
}
MAX_RESTATED = 10


def _float_default(value) -> bool:
    return isinstance(value, float) or (isinstance(value, list) and bool(value)
                                        and all(isinstance(v, float) for v in value))


def test_each_float_default_is_declared_once() -> None:
    import json

    scenario = json.loads((ROOT / house.DEFAULTS).read_text())
    python = {k: v for k, v in house.declaration_sources(ROOT).items() if k.startswith(house.PYTHON_DIR + "/")}
    restated = {(f, path.rsplit(".", 1)[-1]): path for path, value, files in house.declarations(scenario, python)
                if _float_default(value) for f in files}
    assert len(restated) < 40 and len(scenario) > 10, "the scan read the package"
    allowed = RESTATED_ON_PURPOSE | SAME_NAME_ONLY
    assert set(restated) - set(allowed) == set(), \
        f"take these from the core's defaults (or the Python dataclass), not a literal: {restated}"
    assert set(allowed) <= set(restated), "an exception no longer needed: remove it"
    assert len(RESTATED_ON_PURPOSE) <= MAX_RESTATED
    by_key: dict[str, set[str]] = {}
    for f, key in restated:
        by_key.setdefault(key, set()).add(f)
    assert {k: fs for k, fs in by_key.items() if len(fs) > 1} == {}


def test_the_declaration_scan_sees_keys_paths_and_skips_prose() -> None:
    src = {"a.py": 'x = {"observer.P11": 500.0}\n', "b.py": 'msg = f"P11 = 500.0 here"\nP11 = 500.0\n',
           "c.py": 'title = "with P11 = 500.0"\n'}
    code = {k: house.python_code(v) for k, v in src.items()}
    found = house.declarations({"observer": {"P11": 500.0, "P12": 1.0}}, code)
    assert found == [("observer.P11", 500.0, ["a.py", "b.py"]), ("observer.P12", 1.0, [])]


# --- no import cycle (issue 27) -------------------------------------------------

graphs = tool("import_graph")


def _write(root: Path, files: dict[str, str]) -> None:
    for rel, text in files.items():
        (root / rel).parent.mkdir(parents=True, exist_ok=True)
        (root / rel).write_text(text)


def test_the_graph_scanner_finds_known_cycles(tmp_path) -> None:
    _write(tmp_path / "python", {
        "heli/__init__.py": "from .a import f\n",
        "heli/a.py": "def f():\n    from .b import g  # deferred: still an edge\n",
        "heli/b.py": "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from heli.a import f\n",
        "heli/c.py": "from . import a, _core\nimport heli.d.e\n",
        "heli/_core.pyi": "", "heli/d/__init__.py": "", "heli/d/e.py": "from .. import c\n",
    })
    g = graphs.python_graph(tmp_path)
    assert g["heli.c"] == {"heli.a", "heli._core", "heli.d.e"} and g["heli.d.e"] == {"heli.c"}
    assert graphs.cycles(g) == [["heli.a", "heli.b"], ["heli.c", "heli.d.e"]]
    src = tmp_path / "src"
    _write(src, {
        "lib.rs": "pub mod m;\npub mod n;\npub use m::Thing;\n",
        "m.rs": "mod inner;\npub use inner::Thing;\n/// crate::n::X in a comment\nmod sealed {\n"
                "    impl super::Sealed for () {}\n}\n#[cfg(test)]\nmod tests {\n    use crate::n::Y;\n}\n",
        "m/inner.rs": "use super::super::n::Z;\npub struct Thing;\n",
        "n.rs": "use crate::{m::Thing, Other};\nfn f() { let _ = \"crate::m\"; }\n",
    })
    r = graphs.rust_graph(src)
    assert r["crate::m"] == {"crate::m::inner"} and r["crate::m::inner"] == {"crate::n"}
    assert r["crate::n"] == {"crate::m", "crate"} and r["crate"] == {"crate::m"}
    assert graphs.cycles(r) == [["crate", "crate::m", "crate::m::inner", "crate::n"]]


def test_no_import_cycle_in_the_package_or_the_crates() -> None:
    found = {"python/heli": graphs.cycles(graphs.python_graph(ROOT))}
    for crate in graphs.RUST_CRATES:
        g = graphs.rust_graph(ROOT / crate)
        assert len(g) > 5 and sum(map(len, g.values())) > 10, "the scan found the modules and their paths"
        found[crate] = graphs.cycles(g)
    assert found == {k: [] for k in found}, found
