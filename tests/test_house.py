"""The house keeps its rooms small (issue 17): no Rust source of the core or
the bindings and no Python file of the package over MAX_FILE_LINES lines, no
Rust function there over MAX_FN_LINES, no function of the real-time loop's
package over MAX_REALTIME_FN_LINES nor of ``heli reproduce`` over
MAX_FN_LINES. The scanner is tools/house_counts.py's (the tool that prints
the counts); it is checked first on sources whose answer is known."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: The limits of issue 17's "done when", the function's tightened by issue 27:
#: a file a newcomer reads in one go, a function that fits on a screen.
MAX_FILE_LINES = 400
MAX_FN_LINES = 60
#: The real-time loop's functions: each period's steps are named, not inlined.
MAX_REALTIME_FN_LINES = 60
#: Python files over MAX_FILE_LINES when the package's check came in, each to
#: be split along its concepts: the set may shrink, never grow.
PYTHON_FILES_OVER = {"python/heli/realtime/loop.py"}


def _tool():
    spec = importlib.util.spec_from_file_location("house_counts", ROOT / "tools" / "house_counts.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules["house_counts"] = module  # dataclasses look their module up
    spec.loader.exec_module(module)
    return module


house = _tool()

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


def test_no_realtime_function_is_over_the_limit() -> None:
    files = sorted((ROOT / "python" / "heli" / "realtime").glob("*.py"))
    spans = [s for p in files for s in house.python_functions(p.read_text(), p.name)]
    long = [f"{s.path}:{s.start} {s.name} ({s.lines} lines)" for s in spans if s.lines > MAX_REALTIME_FN_LINES]
    assert long == [], long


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
