"""Bad input to every public loader is a HeliError that names the file and
what is wrong, never a raw parser exception: scenario TOML, results (.npz),
real-time logs (a CRC-valid frame of nonsense costs only itself), sweep specs
and results, run.toml; and a number beyond the float range is a ConfigError
naming its field (one invalid row of a sweep, not the end of it)."""

from __future__ import annotations

import json
import struct
import zlib

import numpy as np
import pytest

import heli
import heli.sweep as hs
from heli import ConfigError, FileError, HeliError
from heli.realtime import load_log, read_log
from heli.realtime.log import COLUMNS, MAGIC, LogWriter
from heli.reproduce import load_runfile

#: One pytest-xdist worker (pyproject.toml: -n auto --dist loadgroup) takes
#: every test of this file, so that its module-scoped runs are made once.
pytestmark = pytest.mark.xdist_group("test_loaders")

#: A run of a few milliseconds: the loaders do not care how long it is.
TINY = {"simulation.t_end": 0.02, "fault.Tf": 0.01, "rbf.nodes": 55,
        "rbf.observer.layout": "diagonal", "rbf.controller.layout": "diagonal"}


# -- numbers beyond the float range --------------------------------------------------------------

@pytest.mark.parametrize(("path", "value"), [("fault.Tf", 10**400), ("fault.Tf", -10**400),
                                             ("fault.lam", [10**400, 0.5]), ("observer.r1", 10**309)])
def test_an_integer_beyond_the_float_range_is_a_config_error(path, value) -> None:
    with pytest.raises(ConfigError) as e:
        heli.preset("case_b_proposed").with_({path: value})
    assert e.value.field == path
    assert str(e.value).startswith(f"{path} must be finite, got a number beyond the float range")


def test_it_is_one_invalid_row_of_a_sweep() -> None:
    base = heli.preset("case_b_proposed").with_(TINY)
    df = hs.sweep(base, {"fault.Tf": [0.01, 10**400]})
    assert df["status"].tolist() == ["ok", "invalid"]
    assert df["field"].tolist() == ["", "fault.Tf"]


# -- scenario TOML -------------------------------------------------------------------------------

def test_a_toml_syntax_error_names_the_file_and_the_line(tmp_path) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "x"\n[fault]\nTf = = 3\n')
    with pytest.raises(ConfigError) as e:
        heli.load_scenario(bad)
    assert str(bad) in str(e.value) and "line 3" in str(e.value)


