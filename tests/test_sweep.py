"""Sweeps (heli.sweep): grid expansion, distributions and seeding, identical
results whatever the executor, invalid and diverged rows, file round trips,
the CLI and figures, and a real Dask cluster on localhost."""

from __future__ import annotations

import math
import multiprocessing
import subprocess
import sys
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor
from itertools import product

import numpy as np
import pandas as pd
import pytest

import heli
import heli.sweep as hs
from heli.sweep import choice, log_uniform, normal, sweep, uniform
from heli.run.units import STATE_COMPONENTS
from heli.sweep.plan import configure, normalise, plan, run_seed

#: One pytest-xdist worker (pyproject.toml: -n auto --dist loadgroup) takes
#: every test of this file, so that its module-scoped runs are made once.
pytestmark = pytest.mark.xdist_group("test_sweep")

# Short runs (fault at 0.3 s, 0.5 s horizon, 55 nodes) keep the file fast on
# two cores; the sweep machinery does not depend on the horizon.
SHORT = {"simulation.t_end": 0.5, "fault.Tf": 0.3, "simulation.record_dt": 0.01, "rbf.nodes": 55,
         "rbf.observer.layout": "diagonal", "rbf.controller.layout": "diagonal"}
# Every status in one sweep: P11 ~ N(300, 300^2) is sometimes negative (invalid);
# a divergence limit of 0.05 is left within the first steps (diverged).
MIXED = {"observer.r1": [0.08, 0.8], "observer.P11": normal(300.0, 300.0),
         "simulation.divergence_limit": choice([1000.0, 0.05])}
MIXED_N, MIXED_SEED = 6, 7
# Monte Carlo draws for the moments of a distribution; 4 standard errors.
DRAWS, SIGMAS = 4000, 4.0


@pytest.fixture(scope="module")
def base() -> heli.Scenario:
    return heli.preset("case_b_proposed").with_(SHORT)


@pytest.fixture(scope="module")
def mixed(base) -> pd.DataFrame:
    """The local reference every other executor must reproduce exactly."""
    return sweep(base, MIXED, n=MIXED_N, seed=MIXED_SEED)


def _runs(base, vary, n=None, seed=0):
    return plan(normalise(base, vary), n, seed)


def test_lists_make_the_full_grid_first_axis_slowest(base) -> None:
    vary = {"observer.r1": [0.08, 0.8, 1.8], "observer.r2": [0.001, 0.01]}
    df = sweep(base, vary)
    assert list(df["run"]) == list(range(6))
    assert list(zip(df["observer.r1"], df["observer.r2"])) == list(product(*vary.values()))
    assert (df["status"] == "ok").all() and (df["message"] == "").all()
    # a grid with distributions: n draws per grid point, grid point = run // n
    runs = _runs(base, {"observer.r1": [0.08, 0.8], "fault.lam": uniform(0.3, 0.95)}, n=3)
    assert [r.values["observer.r1"] for r in runs] == [0.08] * 3 + [0.8] * 3
    # the row is the run of its configuration: same numbers as heli.simulate
    row = df.iloc[4]
    result = heli.simulate(configure(base, {"observer.r1": row["observer.r1"], "observer.r2": row["observer.r2"]}))
    assert row["tracking_rms_post_0"] == result.metrics["tracking_rms_post"][0]
    assert row["lambda_hat_final"] == result.metrics["lambda_hat_final"]


def test_channel_paths_set_one_entry(base) -> None:
    s = configure(base, {"dead_zone.br[1]": 1.2, "fault.lam": 0.5})
    assert s.dead_zone.br == (base.dead_zone.br[0], 1.2) and s.fault.lam == (0.5, 0.5)


