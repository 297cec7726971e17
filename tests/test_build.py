"""The build is portable: no host-only instruction set is compiled in, and the
hot loops choose theirs at run time (crates/heli_core/src/integrate/kernels.rs)."""

from __future__ import annotations

import platform
import tomllib
from pathlib import Path

import heli

ROOT = Path(__file__).resolve().parents[1]


def test_build_info_names_the_selected_kernels() -> None:
    info = heli.build_info()
    assert info["version"] == heli.__version__
    assert info["kernels"] in {"avx512", "avx2", "baseline"}
    assert info["arch"] == {"AMD64": "x86_64", "arm64": "aarch64"}.get(platform.machine(), platform.machine())
    if info["arch"] != "x86_64":
        assert info["kernels"] == "baseline"  # only x86-64 has extra clones


def test_no_native_cpu_flags_in_the_build() -> None:
    """A wheel built with target-cpu=native dies with an illegal instruction
    on an older CPU: the repository must not set it anywhere cargo reads."""
    for cfg in [ROOT / ".cargo" / "config.toml", ROOT / ".cargo" / "config"]:
        assert not cfg.exists() or "target-cpu" not in cfg.read_text(), cfg
    wheel = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["cibuildwheel"]
    assert set(wheel["archs"]) == {"x86_64", "aarch64"}