def test_heli_simulate_prints_it_without_a_traceback(tmp_path, capsys) -> None:
    from heli.cli import main

    bad = tmp_path / "bad.toml"
    bad.write_text("[observer]\nP11 = \n")
    assert main(["simulate", str(bad)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("heli: error: ") and str(bad) in err and "line 2" in err


@pytest.mark.parametrize(("content", "words"), [
    ("[observer]\nP11 = -5\n", "observer.P11 must be > 0, got -5"),
    ("[fault]\nTf = 1e999\n", "fault.Tf must be finite"),
    (b"\xff\xfe not text", "is not a readable scenario file"),
])
def test_load_scenario_errors_name_the_file(tmp_path, content, words) -> None:
    path = tmp_path / "s.toml"
    path.write_bytes(content if isinstance(content, bytes) else content.encode())
    with pytest.raises(HeliError) as e:
        heli.load_scenario(path)
    assert str(path) in str(e.value) and words in str(e.value)


def test_a_missing_or_directory_scenario_file(tmp_path) -> None:
    with pytest.raises(FileError, match="no such scenario file"):
        heli.load_scenario(tmp_path / "nope.toml")
    with pytest.raises(FileError, match="is a directory, not a scenario file"):
        heli.load_scenario(tmp_path)


# -- results (.npz) ------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    """A valid result file and its arrays."""
    path = tmp_path_factory.mktemp("result") / "r.npz"
    heli.simulate(heli.preset("case_b_proposed").with_(TINY)).save(path)
    with np.load(path) as z:
        arrays = {k: z[k] for k in z.files}
    return path, arrays


def _meta(arrays, **changes) -> np.ndarray:
    meta = json.loads(str(arrays["meta"]))
    meta.update(changes)
    return np.array(json.dumps(meta))


def _variants(arrays) -> dict[str, tuple[dict, str]]:
    """name -> (arrays to save, words the error must contain)."""
    n = len(arrays["t"])
    a = dict(arrays)
    bad_scenario = json.loads(str(arrays["meta"]))["scenario"]
    bad_scenario["observer"]["P11"] = -5.0
    without = lambda k: {key: v for key, v in a.items() if key != k}  # noqa: E731
    return {
        "x of the wrong width": ({**a, "x": np.zeros((n, 3))}, "x is float64 of shape (%d, 3), "
                                 "expected float of shape (%d,4)" % (n, n)),
        "x shorter than t": ({**a, "x": a["x"][:-1]}, "x is float64 of shape"),
        "x all NaN": ({**a, "x": np.full((n, 4), np.nan)}, "x is all NaN"),
        "t two-dimensional": ({**a, "t": a["t"][:, None]}, "t is float64 of shape"),
        "t not increasing": ({**a, "t": a["t"][::-1].copy()}, "t is not finite and increasing"),
        "u of strings": ({**a, "u": np.full((n, 2), "v")}, "u is <U1 of shape"),
        "no samples": ({**a, **{k: v[:0] for k, v in a.items() if k != "meta"}}, "no samples"),
        "no meta": (without("meta"), "it has no meta"),
        "no zeta_hat": (without("zeta_hat"), "it has no zeta_hat"),
        "meta not JSON": ({**a, "meta": np.array("{not json")}, "meta: it is not valid JSON"),
        "meta a number": ({**a, "meta": np.array(3.0)}, "meta is not a text"),
        "meta a list": ({**a, "meta": np.array("[1, 2]")}, "meta must be a JSON object"),
        "metrics missing": ({**a, "meta": _meta(a, metrics=None)}, "meta must be a JSON object"),
        "invalid scenario": ({**a, "meta": _meta(a, scenario=bad_scenario)},
                             "observer.P11 must be > 0, got -5"),
    }


VARIANT_NAMES = ["x of the wrong width", "x shorter than t", "x all NaN", "t two-dimensional",
                 "t not increasing", "u of strings", "no samples", "no meta", "no zeta_hat",
                 "meta not JSON", "meta a number", "meta a list", "metrics missing",
                 "invalid scenario"]


@pytest.mark.parametrize("name", VARIANT_NAMES)
def test_load_result_checks_what_it_reads(saved, tmp_path, name) -> None:
    _, arrays = saved
    contents, words = _variants(arrays)[name]
    path = tmp_path / "bad.npz"
    np.savez(path, **contents)
    with pytest.raises(HeliError) as e:
        heli.load_result(path)
    assert str(path) in str(e.value) and words in str(e.value), str(e.value)


def _damaged(data: bytes) -> dict[str, tuple[bytes, str]]:
    """name -> (file bytes, the parser's error named in the message)."""
    zipped = bytearray(data)
    start = data.index(b"x.npy") + 40  # inside the compressed bytes of x
    zipped[start:start + 64] = bytes(64)
    return {
        "empty": (b"", "BadZipFile"),
        "truncated": (data[: len(data) // 2], "BadZipFile"),
        "text": (b"hello, this is not numpy\n" * 4, "BadZipFile"),
        "damaged deflate stream": (bytes(zipped), ""),
        "a pickle": (b"\x80\x04\x95" + bytes(40), "BadZipFile"),  # never unpickled
    }


@pytest.mark.parametrize("name", ["empty", "truncated", "text", "damaged deflate stream", "a pickle"])
def test_load_result_of_a_damaged_file(saved, tmp_path, name) -> None:
    path, _ = saved
    content, words = _damaged(path.read_bytes())[name]
    bad = tmp_path / "bad.npz"
    bad.write_bytes(content)
    with pytest.raises(FileError) as e:
        heli.load_result(bad)
    assert str(bad) in str(e.value) and "is not a readable heli result" in str(e.value)
    assert words in str(e.value)


def test_load_result_of_a_missing_file_and_of_an_npy(saved, tmp_path) -> None:
    with pytest.raises(FileError, match="no such heli result"):
        heli.load_result(tmp_path / "nope.npz")
    np.save(tmp_path / "a.npy", np.zeros(3))
    with pytest.raises(FileError, match="one .npy array, not an .npz archive"):
        heli.load_result(tmp_path / "a.npy")
    path, arrays = saved
    back = heli.load_result(path)  # and the real thing still loads
    np.testing.assert_array_equal(back.x, arrays["x"])


# -- real-time logs ------------------------------------------------------------------------------

def frame(kind: bytes, payload: bytes) -> bytes:
    """A frame of the log format (docs/realtime.md), its CRC valid."""
    return struct.pack("<cII", kind, len(payload), zlib.crc32(payload)) + payload


def rows(first: int, count: int) -> bytes:
    t = np.arange(first, first + count) / 500.0
    block = np.zeros((count, len(COLUMNS)))
    block[:, 0] = t
    block[:, COLUMNS.index("lambda_hat")] = 1.0
    return block.astype("<f8").tobytes()


@pytest.fixture
def header() -> bytes:
    s = heli.preset("exp_b_proposed")
    return json.dumps({"columns": list(COLUMNS), "scenario": s.to_dict(), "rate_hz": 500.0,
                       "flush_interval": 0.1}).encode()


def write_log(path, *frames: bytes) -> None:
    path.write_bytes(MAGIC + b"".join(frames))


@pytest.mark.parametrize(("bad", "end_kept"), [
    (frame(b"D", b"\x00" * 12), True),                           # rows of no whole width
    (frame(b"E", b"{not json"), True),                           # an end record of bad JSON
    (frame(b"E", b"[1, 2]"), True),                              # an end record not an object
    (frame(b"E", b'{"reason": 3}'), True),                       # ... without a reason
    (frame(b"E", b'{"reason": "error", "t_diverged": "soon"}'), True),
    (frame(b"H", b"{not json either"), True),                    # a second header
    (frame(b"Z", b"what is this"), True),                        # an unknown kind
])
def test_a_crafted_frame_costs_only_itself(tmp_path, header, bad, end_kept) -> None:
    path = tmp_path / "c.helilog"
    end = frame(b"E", json.dumps({"reason": "completed", "t_diverged": None}).encode())
    write_log(path, frame(b"H", header), frame(b"D", rows(0, 50)), bad, frame(b"D", rows(50, 50)), end)
    r = load_log(path)
    np.testing.assert_array_equal(r.t, np.arange(100) / 500.0)  # every good row is kept
    assert r.skipped_frames == 1 and not r.intact
    assert r.reason == "completed"
    _, data, end_record, intact = read_log(path)
    assert len(data) == 100 and end_record == {"reason": "completed", "t_diverged": None} and not intact


def test_a_crafted_end_record_alone_leaves_the_log_incomplete(tmp_path, header) -> None:
    path = tmp_path / "e.helilog"
    write_log(path, frame(b"H", header), frame(b"D", rows(0, 10)), frame(b"E", b"\xff\xfe"))
    r = load_log(path)
    assert r.reason == "incomplete" and r.skipped_frames == 1 and len(r.t) == 10


@pytest.mark.parametrize(("make", "words"), [
    (lambda h: frame(b"H", b"{not json"), "the header frame: it is not valid JSON"),
    (lambda h: frame(b"H", b'{"rate_hz": 500}'), "the header has no list of distinct column names"),
    (lambda h: frame(b"H", json.dumps({"columns": ["t", "t"]}).encode()), "distinct column names"),
    (lambda h: frame(b"H", json.dumps({"columns": ["t", "theta"]}).encode()),
     "the header lacks the columns compute_time"),
    (lambda h: frame(b"H", h.replace(b'"rate_hz": 500.0', b'"rate_hz": 0')), "rate_hz must be a number > 0"),
    (lambda h: frame(b"H", h.replace(b'"P11": 450.0', b'"P11": -1.0')), "observer.P11 must be > 0"),
    (lambda h: frame(b"H", h.replace(b'"scenario"', b'"scenery"')), "KeyError: 'scenario'"),
    (lambda h: frame(b"D", rows(0, 1)), "the first frame is b'D', not the header"),
])
def test_a_log_without_a_usable_header_is_a_file_error(tmp_path, header, make, words) -> None:
    path = tmp_path / "h.helilog"
    write_log(path, make(header), frame(b"D", rows(0, 10)))
    with pytest.raises(HeliError) as e:
        load_log(path)
    assert str(path) in str(e.value) and words in str(e.value), str(e.value)


def test_a_missing_log_and_a_directory(tmp_path) -> None:
    with pytest.raises(FileError, match="no such heli log"):
        load_log(tmp_path / "nope.helilog")
    with pytest.raises(FileError, match="is a directory, not a heli log"):
        load_log(tmp_path)


def test_a_log_written_by_the_writer_has_no_skipped_frames(tmp_path) -> None:
    s = heli.preset("exp_b_proposed")
    w = LogWriter(tmp_path / "w.helilog", {"scenario": s.to_dict(), "rate_hz": 500.0}, 500.0)
    for k in range(120):
        w.append((k / 500.0, *(0.5,) * (len(COLUMNS) - 1)))
    w.close({"reason": "completed", "t_diverged": None})
    r = load_log(tmp_path / "w.helilog")
    assert r.intact and r.skipped_frames == 0 and len(r.t) == 120


# -- sweep specs and results, run.toml -------------------------------------------------------

def test_a_sweep_spec_with_a_syntax_error_or_a_bad_base(tmp_path) -> None:
    spec = tmp_path / "spec.toml"
    spec.write_text('base = "case_b_proposed"\n[vary]\n"observer.r1" = [0.1,\n')
    with pytest.raises(ConfigError) as e:
        hs.load_spec(spec)
    assert str(spec) in str(e.value) and "line 3" in str(e.value)
    (tmp_path / "bad.toml").write_text('[fault]\nTf = "soon"\n')
    spec.write_text('base = "bad.toml"\n[vary]\n"observer.r1" = [0.1]\n')
    with pytest.raises(ConfigError) as e:
        hs.load_spec(spec)
    assert e.value.field == "fault.Tf"
    assert str(spec) in str(e.value) and str(tmp_path / "bad.toml") in str(e.value)


@pytest.mark.parametrize("suffix", [".parquet", ".nc", ".zarr"])
@pytest.mark.parametrize("content", [b"", b"garbage" * 100])
def test_sweep_results_that_are_not_results(tmp_path, suffix, content) -> None:
    path = tmp_path / f"r{suffix}"
    if suffix == ".zarr":
        path.mkdir()
        (path / "zarr.json").write_bytes(content)
    else:
        path.write_bytes(content)
    with pytest.raises(FileError) as e:
        hs.load(path)
    assert str(path) in str(e.value) and "is not a readable results file" in str(e.value)


def test_missing_sweep_results(tmp_path) -> None:
    with pytest.raises(FileError, match="no such results file"):
        hs.load(tmp_path / "r.parquet")


@pytest.mark.parametrize(("content", "words"), [
    ("heli_version = \n", "line 1"),
    ('command = "heli reproduce"\n', "KeyError: 'heli_version'"),
    ('heli_version = "0"\nruns = 3\n', "AttributeError"),
    ('heli_version = "0"\n[runs.a.scenario.observer]\nP11 = -5.0\n', "observer.P11 must be > 0"),
])
def test_run_toml_errors_name_the_file(tmp_path, content, words) -> None:
    path = tmp_path / "run.toml"
    path.write_text(content)
    with pytest.raises(HeliError) as e:
        load_runfile(path)
    assert str(path) in str(e.value) and words in str(e.value), str(e.value)


def test_a_damaged_sweep_table_never_loads_as_other_data(tmp_path) -> None:
    """Every single-bit flip of a saved table either fails to load (FileError)
    or loads the same table: page checksums and the table's digest."""
    import pandas as pd

    import heli.sweep as hs

    frame = hs.sweep(heli.preset("case_b_proposed").with_(TINY),
                     {"simulation.divergence_limit": [1000.0, 0.05], "observer.r1": [0.8, -1.0]})
    assert sorted(set(frame["status"])) == ["diverged", "invalid", "ok"]
    path = tmp_path / "r.parquet"
    hs.save(frame, path)
    data = path.read_bytes()
    silent = 0
    stride = max(7, len(data) // 600)  # about 600 loads, a bit each, spread over the file
    for k in range(0, len(data), stride):
        damaged = bytearray(data)
        damaged[k] ^= 1 << (k % 8)
        path.write_bytes(bytes(damaged))
        try:
            back = hs.load(path)
        except FileError:
            continue
        if not (back.equals(frame) and back.attrs == frame.attrs and list(back.columns) == list(frame.columns)):
            silent += 1
    assert silent == 0


def test_a_run_that_diverged_at_once_saves_and_loads(tmp_path) -> None:
    import heli

    r = heli.simulate(heli.preset("case_b_proposed").with_({"simulation.x0": [0.9, 0.0, 0.0, 0.0],
                                                            "simulation.t_end": 0.1}))
    assert r.status == "diverged" and len(r.t) == 0  # beyond the pitch envelope at t = 0
    r.save(tmp_path / "r.npz")
    back = heli.load_result(tmp_path / "r.npz")
    assert back.status == "diverged" and len(back.t) == 0 and back.divergence == r.divergence


def test_a_zeroed_stretch_of_a_result_is_a_file_error(tmp_path) -> None:
    """numpy parses a damaged member's header with tokenize: its TokenError,
    too, is a FileError naming the file."""
    import heli

    r = heli.simulate(heli.preset("case_b_proposed").with_({"simulation.t_end": 0.3, "fault.Tf": 0.1}))
    path = tmp_path / "r.npz"
    r.save(path)
    data = path.read_bytes()
    failures = set()
    for start in range(0, len(data) - 4096, 97):
        damaged = data[:start] + bytes(4096) + data[start + 4096:]
        path.write_bytes(damaged)
        try:
            heli.load_result(path)
        except FileError as e:
            failures.add(type(e.__cause__).__name__ if e.__cause__ else "checked")
    assert failures  # every damage above was either caught as a FileError or missed the data
