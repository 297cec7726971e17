"""``heli log export run.helilog --to parquet|csv|mat``: every format gives
back the rows :func:`heli.realtime.read_log` reads, bit for bit (NaN
included), and is written atomically."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pyarrow.parquet as pq
import pytest
import scipy.io

import heli
from heli.errors import ConfigError, FileError
from heli.realtime import read_log
from heli.realtime.export import export_log
from heli.realtime.log import COLUMNS, LogWriter


@pytest.fixture
def log(tmp_path):
    """A log of 60 periods with awkward numbers (a NaN, tiny and huge values)."""
    path = tmp_path / "run.helilog"
    writer = LogWriter(path, {"scenario": heli.preset("exp_b_proposed").to_dict(), "rate_hz": 500.0}, 500.0)
    rng = np.random.default_rng(3)
    for k in range(60):
        row = rng.normal(size=len(COLUMNS)) * 10.0 ** rng.integers(-12, 12, size=len(COLUMNS))
        row[0] = k / 500.0
        if k == 7:
            row[COLUMNS.index("rotor_speed_0")] = np.nan  # a backend without tachometers
        writer.append(tuple(row))
    writer.close({"reason": "completed", "periods": 60})
    return path


def columns_of(table: dict, names) -> np.ndarray:
    return np.column_stack([np.asarray(table[c], dtype=float).ravel() for c in names])


def test_parquet_round_trip(log) -> None:
    header, rows, end, intact = read_log(log)
    out = export_log(log, "parquet")
    assert out == log.with_suffix(".parquet")
    table = pq.read_table(out)
    assert table.column_names == list(COLUMNS)
    np.testing.assert_array_equal(columns_of({c: table[c].to_numpy() for c in COLUMNS}, COLUMNS), rows)
    meta = table.schema.metadata
    assert json.loads(meta[b"heli.header"]) == header and json.loads(meta[b"heli.end"]) == end
    assert meta[b"heli.intact"] == b"true"
    assert table.schema.field("theta_dot").metadata == {b"units": b"rad/s"}


def test_csv_round_trip(log, tmp_path) -> None:
    rows = read_log(log)[1]
    out = export_log(log, "csv", tmp_path / "sub.csv")
    data = np.genfromtxt(out, delimiter=",", names=True)
    assert list(data.dtype.names) == list(COLUMNS)
    np.testing.assert_array_equal(columns_of({c: data[c] for c in COLUMNS}, COLUMNS), rows)


def test_mat_round_trip(log) -> None:
    header, rows, end, _ = read_log(log)
    m = scipy.io.loadmat(export_log(log, "mat"))
    assert m["t"].shape == (len(rows), 1)
    np.testing.assert_array_equal(columns_of(m, COLUMNS), rows)
    assert json.loads(str(m["header"][0])) == header and json.loads(str(m["end"][0])) == end
    assert str(m["units"]["psi_dot"][0, 0][0]) == "rad/s"


def test_a_killed_runs_log_exports_the_rows_before_the_break(log, tmp_path, caplog) -> None:
    data = log.read_bytes()
    torn = tmp_path / "torn.helilog"
    torn.write_bytes(data[: len(data) - 40])  # the end record cut short
    header, rows, end, intact = read_log(torn)
    assert not intact and end is None
    table = pq.read_table(export_log(torn, "parquet"))
    assert table.num_rows == len(rows) and table.schema.metadata[b"heli.intact"] == b"false"
    assert any(r.levelname == "WARNING" and "incomplete" in r.getMessage() for r in caplog.records)


def test_a_failed_export_leaves_no_file_and_the_previous_one_intact(log, monkeypatch) -> None:
    out = log.with_suffix(".csv")
    out.write_text("previous\n")
    monkeypatch.setattr(np, "savetxt", lambda *a, **k: (_ for _ in ()).throw(OSError("disk full")))
    with pytest.raises(FileError, match="disk full") as e:  # named, with its cause
        export_log(log, "csv")
    assert e.value.path == str(out) and str(out) in str(e.value)
    assert out.read_text() == "previous\n"
    assert sorted(p.name for p in log.parent.iterdir()) == ["run.csv", "run.helilog"]


def test_bad_requests_are_clear_errors(log, tmp_path) -> None:
    with pytest.raises(ConfigError, match="--to must be one of parquet, csv, mat, got 'xlsx'"):
        export_log(log, "xlsx")
    with pytest.raises(FileError, match="the log itself"):
        export_log(log, "csv", log)
    with pytest.raises(FileError, match="no such heli log"):
        export_log(tmp_path / "absent.helilog", "csv")


def test_the_command(log) -> None:
    out = subprocess.run([sys.executable, "-m", "heli.cli", "log", "export", str(log), "--to", "csv"],
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert f"wrote {log.with_suffix('.csv')}" in out.stdout
    bad = subprocess.run([sys.executable, "-m", "heli.cli", "log", "export", str(log) + ".x", "--to", "mat"],
                         capture_output=True, text=True)
    assert bad.returncode == 2 and "no such heli log" in bad.stderr
