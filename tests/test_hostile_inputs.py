"""Robustness rules 5 and 6 (issue 29), walked over every public loader.

5. A loader reads regular files only, of a bounded size, and checks sizes,
   declared shapes, nesting depth and number length before it allocates: a
   FIFO, a device, a directory, a file over the limit, TOML or JSON nested
   1000 deep or holding a 5000-digit integer, an .npz member declaring more
   than it holds, a zip bomb, a NetCDF or Zarr store declaring 6 GB: each a
   FileError or ConfigError naming the file, never a hang, a MemoryError, a
   RecursionError or a ValueError.
6. What loads is checked against what its writer promises: a result's
   metrics are the core's table, each of its kind, its outcome consistent
   with them and its trajectories finite; a log's column names are names and
   its rows finite; a sweep table is heli's (a foreign one only when asked)."""

from __future__ import annotations

import io
import json
import math
import zipfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import heli
import heli.sweep as hs
from heli.errors import ConfigError, FileError, HeliError
from heli.io.loading import MAX_DEPTH, MAX_DIGITS, MAX_TEXT_BYTES
from heli.realtime.log import MAX_LOG_BYTES
from heli.run.result import MAX_RESULT_BYTES
from heli.run.units import METRIC_TABLE
from heli.sweep.storage import MAX_SWEEP_BYTES
from special_files import LOADERS, device, fifo, no_hang, sparse, validate_twin

#: One pytest-xdist worker (pyproject.toml: -n auto --dist loadgroup) takes
#: every test of this file, so that its module-scoped runs are made once.
pytestmark = pytest.mark.xdist_group("test_hostile_inputs")

TINY = {"simulation.t_end": 0.05, "fault.Tf": 0.02, "simulation.record_dt": 0.01, "rbf.nodes": 55,
        "rbf.observer.layout": "diagonal", "rbf.controller.layout": "diagonal"}
#: Each loader's size limit.
LIMITS = {".toml": MAX_TEXT_BYTES, ".npz": MAX_RESULT_BYTES, ".helilog": MAX_LOG_BYTES,
          ".parquet": MAX_SWEEP_BYTES, ".nc": MAX_SWEEP_BYTES}


def refused(call, path: Path, *, kinds=(FileError, ConfigError)) -> HeliError:
    """The error ``call(path)`` raises, checked to be one of ``kinds`` naming the file."""
    with no_hang(), pytest.raises(kinds) as e:
        call(path)
    assert str(path) in str(e.value) or path.name in str(e.value), str(e.value)
    return e.value


# -- 5. not a regular file, or too large ---------------------------------------------------------

@pytest.mark.parametrize("kind", ["fifo", "zero", "directory", "link to /dev/zero"])
@pytest.mark.parametrize("loader", list(LOADERS))
def test_every_loader_reads_regular_files_only(tmp_path, loader, kind) -> None:
    suffix, call = LOADERS[loader]
    if kind == "fifo":
        path = fifo(tmp_path, suffix)
    elif kind == "zero":
        path = device(tmp_path, "zero", suffix)
    elif kind == "directory":
        (path := tmp_path / f"dir{suffix}").mkdir()
    else:
        (path := tmp_path / f"link{suffix}").symlink_to("/dev/zero")
    e = refused(call, path)
    assert "not a" in str(e) and "(a regular file)" in str(e), str(e)


@pytest.mark.parametrize("loader", list(LOADERS))
def test_every_loader_refuses_a_file_over_its_limit(tmp_path, loader) -> None:
    suffix, call = LOADERS[loader]
    path = sparse(tmp_path, suffix, LIMITS[suffix] + 1)  # a hole: no disk used
    e = refused(call, path, kinds=FileError)
    assert f"{LIMITS[suffix] + 1} bytes" in str(e)


TOML_LOADERS = [name for name, (suffix, _) in LOADERS.items() if suffix == ".toml"]
BAD_TOML = {
    "nested 1000 deep": "a = " + "[" * 1000 + "]" * 1000 + "\n",
    "inline tables 1000 deep": "a = " + "{b = " * 1000 + "1" + "}" * 1000 + "\n",
    "nested just past the bound": "a = " + "[" * (MAX_DEPTH + 1) + "1" + "]" * (MAX_DEPTH + 1) + "\n",
    "a 5000-digit integer": "n = " + "7" * 5000 + "\n",
    "an integer just past the bound": "[fault]\nTf = " + "1" * (MAX_DIGITS + 1) + "\n",
}