def test_draws_follow_their_law_and_their_run_seed(base) -> None:
    vary = {"fault.lam": uniform(0.3, 0.95), "observer.r2": log_uniform(1e-4, 1e-1),
            "controller.c1": normal(40.0, 4.0), "controller.kind": choice(["proposed", "comparison"])}
    runs = _runs(base, vary, n=DRAWS, seed=11)
    lam = np.array([r.values["fault.lam"] for r in runs])
    r2 = np.log10([r.values["observer.r2"] for r in runs])
    c1 = np.array([r.values["controller.c1"] for r in runs])
    assert lam.min() >= 0.3 and lam.max() < 0.95
    assert r2.min() >= -4 and r2.max() < -1
    assert abs(r2.mean() + 2.5) < SIGMAS * (3 / math.sqrt(12)) / math.sqrt(DRAWS)  # uniform in log
    assert abs(c1.mean() - 40.0) < SIGMAS * 4.0 / math.sqrt(DRAWS)
    assert {r.values["controller.kind"] for r in runs} == {"proposed", "comparison"}
    # a run's draw is reproducible from its seed alone, and the seed from (seed, run)
    r = runs[123]
    assert r.seed == run_seed(11, 123)
    rng = np.random.default_rng(r.seed)
    assert r.values["fault.lam"] == float(rng.uniform(0.3, 0.95))
    # independent of n and of the other runs; different for another seed
    assert [x.values for x in _runs(base, vary, n=5, seed=11)] == [x.values for x in runs[:5]]
    assert _runs(base, vary, n=5, seed=12)[0].values != runs[0].values


@pytest.mark.parametrize("vary, n, field, words", [
    ({"observer.r3": [1.0]}, None, "observer.r3", "unknown key 'observer.r3'"),
    ({"observer": {"r3": [1.0]}}, None, "observer.r3", "unknown key 'observer.r3'"),
    ({"fault.lam[2]": [0.5]}, None, "fault.lam[2]", "index 2 is out of range"),
    ({"observer.r1[0]": [0.5]}, None, "observer.r1[0]", "is not a list"),
    ({"observer.r1": {"uniform": [2.0, 1.0]}}, 2, "observer.r1", "uniform needs low < high"),
    ({"observer.r2": {"log_uniform": [0.0, 1.0]}}, 2, "observer.r2", "0 < low < high"),
    ({"observer.r1": {"gaussian": [1.0, 0.1]}}, 2, "observer.r1", "'gaussian' is not a distribution"),
    ({"observer.r1": {"normal": [1.0]}}, 2, "observer.r1", "normal takes a list of 2 numbers"),
    ({"observer.r1": 0.5}, None, "observer.r1", "must be a list of values or a distribution"),
    ({"observer.r1": []}, None, "observer.r1", "at least one value"),
    ({"observer.r1": uniform(0.1, 1.0)}, None, "n", "n (the number of draws) is required"),
])
def test_bad_vary_is_a_config_error_naming_the_path(base, vary, n, field, words) -> None:
    with pytest.raises(heli.ConfigError) as e:
        sweep(base, vary, n=n)
    assert e.value.field == field and words in str(e.value)


def test_bad_arguments(base) -> None:
    for kwargs, field in [({"keep": "all"}, "keep"), ({"chunk_size": 0}, "chunk_size"),
                          ({"workers": 0}, "workers"), ({"seed": -1}, "seed"), ({"executor": 3}, "executor")]:
        with pytest.raises(heli.ConfigError) as e:
            sweep(base, {"observer.r1": [0.8]}, **kwargs)
        assert e.value.field == field


def test_invalid_and_diverged_runs_are_rows(mixed) -> None:
    assert set(mixed["status"]) == {"ok", "diverged", "invalid"}
    bad = mixed[mixed["status"] == "invalid"]
    assert (bad["field"] == "observer.P11").all() and (bad["observer.P11"] <= 0).all()
    assert all(m.startswith("observer.P11 must be > 0, got -") for m in bad["message"])
    gone = mixed[mixed["status"] == "diverged"]
    assert (gone["simulation.divergence_limit"] == 0.05).all()
    assert all(m.startswith("diverged at t = ") for m in gone["message"])
    assert gone["tracking_rms_post_0"].isna().all() and gone["t_diverged"].notna().all()
    ok = mixed[mixed["status"] == "ok"]
    assert ok["tracking_rms_post_1"].notna().all() and (ok["message"] == "").all()


