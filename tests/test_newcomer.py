"""The newcomer path of README runs without a warning (issue 28): its Python
block (simulate, plot, save, tables), its sweep block and its rehearsal on
the virtual Aero 2, as written there, with every warning an error. A warning
on the first page a user reads would teach them to ignore warnings.

Two changes to what README writes, each to keep the test short, neither to a
setting that could warn: the sweep draws 1 sample per grid point instead of
20, and the placeholders of ``open_loop`` (``x0, u, dt``) get values."""

from __future__ import annotations

import re
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
README = (ROOT / "README.md").read_text()


def _python_block(after: str) -> str:
    """The first ```python block of README after the line ``after``."""
    start = README.index(after)
    m = re.compile(r"```python\n(.*?)```", re.S).search(README, start)
    assert m is not None, after
    return m.group(1)


def _run(code: str, cwd: Path, **names: object) -> dict:
    namespace: dict = dict(names)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        exec(compile(code, "README.md", "exec"), namespace)  # noqa: S102 (README's own code)
    return namespace


def test_the_python_path_warns_of_nothing(tmp_path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)  # it saves run.npz and mine.toml
    code = _python_block("## Using it from Python")
    assert "heli.simulate(s)" in code and "r.plot()" in code
    ns = _run(code, tmp_path, x0=np.zeros(4), u=np.full((10, 2), 5.0), dt=1e-3)
    assert ns["r"].status == "ok" and (tmp_path / "run.npz").exists() and (tmp_path / "mine.toml").exists()


def test_the_sweep_path_warns_of_nothing() -> None:
    code = _python_block("## Monte Carlo sweeps")
    assert "n=20" in code
    ns = _run(code.replace("n=20", "n=1"), ROOT)
    assert len(ns["df"]) == 3 and set(ns["df"]["status"]) == {"ok"}


def test_the_rehearsal_warns_of_nothing(tmp_path) -> None:
    line = next(ln for ln in README.splitlines() if ln.startswith("heli run") and "--clock simulated" in ln)
    args = line.split("#")[0].split()[1:]
    out = subprocess.run([sys.executable, "-W", "error", "-m", "heli.cli", *args], cwd=tmp_path,
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert "Warning" not in out.stderr, out.stderr
    assert list(tmp_path.glob("*.helilog"))