@pytest.mark.parametrize("case", list(BAD_TOML))
@pytest.mark.parametrize("loader", TOML_LOADERS)
def test_toml_nesting_and_number_length_are_bounded(tmp_path, loader, case) -> None:
    path = tmp_path / "bad.toml"
    path.write_text(BAD_TOML[case])
    e = refused(LOADERS[loader][1], path, kinds=ConfigError)
    assert "nested deeper" in str(e) or "digits" in str(e), str(e)


@pytest.mark.parametrize("content", [
    "[" * 100_000 + "]" * 100_000, '{"sensors": ' + "[" * 70 + "]" * 70 + "}",
    '{"sensors": {"speed_unit": ' + "9" * 5000 + ', "current_lag": 0}}',
    '{"sensors": {"speed_unit": Infinity, "current_lag": 0}}', "\xff\xfe",
])
def test_the_identification_report_is_read_bounded(tmp_path, capsys, content) -> None:
    (tmp_path / "twin.identification.json").write_bytes(content.encode("utf-8", "surrogateescape")
                                                        if content != "\xff\xfe" else b"\xff\xfe")
    assert validate_twin(tmp_path) == 2
    err = capsys.readouterr().err
    assert err.startswith("heli: error: ") and "twin.identification.json" in err and err.count("\n") == 1


@pytest.mark.parametrize("make", [fifo, lambda d: device(d, "zero")], ids=["fifo", "zero"])
def test_the_identification_report_is_a_regular_file(tmp_path, capsys, make) -> None:
    made = make(tmp_path)
    made.rename(tmp_path / "twin.identification.json")
    with no_hang():
        assert validate_twin(tmp_path) == 2
    assert "(a regular file)" in capsys.readouterr().err


# -- 5. an .npz that declares more than it holds ---------------------------------------------------

@pytest.fixture(scope="module")
def saved(tmp_path_factory) -> tuple[Path, dict[str, bytes]]:
    path = tmp_path_factory.mktemp("result") / "r.npz"
    heli.simulate(heli.preset("case_b_proposed").with_(TINY)).save(path)
    with zipfile.ZipFile(path) as z:
        return path, {name: z.read(name) for name in z.namelist()}


def npz(path: Path, members: dict[str, bytes], compress: bool = True) -> Path:
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED if compress else zipfile.ZIP_STORED) as z:
        for name, data in members.items():
            z.writestr(name, data)
    return path


def npy_header(shape: tuple[int, ...], descr: str = "<f8") -> bytes:
    f = io.BytesIO()
    np.lib.format.write_array_header_1_0(f, {"descr": descr, "fortran_order": False, "shape": shape})
    return f.getvalue()


@pytest.mark.parametrize(("shape", "body"), [((2**40,), 64), ((2**62, 2**62), 64), ((10,), 79),
                                             ((10,), 81), ((0,), 8)])
def test_a_member_declaring_another_size_than_it_holds(saved, tmp_path, shape, body) -> None:
    _, members = saved
    bomb = npz(tmp_path / "bomb.npz", {**members, "x.npy": npy_header(shape) + bytes(body)})
    e = refused(heli.load_result, bomb, kinds=FileError)
    assert "x declares shape" in str(e) or "x is float64 of shape" in str(e), str(e)


def test_a_member_of_objects_is_never_unpickled(saved, tmp_path) -> None:
    _, members = saved
    bomb = npz(tmp_path / "pickle.npz", {**members, "x.npy": npy_header((1,), "|O") + b"\x80\x04N."})
    assert "dtype object" in str(refused(heli.load_result, bomb, kinds=FileError))


def test_a_zip_bomb_is_refused_before_it_is_inflated(saved, tmp_path, monkeypatch) -> None:
    """Members whose declared sizes sum past the limit (here lowered to 4 MB,
    so that the bomb is small to make: 64 MB of zeros in 64 kB)."""
    import heli.run.result as result

    monkeypatch.setattr(result, "MAX_RESULT_BYTES", 4 * 1024**2)
    _, members = saved
    zeros = npy_header((8 * 1024**2,)) + bytes(64 * 1024**2)
    bomb = npz(tmp_path / "zip-bomb.npz", {**members, "x.npy": zeros})
    assert bomb.stat().st_size < 1024**2
    assert "more than a heli result may" in str(refused(heli.load_result, bomb, kinds=FileError))


