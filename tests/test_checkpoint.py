"""Robustness rule 7 (issue 29): resume launders nothing. Each checkpoint part
has its digest and is checked on resume against what heli writes; a part
that fails (damaged bytes, a changed metric, duplicated, out-of-range or
string run indices, a dropped or extra column, a bogus status, a stray part
claiming other runs) is run again, never merged, so the resumed table is
the uninterrupted one exactly. A checkpoint is used by one process at a
time: a second is a FileError naming the holder's pid."""

from __future__ import annotations

import json
import logging
import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import heli
import heli.sweep as hs
from heli import FileError
from heli.cli import main
from heli.sweep.checkpoint import LOCK, Checkpoint, _digest

#: One pytest-xdist worker (pyproject.toml: -n auto --dist loadgroup) takes
#: every test of this file, so that its module-scoped runs are made once.
pytestmark = pytest.mark.xdist_group("test_checkpoint")

TINY = {"simulation.t_end": 0.05, "fault.Tf": 0.02, "simulation.record_dt": 0.01, "rbf.nodes": 55,
        "rbf.observer.layout": "diagonal", "rbf.controller.layout": "diagonal"}
#: Six runs in three chunks: ok and diverged rows, and an invalid one (never saved).
VARY = {"simulation.divergence_limit": [1000.0, 0.05], "observer.r1": [0.8, 1.2, -1.0]}
ARGS = {"base": heli.preset("case_b_proposed").with_(TINY), "vary": VARY, "chunk_size": 2, "workers": 1}


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> tuple[pd.DataFrame, Path]:
    """The uninterrupted table, and a checkpoint of it with every part saved."""
    parts = tmp_path_factory.mktemp("ref") / "parts"
    whole = hs.sweep(**ARGS, checkpoint=parts)
    assert set(whole["status"]) == {"ok", "diverged", "invalid"}
    return whole, parts


def copy(reference, tmp_path: Path) -> Path:
    parts = tmp_path / "parts"
    shutil.copytree(reference[1], parts)
    (parts / LOCK).unlink(missing_ok=True)
    return parts


def resumed_equal(reference, parts: Path, caplog) -> list[str]:
    """Resume from ``parts``; the table must be the reference's exactly. The warnings."""
    caplog.clear()
    with caplog.at_level(logging.WARNING, logger="heli.sweep.checkpoint"):
        back = hs.sweep(**ARGS, checkpoint=parts, resume=True)
    pd.testing.assert_frame_equal(back, reference[0], check_exact=True)
    assert back.attrs == reference[0].attrs
    return [r.getMessage() for r in caplog.records]


def rewrite(part: Path, change, *, redigest: bool) -> None:
    """Rewrite a part's table through ``change`` (a pyarrow Table -> Table),
    with a digest made afresh (as a crafted part has) or the old one kept."""
    table = pq.read_table(part)
    old = (table.schema.metadata or {})
    new = change(table.replace_schema_metadata(None))
    digest = _digest(new) if redigest else old[b"heli.sha256"]
    pq.write_table(new.replace_schema_metadata({b"heli.sha256": digest}), part)


def _set(table, name: str, values, type_=None):
    i = table.column_names.index(name)
    return table.set_column(i, name, pa.array(values, type_ or table.schema.field(name).type))


METRIC = "metrics.tracking_rms_post_0"
TAMPER = {
    "a metric changed, the digest kept": (lambda t: _set(t, METRIC, [v * (1 + 1e-15) for v in
                                                                     t.column(METRIC).to_pylist()]), False),
    "a duplicated run index": (lambda t: _set(t, "run", [t.column("run")[0].as_py()] * t.num_rows), True),
    "a run index of 10**6": (lambda t: _set(t, "run", [10**6 + k for k in range(t.num_rows)]), True),
    "a negative run index": (lambda t: _set(t, "run", [-1 - k for k in range(t.num_rows)]), True),
    "string run indices": (lambda t: _set(t, "run", [str(r) for r in t.column("run").to_pylist()],
                                          pa.string()), True),
    "a dropped column": (lambda t: t.drop_columns(["metrics.peak_u_0"]), True),
    "a dropped status column": (lambda t: t.drop_columns(["message"]), True),
    "an extra column": (lambda t: t.append_column("metrics.speed", pa.array([1.0] * t.num_rows)), True),
    "an extra text column": (lambda t: t.append_column("note", pa.array(["x"] * t.num_rows)), True),
    "a bogus status": (lambda t: _set(t, "status", ["fine"] * t.num_rows), True),
    "a saved invalid run": (lambda t: _set(t, "status", ["invalid"] * t.num_rows), True),
    "an ok run with a divergence": (lambda t: _set(t, "metrics.t_diverged", [0.01] * t.num_rows), True),
    "an infinite metric": (lambda t: _set(t, METRIC, [float("inf")] * t.num_rows), True),
}


@pytest.mark.parametrize("case", list(TAMPER))
def test_a_tampered_part_is_run_again_never_merged(reference, tmp_path, caplog, case) -> None:
    parts = copy(reference, tmp_path)
    part = sorted(parts.glob("part-*.parquet"))[0]  # runs 0 and 1, both ok
    change, redigest = TAMPER[case]
    rewrite(part, change, redigest=redigest)
    warnings = resumed_equal(reference, parts, caplog)
    assert any(part.name in w and "not merged" in w for w in warnings), warnings