@pytest.mark.parametrize("how", ["one thread, chunks of 1", "threads", "processes"])
def test_results_are_bit_identical_whatever_runs_them(base, mixed, how) -> None:
    if how == "one thread, chunks of 1":
        other = sweep(base, MIXED, n=MIXED_N, seed=MIXED_SEED, workers=1, chunk_size=1)
    elif how == "threads":
        with ThreadPoolExecutor(3) as ex:
            other = sweep(base, MIXED, n=MIXED_N, seed=MIXED_SEED, executor=ex, chunk_size=5)
    else:
        with ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("spawn")) as ex:
            other = sweep(base, MIXED, n=MIXED_N, seed=MIXED_SEED, executor=ex, chunk_size=2, workers=2)
    pd.testing.assert_frame_equal(other, mixed, check_exact=True)


def test_adaptive_runs_are_bit_identical_whatever_runs_them(base) -> None:
    """The adaptive pair is deterministic: its step sizes, and so every
    number, are the same in one thread, in a thread pool and in processes,
    and each row is the run of its own configuration."""
    dp5 = base.with_({"simulation.integrator": "dp5", "simulation.rtol": 1e-6})
    vary = {"observer.r1": [0.08, 0.8], "fault.lam": uniform(0.4, 0.9)}
    local = sweep(dp5, vary, n=2, seed=3, workers=1, chunk_size=1)
    assert (local["status"] == "ok").all()
    with ThreadPoolExecutor(2) as ex:
        threads = sweep(dp5, vary, n=2, seed=3, executor=ex, chunk_size=1)
    with ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("spawn")) as ex:
        processes = sweep(dp5, vary, n=2, seed=3, executor=ex, chunk_size=2, workers=2)
    pd.testing.assert_frame_equal(threads, local, check_exact=True)
    pd.testing.assert_frame_equal(processes, local, check_exact=True)
    row = local.iloc[3]
    alone = heli.simulate(configure(dp5, {p: row[p] for p in vary}))
    assert row["tracking_rms_post_0"] == alone.metrics["tracking_rms_post"][0]
    assert row["peak_u_1"] == alone.metrics["peak_u"][1]


def test_parquet_round_trip(mixed, tmp_path) -> None:
    hs.save(mixed, tmp_path / "r.parquet")
    back = hs.load(tmp_path / "r.parquet")
    pd.testing.assert_frame_equal(back, mixed, check_exact=True)
    info = hs.description(back)
    assert info["seed"] == MIXED_SEED and info["n"] == MIXED_N
    assert info["vary"]["observer.P11"] == {"normal": [300.0, 300.0]}
    with pytest.raises(heli.ConfigError):
        hs.save(mixed, tmp_path / "r.nc")


def test_trajectories_dataset_and_its_files(base, mixed, tmp_path) -> None:
    ds = sweep(base, MIXED, n=MIXED_N, seed=MIXED_SEED, keep="trajectories")
    assert ds["x_theta_dot"].dims == ("run", "time") and ds["u"].dims == ("run", "time", "channel")
    assert ds["x_theta_dot"].attrs["units"] == "rad/s" and ds["x_hat_psi"].attrs["units"] == "rad"
    x = np.stack([ds[f"x_{c}"].values for c in STATE_COMPONENTS], axis=-1)  # (run, time, state)
    assert ds.sizes["time"] == round(base.simulation.t_end / base.simulation.record_dt) + 1
    pd.testing.assert_frame_equal(hs.frame_of(ds), mixed, check_exact=True)
    status = ds["status"].values
    assert np.isnan(x[status == "invalid"]).all()
    k = int(np.flatnonzero(status == "diverged")[0])
    assert np.isnan(x[k, -1]).all()  # padded after the last sane sample
    k = int(np.flatnonzero(status == "ok")[0])
    values = {p: ds[p].values[k].item() for p in MIXED}
    truth = heli.simulate(configure(base, values))
    np.testing.assert_array_equal(x[k], truth.x)
    np.testing.assert_array_equal(ds["lambda_hat"].values[k], truth.lambda_hat)
    for name in ("r.nc", "r.zarr"):
        hs.save(ds, tmp_path / name)
        assert hs.load(tmp_path / name).identical(ds), name


