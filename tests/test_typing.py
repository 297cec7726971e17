"""The typed API is checked: the hand-written stub of the Rust extension
(python/heli/_core.pyi) matches the compiled module (mypy's stubtest), and
mypy passes on python/heli with the settings of pyproject.toml's [tool.mypy].

After a change to the bindings (crates/heli_py), rebuild, update the stub and
rerun: ``python -m mypy.stubtest heli._core`` (see docs/api.md)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
#: On one worker, in order: the package's mypy run leaves the cache that the
#: snippets' runs then read (0.6 s each warm, 6-9 s each cold beside it).
pytestmark = pytest.mark.xdist_group("test_typing")


def run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", *args], cwd=ROOT, capture_output=True, text=True)


def test_the_stub_matches_the_extension() -> None:
    # Over 10 s (about 16 s): stubtest imports the extension and type-checks
    # the stub against it with numpy's and the package's stubs.
    out = run("mypy.stubtest", "heli._core")
    assert out.returncode == 0, out.stdout + out.stderr


def test_mypy_passes_on_the_package() -> None:
    # About 10 s from a cold cache: mypy over the 134 modules of python/heli.
    out = run("mypy", "python/heli")
    assert out.returncode == 0, out.stdout + out.stderr


#: What a type checker sees a call of the public API return (mypy's reveal_type).
REVEALED = {
    "r.plot()": "matplotlib.figure.Figure",
    "r.plot(ax=axes)": "matplotlib.axes._axes.Axes",
    "r.to_xarray()": "xarray.core.dataset.Dataset",
    "heli.run_sweep(s, {}, keep='trajectories')": "xarray.core.dataset.Dataset",
    "heli.controller(s)": "heli._core.Controller",
    "heli.simulator(s)": "heli._core.Simulator",
}


def test_the_public_api_returns_precise_types(tmp_path) -> None:
    snippet = tmp_path / "use.py"
    lines = ["import heli", "from matplotlib.axes import Axes", "s = heli.preset('case_b_proposed')",
             "r = heli.simulate(s)", "axes: Axes = ...  # type: ignore[assignment]"]
    snippet.write_text("\n".join(lines + [f"reveal_type({call})" for call in REVEALED]) + "\n")
    out = run("mypy", str(snippet))
    revealed = [line.split('Revealed type is "', 1)[1].rstrip('"') for line in out.stdout.splitlines()
                if "Revealed type is" in line]
    assert revealed == list(REVEALED.values()), out.stdout


def test_the_optional_dependencies_types_are_annotated_by_name() -> None:
    # pandas and python-control ship no types here (pyproject's overrides): the annotations say them
    import inspect

    import heli
    from heli.sweep import frame_of

    assert inspect.signature(heli.Result.to_pandas).return_annotation == "pandas.DataFrame"
    assert inspect.signature(heli.to_control).return_annotation == "control.NonlinearIOSystem"
    assert inspect.signature(frame_of).return_annotation == "pandas.DataFrame"
    assert "pandas.DataFrame" in str(inspect.signature(heli.run_sweep).return_annotation)


def test_a_type_checker_reports_the_deprecated_and_misspelt_names(tmp_path) -> None:
    snippet = tmp_path / "old.py"
    snippet.write_text("import heli.config\nheli.config.Controller\nheli.config.ControllerConfig\n")
    out = run("mypy", str(snippet))
    errors = [line for line in out.stdout.splitlines() if ": error:" in line]
    assert len(errors) == 1 and "old.py:2:" in errors[0] and '"Controller"' in errors[0], out.stdout