@pytest.mark.parametrize("meta", [
    "[" * 100_000 + "]" * 100_000, '{"scenario": {}, "metrics": {"t_last": ' + "1" * 5000 + "}}",
    '{"scenario": {}, "metrics": ' + '{"a": ' * (MAX_DEPTH + 2) + "1" + "}" * (MAX_DEPTH + 2) + "}",
])
def test_a_result_s_metadata_is_bounded(saved, tmp_path, meta) -> None:
    _, members = saved
    f = io.BytesIO()
    np.save(f, np.array(meta))
    bad = npz(tmp_path / "meta.npz", {**members, "meta.npy": f.getvalue()})
    refused(heli.load_result, bad, kinds=FileError)


def test_a_log_header_is_bounded(tmp_path) -> None:
    from heli.realtime.frames import HEADER, MAGIC, frame

    for i, payload in enumerate(["[" * 100_000 + "]" * 100_000, '{"columns": ' + "1" * 5000 + "}"]):
        path = tmp_path / f"deep{i}.helilog"
        path.write_bytes(MAGIC + frame(HEADER, payload.encode()))
        assert "the header frame" in str(refused(heli.load_log, path, kinds=FileError))


# -- 5. a NetCDF or Zarr store that declares 6 GB --------------------------------------------------

SIX_GB = 6 * 10**9 // 8


def test_a_netcdf_declaring_6_gb_is_refused_before_it_is_read(tmp_path) -> None:
    import h5netcdf

    path = tmp_path / "claims.nc"
    with h5netcdf.File(path, "w") as f:  # chunked, never written: the file stays small
        f.dimensions = {"run": SIX_GB}
        f.create_variable("x", ("run",), "f8", chunks=(1024,))
    assert path.stat().st_size < 1024**2
    assert "declares 6000000000 bytes" in str(refused(hs.load, path, kinds=FileError))


def test_a_zarr_store_declaring_6_gb_is_refused_before_it_is_read(tmp_path) -> None:
    import xarray as xr
    import zarr

    path = tmp_path / "claims.zarr"
    root = zarr.open_group(path, mode="w", zarr_format=3)
    root.create_array("x", shape=(SIX_GB,), chunks=(1 << 20,), dtype="f8", dimension_names=["run"])
    assert xr.open_zarr(path, consolidated=False).nbytes == 8 * SIX_GB
    assert "declares" in str(refused(hs.load, path, kinds=FileError))


# -- 6. a result whose content is not what heli writes ----------------------------------------------

def _bad_values(kind: str, width: int) -> list:
    """Values a metric of this kind and width never has."""
    scalar = [math.nan, math.inf, -math.inf, "1.0", True, [1.0], {}]
    if kind == "flag":
        return ["no", "false", 0, 1, None, [True]]
    if kind == "text":
        return [3, 1.5, [], True, {"a": 1}]
    if kind == "outcome" or width == 0:
        return scalar
    return [1.0, [0.1] * (width + 1), [0.1] * (width - 1), [math.nan] * width, [math.inf] + [0.0] * (width - 1),
            ["x"] * width, [True] * width]


BAD_METRICS = [(e["name"], v) for e in METRIC_TABLE for v in _bad_values(e["kind"], len(e["components"]))]


def _with_meta(members: dict[str, bytes], change) -> dict[str, bytes]:
    meta = json.loads(str(np.load(io.BytesIO(members["meta.npy"]))))
    change(meta)
    f = io.BytesIO()
    np.save(f, np.array(json.dumps(meta)))
    return {**members, "meta.npy": f.getvalue()}


@settings(max_examples=150, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.sampled_from(BAD_METRICS))
def test_a_metric_of_the_wrong_kind_is_refused(saved, tmp_path, bad) -> None:
    name, value = bad
    _, members = saved
    path = npz(tmp_path / "m.npz", _with_meta(members, lambda m: m["metrics"].__setitem__(name, value)))
    e = refused(heli.load_result, path, kinds=FileError)
    assert f"metric {name}" in str(e) or "did not diverge" in str(e), str(e)