def test_progress_bar_only_when_asked(base, capsys, monkeypatch) -> None:
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)  # not even on a terminal
    sweep(base, {"observer.r1": [0.8]})
    assert capsys.readouterr().err == ""
    sweep(base, {"observer.r1": [0.8, 1.8]}, progress=True)
    assert "2/2" in capsys.readouterr().err


def test_run_sweep_is_the_function_and_calling_the_module_is_deprecated(base) -> None:
    import inspect

    assert heli.run_sweep is sweep and inspect.isfunction(heli.run_sweep)
    assert list(inspect.signature(heli.run_sweep).parameters)[:3] == ["base", "vary", "n"]
    with pytest.warns(DeprecationWarning, match=r"heli\.run_sweep"):
        called = hs(base, {"observer.r1": [0.8]})
    pd.testing.assert_frame_equal(called, sweep(base, {"observer.r1": [0.8]}))


def _cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "heli.cli", *args], capture_output=True, text=True)


def _spec(tmp_path, scenario: heli.Scenario) -> str:
    scenario.save(tmp_path / "short.toml")
    (tmp_path / "spec.toml").write_text(
        'base = "short.toml"\nn = 2\nseed = 5\n\n[set]\n"observer.r2" = 0.01\n\n'
        '[vary]\n"observer.r1" = [0.08, 0.8, 1.8]\n"fault.lam" = { uniform = [0.3, 0.95] }\n')
    return str(tmp_path / "spec.toml")


def test_cli_sweep_and_plots(base, tmp_path) -> None:
    spec = _spec(tmp_path, base)
    out = _cli("sweep", spec, "--out", str(tmp_path / "r.parquet"), "--workers", "1")
    assert out.returncode == 0, out.stderr
    assert "6 runs (6 ok, 0 diverged, 0 invalid)" in out.stdout
    df = hs.load(tmp_path / "r.parquet")
    expected = sweep(base.with_({"observer.r2": 0.01}), {"observer.r1": [0.08, 0.8, 1.8],
                                                           "fault.lam": uniform(0.3, 0.95)}, n=2, seed=5)
    pd.testing.assert_frame_equal(df, expected, check_exact=True)
    fig = tmp_path / "heat.png"
    out = _cli("plot-sweep", str(tmp_path / "r.parquet"), "--x", "observer.r1", "--y", "fault.lam",
               "--metric", "tracking_rms_post_0", "--hist", "lambda_hat_final", "--out", str(fig))
    assert out.returncode == 0, out.stderr
    out = _cli("plot-sweep", str(tmp_path / "r.parquet"), "--hist", "lambda_settle_time")
    assert out.returncode == 0, out.stderr
    for png in (fig, tmp_path / "r.lambda_settle_time.png"):
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000


def test_cli_errors_name_the_field(base, tmp_path) -> None:
    (tmp_path / "bad.toml").write_text('[vary]\n"observer.r3" = [1.0]\n')
    out = _cli("sweep", str(tmp_path / "bad.toml"), "--out", str(tmp_path / "r.parquet"))
    assert out.returncode == 2 and "unknown key 'observer.r3'" in out.stderr
    spec = _spec(tmp_path, base)
    out = _cli("plot-sweep", str(tmp_path / "missing.parquet"), "--hist", "x")
    assert out.returncode == 2 and "no such results file" in out.stderr
    out = _cli("sweep", spec, "--out", str(tmp_path / "r.nc"))
    assert out.returncode == 2 and "writes parquet" in out.stderr


@pytest.fixture(scope="module")
def cluster():
    distributed = pytest.importorskip("dask.distributed")
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       host="127.0.0.1", dashboard_address=None)
    try:
        yield cluster
    finally:
        cluster.close()


