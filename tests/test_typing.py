"""The typed API is checked: the hand-written stub of the Rust extension
(python/heli/_core.pyi) matches the compiled module (mypy's stubtest), and
mypy passes on python/heli with the settings of pyproject.toml's [tool.mypy].

After a change to the bindings (crates/heli_py), rebuild, update the stub and
rerun: ``python -m mypy.stubtest heli._core`` (see docs/api.md)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", *args], cwd=ROOT, capture_output=True, text=True)


def test_the_stub_matches_the_extension() -> None:
    out = run("mypy.stubtest", "heli._core")
    assert out.returncode == 0, out.stdout + out.stderr


def test_mypy_passes_on_the_package() -> None:
    out = run("mypy", "python/heli")
    assert out.returncode == 0, out.stdout + out.stderr
