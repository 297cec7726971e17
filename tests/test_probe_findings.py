"""What the full probe of 18 Dec 2026 found (BENCHMARKS.md, "Probes"), each
fixed: a result whose metric is an integer too large for a float, a sweep
table whose run that ran holds an infinite parameter, and a NetCDF save
under a file-size limit (HDF5 crashed the interpreter as it exited)."""

from __future__ import annotations

import io
import json
import math
import subprocess
import sys
import zipfile

import numpy as np
import pytest

import heli
import heli.sweep as hs
from heli.errors import ConfigError, FileError

TINY = {"simulation.t_end": 0.05, "fault.Tf": 0.02, "simulation.record_dt": 0.01, "rbf.nodes": 55,
        "rbf.observer.layout": "diagonal", "rbf.controller.layout": "diagonal"}


@pytest.mark.parametrize("value", [10**400, -10**400, [10**400, 0.0]])
def test_a_metric_too_large_for_a_float_is_refused(tmp_path, value) -> None:
    path = tmp_path / "r.npz"
    heli.simulate(heli.preset("case_b_proposed").with_(TINY)).save(path)
    with zipfile.ZipFile(path) as z:
        members = {n: z.read(n) for n in z.namelist()}
    meta = json.loads(str(np.load(io.BytesIO(members["meta.npy"]))))
    meta["metrics"]["peak_u" if isinstance(value, list) else "lambda_hat_final"] = value
    f = io.BytesIO()
    np.save(f, np.array(json.dumps(meta)))
    with zipfile.ZipFile(path, "w") as z:
        for name, data in {**members, "meta.npy": f.getvalue()}.items():
            z.writestr(name, data)
    with pytest.raises(FileError, match="metric"):
        heli.load_result(path)


@pytest.fixture(scope="module")
def table():
    return hs.sweep(heli.preset("case_b_proposed").with_(TINY), {"observer.r1": [0.8, math.inf, 0.5]})


def test_only_a_refused_run_may_hold_an_infinite_parameter(tmp_path, table) -> None:
    from heli.sweep.storage import _save_parquet

    assert table["status"].tolist() == ["ok", "invalid", "ok"]
    hs.save(table, tmp_path / "own.parquet")  # heli's own: the refused run keeps its value
    assert hs.load(tmp_path / "own.parquet").equals(table)
    crafted = table.copy()
    crafted.attrs = dict(table.attrs)
    crafted.loc[0, "observer.r1"] = -math.inf
    _save_parquet(crafted, tmp_path / "crafted.parquet")  # a valid digest, as a crafted file has
    with pytest.raises(FileError, match="infinite parameters observer.r1"):
        hs.load(tmp_path / "crafted.parquet")
    with pytest.raises(ConfigError, match="not a table of sweep results"):
        hs.save(crafted, tmp_path / "again.parquet")


def test_a_netcdf_save_under_a_file_size_limit_is_a_file_error(tmp_path) -> None:
    code = f"""
import resource, signal, warnings
warnings.simplefilter("ignore")
import heli, heli.sweep as hs
from heli.errors import FileError
data = hs.sweep(heli.preset("case_b_proposed").with_({TINY!r}), {{"observer.r1": [0.8, 0.5]}}, keep="trajectories")
signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
resource.setrlimit(resource.RLIMIT_FSIZE, (4096, resource.RLIM_INFINITY))
try:
    hs.save(data, {str(tmp_path / "t.nc")!r})
except FileError as e:
    print("FileError", "File too large" in str(e))
"""
    out = subprocess.run([sys.executable, "-c", code], check=False, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.split() == ["FileError", "True"], out.stdout + out.stderr[-1000:]
    assert list(tmp_path.iterdir()) == []