def test_dask_cluster_gives_the_local_results_exactly(base, mixed, cluster, tmp_path) -> None:
    from dask.distributed import Client

    with Client(cluster) as client:
        remote = sweep(base, MIXED, n=MIXED_N, seed=MIXED_SEED, executor=client.get_executor(), chunk_size=3)
    pd.testing.assert_frame_equal(remote, mixed, check_exact=True)
    spec = _spec(tmp_path, base)
    out = _cli("sweep", spec, "--out", str(tmp_path / "d.parquet"), "--scheduler", cluster.scheduler_address)
    assert out.returncode == 0, out.stderr
    out = _cli("sweep", spec, "--out", str(tmp_path / "l.parquet"))
    assert out.returncode == 0, out.stderr
    pd.testing.assert_frame_equal(hs.load(tmp_path / "d.parquet"), hs.load(tmp_path / "l.parquet"),
                                  check_exact=True)


# -- planning counts before it allocates (issue 29) ------------------------------------------------

HUGE = {
    "a 1000 x 1000 grid": ({"observer.r1": list(np.linspace(0.1, 1.0, 1000)),
                            "observer.P11": list(np.linspace(1.0, 300.0, 1000))}, None, 10**6),
    "10**9 draws": ({"observer.P11": uniform(1.0, 300.0)}, 10**9, 10**9),
    "20 axes x 3 values": ({f"plant.{k}": [1.0, 1.1, 1.2] for k in ("m", "G", "l", "Jp", "Jy", "Kpp", "Kpy",
                                                                    "Kyp", "Kyy", "Dpp", "Dyy", "Ksp")}
                           | {f"observer.{k}": [1.0, 2.0, 3.0] for k in ("r1", "r2", "P11", "P12", "P21", "P22")}
                           | {f"controller.{k}": [1.0, 2.0, 3.0] for k in ("c1", "c2")}, None, 3**20),
}


@pytest.mark.parametrize("case", list(HUGE))
def test_a_sweep_over_max_runs_is_refused_before_anything_is_made(base, case) -> None:
    from heli.errors import ConfigError

    vary, n, count = HUGE[case]
    if count <= 10**6:  # the 1000 x 1000 grid is exactly the default: one more draw is over
        n = 2
        count *= 2
    assert case != "20 axes x 3 values" or len(vary) == 20
    with pytest.raises(ConfigError) as e:
        hs.sweep(base, vary, n=n)
    assert e.value.field == "max_runs" and e.value.value == count
    assert f"{count:,} runs" in str(e.value) and "max_runs" in str(e.value)


def test_max_runs_raises_the_bound(base) -> None:
    from heli.errors import ConfigError

    vary = {"observer.r1": [0.8, 1.2, 1.6]}
    with pytest.raises(ConfigError, match="3 runs"):
        hs.sweep(base.with_({"simulation.t_end": 0.05, "fault.Tf": 0.02}), vary, max_runs=2)
    assert len(hs.sweep(base.with_({"simulation.t_end": 0.05, "fault.Tf": 0.02}), vary, max_runs=3)) == 3
    with pytest.raises(ConfigError, match="max_runs must be an integer >= 1"):
        hs.sweep(base, vary, max_runs=0)


def test_the_plan_makes_each_run_when_asked(base) -> None:
    """A plan of 10**6 runs is made at once; a run is the same made alone or in order."""
    specs = normalise(base, {"observer.r1": [0.8, 1.2], "observer.P11": normal(300.0, 30.0)})
    runs = plan(specs, 500_000, 7)
    assert len(runs) == 10**6
    last = runs[10**6 - 1]
    assert last.values["observer.r1"] == 1.2 and last.seed == run_seed(7, 10**6 - 1)
    first = list(runs[:6])
    assert [runs[i] for i in (5, 3, 1)] == [first[5], first[3], first[1]]


def test_heli_sweep_refuses_n_1e12(tmp_path) -> None:
    (tmp_path / "spec.toml").write_text('n = 1000000000000\n[vary]\n"observer.P11" = { uniform = [1.0, 300.0] }\n')
    out = subprocess.run([sys.executable, "-m", "heli.cli", "sweep", str(tmp_path / "spec.toml"), "--out",
                          str(tmp_path / "r.parquet")], capture_output=True, text=True, timeout=60)
    assert out.returncode == 2 and "1,000,000,000,000 runs" in out.stderr and "--max-runs" in out.stderr
    assert out.stderr.count("\n") == 1 and not (tmp_path / "r.parquet.parts").exists()
