"""The build is portable: no host-only instruction set is compiled in, and the
hot loops choose theirs at run time (crates/heli_core/src/integrate/kernels.rs).
The extension reaches numpy's C API and heli's exception classes when it is
imported, not at its first array or error."""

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


#: Run in a process of its own: numpy's multiarray module is replaced by one
#: without its C API once heli is imported, then a run returns its arrays.
_API_AFTER_IMPORT = """
import sys, types, warnings
warnings.simplefilter("ignore")
import heli
scenario = heli.preset("case_b_proposed").with_({"simulation.t_end": 0.01})
real = sys.modules["numpy._core.multiarray"]
sys.modules["numpy._core.multiarray"] = types.ModuleType("numpy._core.multiarray")
try:
    print(heli.simulate(scenario).x.shape)
finally:
    sys.modules["numpy._core.multiarray"] = real
"""


def test_the_core_reaches_numpy_s_api_at_import() -> None:
    """The numpy crate fetches numpy's C API the first time the core makes an
    array and panics if that fails. A second Ctrl-C of `heli run`, pending
    during the summary's first array, made it fail (a PanicException, exit
    1, after the safe stop; found by python -m tools.probe). The core now
    fetches it as it is imported, so a later failure cannot reach it: here
    the API is made unreachable after the import, and a run still returns
    its arrays (before, "Failed to access NumPy array API capsule")."""
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-c", _API_AFTER_IMPORT], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0 and out.stdout.strip() == "(11, 4)", out.stderr[-2000:]


#: The same for the exception classes: heli.errors is replaced once heli is
#: imported, then the core raises a ConfigError.
_ERRORS_AFTER_IMPORT = """
import sys, types
import heli, heli._core as core
from heli.errors import ConfigError
real = sys.modules["heli.errors"]
sys.modules["heli.errors"] = types.ModuleType("heli.errors")
try:
    core.validate_scenario('{"simulation": {"dt": -1.0}}')
except ConfigError as e:
    print("ConfigError", e.field)
finally:
    sys.modules["heli.errors"] = real
"""


def test_the_core_reaches_its_exception_classes_at_import() -> None:
    """PyO3 imports an exception class of heli.errors the first time the core
    raises one; when that import failed, the process aborted ("panic in a
    destructor during cleanup"), with no safe stop. The core now imports
    them as it is imported: here heli.errors is made unreachable after the
    import, and the core's ConfigError still arrives as one."""
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-c", _ERRORS_AFTER_IMPORT], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0 and out.stdout.strip() == "ConfigError simulation.dt", (out.returncode,
                                                                                        out.stderr[-2000:])