def test_a_stray_part_claiming_other_runs(reference, tmp_path, caplog) -> None:
    """A copy of one part under another's name, and one under a new name
    claiming runs another part claims: neither is merged, their runs rerun."""
    parts = copy(reference, tmp_path)
    first, second, *_ = sorted(parts.glob("part-*.parquet"))
    shutil.copy(first, second)  # named for runs it does not hold
    shutil.copy(first, parts / "part-000000001.parquet")  # the same runs, twice, under a fitting name
    rewrite(parts / "part-000000001.parquet", lambda t: _set(t, "run", [1, 2]), redigest=True)
    warnings = resumed_equal(reference, parts, caplog)
    assert any("claims runs another part claims too" in w for w in warnings), warnings
    assert any(second.name in w for w in warnings), warnings


@settings(max_examples=25, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.data())
def test_damaged_bytes_in_a_part_never_reach_the_table(reference, tmp_path_factory, caplog, data) -> None:
    """Random bit flips, truncations and zeroed stretches of a part's bytes
    (about 0.2 s each: a resume reruns at most two runs)."""
    parts = copy(reference, tmp_path_factory.mktemp("damage"))
    part = sorted(parts.glob("part-*.parquet"))[data.draw(st.integers(0, 2))]
    raw = bytearray(part.read_bytes())
    how = data.draw(st.sampled_from(["flip", "truncate", "zero"]))
    at = data.draw(st.integers(0, len(raw) - 1))
    if how == "flip":
        raw[at] ^= 1 << data.draw(st.integers(0, 7))
    elif how == "truncate":
        del raw[at:]
    else:
        raw[at:at + data.draw(st.integers(1, 64))] = bytes(min(64, len(raw) - at))
    part.write_bytes(bytes(raw))
    resumed_equal(reference, parts, caplog)


def test_an_untouched_checkpoint_resumes_without_a_warning(reference, tmp_path, caplog) -> None:
    assert resumed_equal(reference, copy(reference, tmp_path), caplog) == []


# -- one process at a time --------------------------------------------------------------------------

def test_a_checkpoint_in_use_is_a_file_error_naming_its_holder(reference, tmp_path) -> None:
    parts = copy(reference, tmp_path)
    identity = json.loads((parts / "_sweep.json").read_text())
    with Checkpoint(parts, identity, resume=True):
        with pytest.raises(FileError, match=f"in use by process {os.getpid()}"):
            Checkpoint(parts, identity, resume=True)
    Checkpoint(parts, identity, resume=True).close()  # released


HOLDER = textwrap.dedent("""
    import json, sys, time
    from heli.sweep.checkpoint import Checkpoint
    parts = sys.argv[1]
    c = Checkpoint(parts, json.load(open(parts + "/_sweep.json")), resume=True)
    print("held", flush=True)
    time.sleep(60)
""")


def test_two_heli_sweep_resume_on_one_checkpoint(tmp_path, capsys) -> None:
    heli.preset("case_b_proposed").with_(TINY).save(tmp_path / "base.toml")
    spec = tmp_path / "spec.toml"
    spec.write_text('base = "base.toml"\nchunk_size = 1\n[vary]\n"observer.r1" = [0.8, 1.2]\n')
    out = tmp_path / "r.parquet"
    parts = out.with_name("r.parquet.parts")
    hs.sweep(hs.load_spec(spec).base, {"observer.r1": [0.8, 1.2]}, chunk_size=1)  # warm
    assert main(["sweep", str(spec), "--out", str(out)]) == 0
    shutil.rmtree(parts, ignore_errors=True)
    spec_obj = hs.load_spec(spec)
    hs.sweep(**spec_obj.kwargs(), checkpoint=parts)  # a checkpoint to resume
    holder = subprocess.Popen([sys.executable, "-c", HOLDER, str(parts)], stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "held"
        capsys.readouterr()
        assert main(["sweep", str(spec), "--out", str(out), "--resume"]) == 2
        err = capsys.readouterr().err
        assert f"in use by process {holder.pid}" in err and err.count("\n") == 1, err
    finally:
        holder.kill()
        holder.wait()
        holder.stdout.close()
    assert main(["sweep", str(spec), "--out", str(out), "--resume"]) == 0


def test_a_stray_part_claiming_a_run_never_run(reference, tmp_path, caplog) -> None:
    """Run 5 is invalid (never run, never saved): a part claiming it is not
    taken, since every restored run is configured again."""
    parts = copy(reference, tmp_path)
    last = sorted(parts.glob("part-*.parquet"))[-1]  # run 4
    stray = parts / "part-000000005.parquet"
    shutil.copy(last, stray)
    rewrite(stray, lambda t: _set(t, "run", [5]), redigest=True)
    caplog.clear()
    with caplog.at_level(logging.WARNING, logger="heli.sweep"):
        back = hs.sweep(**ARGS, checkpoint=parts, resume=True)
    pd.testing.assert_frame_equal(back, reference[0], check_exact=True)
    assert any("run 5 restored from the checkpoint is invalid" in r.getMessage() for r in caplog.records)