OUTCOMES = {
    "empty metrics": lambda m: m.__setitem__("metrics", {}),
    "a metric missing": lambda m: m["metrics"].pop("peak_u"),
    "an unknown metric": lambda m: m["metrics"].__setitem__("speed", 1.0),
    "diverged as a string": lambda m: m["metrics"].__setitem__("diverged", "no"),
    "ok with a divergence time": lambda m: m["metrics"].__setitem__("t_diverged", 0.01),
    "ok with a divergence reason": lambda m: m["metrics"].__setitem__("diverged_reason", "x"),
    "diverged with numbers": lambda m: m["metrics"].update(diverged=True, t_diverged=0.01,
                                                           diverged_reason="simulation.divergence_limit"),
    "diverged without when": lambda m: m["metrics"].update({**dict.fromkeys(m["metrics"]), "diverged": True,
                                                            "diverged_reason": "x"}),
}


@pytest.mark.parametrize("case", list(OUTCOMES))
def test_an_outcome_its_metrics_contradict_is_refused(saved, tmp_path, case) -> None:
    _, members = saved
    refused(heli.load_result, npz(tmp_path / "o.npz", _with_meta(members, OUTCOMES[case])), kinds=FileError)


@pytest.mark.parametrize(("signal", "where", "value"), [
    ("x", slice(None), math.inf), ("u", 3, math.nan), ("x_hat", 0, -math.inf), ("t", -1, math.inf),
    ("lambda_hat", 2, math.nan), ("y_f", slice(None), math.nan)])
def test_a_trajectory_that_is_not_finite_is_refused(saved, tmp_path, signal, where, value) -> None:
    path, members = saved
    a = heli.load_result(path).arrays()[signal].copy()
    a[where] = value
    f = io.BytesIO()
    np.save(f, a)
    e = refused(heli.load_result, npz(tmp_path / "t.npz", {**members, f"{signal}.npy": f.getvalue()}),
                kinds=FileError)
    assert signal in str(e), str(e)


def test_a_diverged_run_still_loads(tmp_path) -> None:
    path = tmp_path / "d.npz"
    r = heli.simulate(heli.preset("case_b_proposed").with_({**TINY, "simulation.divergence_limit": 0.01}))
    assert r.status == "diverged"
    r.save(path)
    assert heli.load_result(path).status == "diverged"


# -- 6. a log whose content is not what heli writes -------------------------------------------------

def _log(path: Path, columns: list[str], *blocks: np.ndarray) -> Path:
    from heli.realtime.frames import DATA, END, HEADER, MAGIC, frame

    header = {"columns": columns, "scenario": heli.preset("exp_b_proposed").to_dict(), "rate_hz": 500.0,
              "backend": {"name": "virtual"}, "pacing": "software deadlines"}
    frames = [frame(HEADER, json.dumps(header).encode())]
    frames += [frame(DATA, b.astype("<f8").tobytes()) for b in blocks]
    frames.append(frame(END, json.dumps({"reason": "completed", "t_diverged": None}).encode()))
    path.write_bytes(MAGIC + b"".join(frames))
    return path


def _rows(first: int, count: int) -> np.ndarray:
    from heli.realtime.log import COLUMNS

    block = np.zeros((count, len(COLUMNS)))
    block[:, 0] = np.arange(first, first + count) / 500.0
    block[:, COLUMNS.index("lambda_hat")] = 1.0
    return block


@pytest.mark.parametrize(("column", "value"), [("theta", math.inf), ("psi", -math.inf), ("u_pitch", math.nan),
                                               ("t", math.nan), ("rotor_speed_0", math.inf), (None, math.nan)])
def test_a_frame_of_rows_that_are_not_finite_is_skipped(tmp_path, column, value) -> None:
    from heli.realtime.cli import _summary
    from heli.realtime.log import COLUMNS

    bad = _rows(50, 50)
    if column is None:
        bad[:] = value  # all-NaN rows
    else:
        bad[7, COLUMNS.index(column)] = value
    r = heli.load_log(_log(tmp_path / "l.helilog", list(COLUMNS), _rows(0, 50), bad, _rows(100, 50)))
    assert (r.intact, r.skipped_frames, len(r.t)) == (False, 1, 100)
    for v in r.metrics.values():
        assert not isinstance(v, float) or math.isfinite(v)
    assert _summary("l", r).startswith("l: completed, 100 periods")


