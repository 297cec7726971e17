"""``heli reproduce --quick``: every file written, a verdict for every claim,
figures that are PNG images of the stated size, a run.toml that loads back
into the same scenarios and redraws a figure identically; and the verdict
rules on hand-made numbers."""

from __future__ import annotations

import difflib
import re
import struct
import sys
from pathlib import Path

import numpy as np
import pytest

import heli
from heli.cli import main
from heli.reproduce import FIGURES, FILES, load_runfile, plan
from heli.reproduce.judging.claims import CLAIMS
from heli.reproduce.judging.rules import FAILS, HOLDS, PARTLY, VERDICTS, tally
from heli.reproduce.running.measures import _excursions, recovery_time
from heli.reproduce.writing.figures import pixel_size

TESTS = Path(__file__).resolve().parent
if str(TESTS) not in sys.path:
    sys.path.insert(0, str(TESTS))
from tool_modules import tool  # noqa: E402

#: One pytest-xdist worker (pyproject.toml: -n auto --dist loadgroup) takes
#: every test of this file, so that its module-scoped runs are made once.
pytestmark = pytest.mark.xdist_group("test_reproduce")

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
#: A figure with lines, labels and a caption is tens of kB; an empty or
#: blank canvas of the same size compresses to a few kB.
MIN_FIGURE_BYTES = 30_000


@pytest.fixture(scope="module")
def quick_plan():
    """``plan(quick=True)``, made once for the module (a few CPU-seconds each)."""
    return plan(quick=True)


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    # Over 10 s (about 40 s and 50 CPU-s on the 2-core machine): the whole
    # command end to end, once for the module, every file of it checked below.
    out = tmp_path_factory.mktemp("reproduce")
    assert main(["reproduce", "--quick", "--out", str(out)]) == 0
    return out


def png_size(path) -> tuple[int, int]:
    """(width, height) from the IHDR chunk, which follows the signature."""
    head = path.read_bytes()[:24]
    assert head[:8] == PNG_SIGNATURE and head[12:16] == b"IHDR", f"{path} is not a PNG"
    return struct.unpack(">II", head[16:24])


#: The quick report as `tools/report_diff.py` reads it (REPORT.md less its
#: timing, metrics.md less wall_s), from the build whose numbers it states.
SNAPSHOT = TESTS / "data" / "quick-report.txt"


def test_the_quick_report_is_unchanged_to_its_printed_digits(quick) -> None:
    """Every verdict, table and number the quick report prints, against the
    kept copy: a change to the speed of anything must leave it as it is.
    When a change of a result is meant, regenerate the copy with
    ``python tools/report_diff.py --snapshot DIR > tests/data/quick-report.txt``
    and say why in the commit."""
    got = tool("report_diff").snapshot(quick).splitlines()
    want = SNAPSHOT.read_text().splitlines()
    diff = [d for d in difflib.unified_diff(want, got, "kept", "now", lineterm="", n=0)]
    assert not diff, (f"the quick report changed ({len(diff)} diff lines; if meant: python tools/report_diff.py "
                      f"--snapshot DIR > tests/data/quick-report.txt):\n" + "\n".join(diff[:80]))


def test_every_file_is_written(quick) -> None:
    from heli.reproduce.writing.design import FIGURE

    expected = set(FILES) | {f"{name}.{ext}" for name in (*FIGURES, FIGURE) for ext in ("png", "svg")}
    written = {p.name for p in quick.iterdir()}
    assert expected <= written, f"missing: {sorted(expected - written)}"
    for name in FILES:
        assert (quick / name).stat().st_size > 0, name


def test_figures_are_images_of_the_expected_size(quick) -> None:
    for name, spec in FIGURES.items():
        png = quick / f"{name}.png"
        assert png.stat().st_size > MIN_FIGURE_BYTES, name
        assert png_size(png) == pixel_size(spec), name
        svg = (quick / f"{name}.svg").read_text()
        assert svg.lstrip().startswith("<?xml") and "</svg>" in svg[-100:], name


def test_each_claim_has_a_verdict_line(quick) -> None:
    report = (quick / "REPORT.md").read_text()
    verdicts = "|".join(re.escape(v) for v in VERDICTS)
    for claim in CLAIMS:
        line = re.search(rf"^\| \d+ \| {re.escape(claim.text)} \| \*\*({verdicts})\*\*", report, re.M)
        assert line, f"no verdict line for {claim.id}"
    assert "## Convergence: the order check" in report and "Result: **" in report
    assert "SIMULATED (not hardware data)" in report
    assert "heli reproduce --figure" in report  # how to regenerate a figure


def test_report_sets_each_measured_run_beside_its_oracle_twin(quick, quick_plan) -> None:
    report = (quick / "REPORT.md").read_text()
    section = report.split("## Measured signals against the oracle")[1].split("\n## ")[0]
    rows = [line for line in section.splitlines()
            if line.startswith("| ") and ("| oracle |" in line or "| measured |" in line)]
    oracle = [r for r in rows if "| oracle |" in r]
    measured = [r for r in rows if "| measured |" in r]
    assert oracle and len(measured) >= len(oracle)
    # the numbers are this run's: the measured B proposed row carries its metrics
    import csv

    rid = quick_plan.index[("measured", "case_b_proposed")]
    with open(quick / "metrics.csv") as f:
        row = next(r for r in csv.DictReader(f) if r["run"] == rid)
    cells = next(r for r in measured if "B proposed" in r).split(" | ")
    assert cells[3] == f"{float(row['lambda_settle_time']):.2f}"
    assert "lambda x Tf sweep" in section


def test_metrics_table_has_one_row_per_run(quick, quick_plan) -> None:
    lines = (quick / "metrics.csv").read_text().splitlines()
    header = lines[0].split(",")
    assert len(lines) - 1 == len(quick_plan.runs)
    for name in heli.run.result.METRIC_NAMES:
        assert any(col == name or col.startswith(name + "_") for col in header), name
    rows = [line for line in (quick / "metrics.md").read_text().splitlines() if line.startswith("| ")]
    assert len(rows) - 1 == len(lines) - 1  # a header line, then one row per run


def test_runfile_loads_back_into_the_same_scenarios(quick, quick_plan) -> None:
    rf = load_runfile(quick / "run.toml")
    assert rf.version == heli.__version__ and rf.quick
    runs = quick_plan.runs
    assert set(rf.runs) == set(runs)
    for run_id, run in runs.items():
        assert rf.runs[run_id] == run.scenario, run_id
        assert rf.members[run_id] == run.members, run_id
    assert set(rf.figures) == set(FIGURES)


def test_a_figure_regenerates_identically_from_run_toml(quick, tmp_path) -> None:
    name = "fig5_case3"
    assert main(["reproduce", "--figure", name, "--from", str(quick / "run.toml"),
                 "--out", str(tmp_path)]) == 0
    assert (tmp_path / f"{name}.png").read_bytes() == (quick / f"{name}.png").read_bytes()


def test_tally() -> None:
    assert tally([True, True]) == HOLDS
    assert tally([True, False]) == PARTLY
    assert tally([False, False]) == FAILS
    assert tally([]) == FAILS  # nothing to judge is not a pass


def test_rail_excursions_merge_short_gaps() -> None:
    t = np.arange(0, 1, 1e-3)
    u = np.zeros_like(t)
    u[100:110] = 30.0   # one excursion
    u[120:130] = -30.0  # 10 ms later: the same one (gaps under 50 ms merge)
    u[500:510] = 40.0   # a second one
    assert _excursions(u, t) == 2
    assert _excursions(np.zeros_like(t), t) == 0


def test_recovery_time_is_when_the_error_stays_in_the_band() -> None:
    s = heli.preset("case_1_2").with_({"fault.Tf": 0.5, "simulation.t_end": 1.5})
    r = heli.simulate(s)
    rec = recovery_time(r)
    assert rec is not None and 0 < rec < 1.0
    band = 0.02 * np.asarray(s.reference.amplitude)
    after = r.t >= s.fault.Tf + rec
    assert (np.abs(r.observer_error[after, :2]) <= band).all()


def test_report_flags_inert_networks_beside_the_verdicts(quick, quick_plan) -> None:
    """Section IV's observer network is inert (the model equals the plant): the
    verdict table says so beside each observer claim, from the runs' shares."""
    report = (quick / "REPORT.md").read_text()
    table = report.split("## Verdicts")[1].split("\n## ")[0]
    observer_rows = [line for line in table.splitlines() if line.startswith("| 1 |")]
    assert observer_rows and "observer network inert in" in observer_rows[0]
    networks = (quick / "networks.md").read_text()
    rid = quick_plan.index[("main", "case_b_proposed")]
    assert f"| main | {rid} |" in networks and "| section_v |" in networks


def test_verdict_table_has_a_design_space_column(quick) -> None:
    report = (quick / "REPORT.md").read_text()
    assert "| design space |" in report
    section = report.split("## Design space of the unstated options")[1].split("\n## ")[0]
    for claim in CLAIMS:
        assert f"| {claim.id} |" in section, claim.id
    assert "not a finding about the paper" in section


def test_the_baselines_claim_is_judged_from_this_runs_numbers(quick) -> None:
    from heli.reproduce.judging.lqr_pid import CLAIM, RULE
    from heli.reproduce.planning.lqr_pid import SETS

    report = (quick / "REPORT.md").read_text()
    section = report.split("## Baselines", 1)[1].split("\n## ", 1)[0]
    assert RULE in section
    rows = [line for line in section.splitlines() if line.startswith(f"| {CLAIM}")]
    assert len(rows) == len(SETS)
    # the quick horizons already show it: the baselines track x_d / lambda
    assert all(f"| **{HOLDS}** |" in row for row in rows)
    for name in SETS:
        assert f"`{name}` (3 s):" in section


def test_each_run_set_uses_its_documented_integrator(quick_plan) -> None:
    """planning/integrators.py: the adaptive pair on the continuous runs of
    the sets it names, RK4 on every other run, and on every run a figure draws."""
    from heli.reproduce.pipeline import figure_inputs
    from heli.reproduce.planning.integrators import DP5, integrator_of

    p = quick_plan
    for run in p.runs.values():
        sim, owner = run.scenario.simulation, run.members[0][0]
        want = "dp5" if integrator_of(owner) == "dp5" and sim.mode == "continuous" else "rk4"
        assert sim.integrator == want, run.id
        if want == "dp5":
            assert (sim.rtol, sim.atol) == (DP5["simulation.rtol"], DP5["simulation.atol"]), run.id
    drawn = {rid for spec in FIGURES.values() for rid in figure_inputs(spec, p).values()}
    assert all(p.runs[rid].scenario.simulation.integrator == "rk4" for rid in drawn)
    for name in ("main", "section_v", "half_dt", "sat24", "measured"):
        assert integrator_of(name) == "rk4", name