def test_a_backend_without_tachometers_logs_nan_speeds(tmp_path) -> None:
    from heli.realtime.log import COLUMNS

    block = _rows(0, 50)
    block[:, COLUMNS.index("rotor_speed_0")] = math.nan
    r = heli.load_log(_log(tmp_path / "l.helilog", list(COLUMNS), block))
    assert (r.intact, len(r.t)) == (True, 50)


NAME = st.text(st.characters(codec="utf-8", exclude_categories=("Cs",)), min_size=0, max_size=12)


@settings(max_examples=120, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(NAME)
def test_a_column_name_must_be_a_name(tmp_path, name) -> None:
    """Loads exactly when the name is an ASCII identifier that every export
    keeps (a letter first, at most 63): then the CSV header is the names."""
    import re

    from heli.realtime.export import export_log
    from heli.realtime.log import COLUMNS

    columns = [*COLUMNS, name]
    block = np.hstack([_rows(0, 5), np.ones((5, 1))])
    path = _log(tmp_path / "n.helilog", columns, block)
    fine = re.fullmatch(r"[A-Za-z][A-Za-z0-9_]{0,62}", name) is not None and name not in COLUMNS
    if not fine:
        refused(heli.load_log, path, kinds=FileError)
        return
    out = export_log(path, "csv", tmp_path / "n.csv", force=True)
    assert out.read_text().splitlines()[0].split(",") == columns


# -- 6. a sweep table that heli did not write, or whose content is not heli's --------------------------

@pytest.fixture(scope="module")
def table() -> object:
    return hs.sweep(heli.preset("case_b_proposed").with_(TINY),
                    {"simulation.divergence_limit": [1000.0, 0.05], "observer.r1": [0.8, -1.0]})


def test_a_foreign_parquet_is_refused_unless_asked_for(tmp_path, table) -> None:
    path = tmp_path / "foreign.parquet"
    table.to_parquet(path)
    assert "foreign=True" in str(refused(hs.load, path, kinds=FileError))
    back = hs.load(path, foreign=True)
    assert back.drop(columns=[]).shape == table.shape


@pytest.mark.parametrize("foreign", [False, True])
def test_an_extension_type_is_never_read(tmp_path, table, foreign) -> None:
    import pickle

    import pyarrow as pa
    import pyarrow.parquet as pq

    meta = {b"ARROW:extension:name": b"arrow.py_extension_type",
            b"ARROW:extension:metadata": pickle.dumps(print)}
    t = pa.Table.from_pandas(table, preserve_index=False)
    fields = [f.with_metadata(meta) if f.name == "run" else f for f in t.schema]
    path = tmp_path / "ext.parquet"
    pq.write_table(t.cast(pa.schema(fields, metadata=t.schema.metadata)), path)
    e = refused(lambda p: hs.load(p, foreign=foreign), path, kinds=FileError)
    assert "extension type" in str(e)


TABLES = {
    "a bogus status": lambda f: f.__setitem__("status", ["ok", "fine", "ok", "invalid"][: len(f)]),
    "an infinite metric": lambda f: f.__setitem__("peak_u_0", math.inf),
    "ok with a divergence time": lambda f: f.__setitem__("t_diverged", 0.5),
    "a metric column dropped": lambda f: f.__delitem__("lambda_hat_final"),
    "runs out of order": lambda f: f.__setitem__("run", f["run"].to_numpy()[::-1].copy()),
    "no description": lambda f: f.attrs.clear(),
}


@pytest.mark.parametrize("case", list(TABLES))
def test_a_table_whose_content_is_not_heli_s_is_refused(tmp_path, table, case) -> None:
    from heli.sweep.storage import _save_parquet

    frame = table.copy()
    frame.attrs = dict(table.attrs)
    TABLES[case](frame)
    path = tmp_path / "t.parquet"
    _save_parquet(frame, path)  # with a valid digest, as a crafted file has
    refused(hs.load, path, kinds=FileError)
    with pytest.raises(ConfigError, match="not a table of sweep results"):
        hs.save(frame, path)  # and heli never writes one


def test_heli_s_own_table_and_a_subset_load(tmp_path, table) -> None:
    for name, frame in (("all", table), ("ok", table[table["status"] == "ok"])):
        path = tmp_path / f"{name}.parquet"
        hs.save(frame, path)
        assert hs.load(path).equals(frame)
