"""The checks behind ``heli reproduce``'s audit, each at a fixed, modest cost:
the order check on a short Case B run, the design space's construction and
shared runs, a diverged run printed as its divergence, never its numbers, and
the design-space counts on hand-made verdicts."""

from __future__ import annotations

import collections

import heli
from heli.reproduce.judging.claims import CLAIMS
from heli.reproduce.judging.convergence import GRID_SUFFIX, compare
from heli.reproduce.judging.design import CONTROL_CLAIMS, summarise
from heli.reproduce.judging.finding import NO_NUMBER, Finding, num, shown
from heli.reproduce.judging.rules import FAILS, HOLDS, MIN_ORDER, PARTLY
from heli.reproduce.planning.assemble import plan
from heli.reproduce.planning.cases import SECTION_IV, SECTION_IV_MAP
from heli.reproduce.planning.convergence import ORDER_STEPS
from heli.reproduce.planning.design import (FACTORS, SIZE, design_variants, point_of, points, singles,
                                            used_overrides)
from heli.reproduce.running.measures import measure
from heli.reproduce.running.store import Entry
from heli.reproduce.writing.tables import _cells

#: Case B with the fault early and the run ending shortly after it: the three
#: steps of the order check cost about a second in all.
SHORT_B = {"fault.Tf": 1.0, "simulation.t_end": 1.2}


def _entries(case: str) -> list[Entry]:
    base = heli.preset(case).with_(SHORT_B)
    out = []
    for factor in ORDER_STEPS:
        s = base.with_({"simulation.dt": base.simulation.dt * factor})
        r = heli.simulate(s)
        out.append(Entry(case, s.name, (case,), s, r.metrics, measure(r)))
    return out


def _orders(rows, names) -> dict:
    return {r.metric: r for r in rows if r.metric in names}


def test_rms_metrics_converge_at_fourth_order() -> None:
    """Tracking and observer (e1, e2) RMS before the fault, on the recorded
    samples (the same instants at every step): observed order >= MIN_ORDER."""
    rows = compare("case_b_comparison", _entries("case_b_comparison"))
    names = {f"{m}[{c}]{GRID_SUFFIX}" for m, parts in (("tracking_rms_pre", ("theta", "psi")),
                                                       ("observer_rms_pre", ("e1", "e2")))
             for c in parts}
    got = _orders(rows, names)
    assert set(got) == names
    for name, r in got.items():
        assert r.status in ("order", "round-off", "exact"), (name, r)
        assert r.order is None or r.order >= MIN_ORDER, (name, r.order)


def test_core_rms_metrics_converge_at_fourth_order() -> None:
    """The core's own RMS metrics: taken over the record_dt grid (the same
    instants at every step), they converge with RK4's order too. (Summed over
    every integration step, a rectangle rule, they were first order.)"""
    rows = compare("case_b_comparison", _entries("case_b_comparison"))
    names = {"tracking_rms_pre[theta]", "tracking_rms_pre[psi]", "observer_rms_pre[e1]",
             "observer_rms_pre[e2]"}
    for name, r in _orders(rows, names).items():
        assert r.passed, (name, r.order)


def test_design_has_48_distinct_points_default_first() -> None:
    pts = points()
    assert len(pts) == SIZE >= 48 and len(set(pts)) == len(pts)
    assert pts[0] == tuple(f.default for f in FACTORS)
    # the whole range x width plane at the other defaults (the figure's plane)
    others = tuple(f.default for f in FACTORS[2:])
    plane = {p[:2] for p in pts if p[2:] == others}
    assert plane == {(r, w) for r in FACTORS[0].levels for w in FACTORS[1].levels}
    # every value of every option alone, and every value drawn with others
    assert set(singles()) <= set(pts)
    mixed = [p for p in pts if sum(a != f.default for a, f in zip(p, FACTORS)) >= 2]
    for i, f in enumerate(FACTORS):
        assert set(collections.Counter(p[i] for p in mixed)) == set(f.levels), f.name
    assert points() == pts  # seeded: the same design every run


def test_design_points_are_variants_of_the_plan() -> None:
    p = plan()
    variants = [v for v in p.sets.values() if v.kind == "design"]
    assert [v.name for v in variants] == [v.name for v in design_variants()]
    control = {c for claim in CLAIMS if claim.id in CONTROL_CLAIMS for c in claim.needs(SECTION_IV_MAP)}
    for v in variants:
        assert control <= set(v.cases) and all((v.name, c) in p.index for c in v.cases)
    # the design's networks are Section IV's, for every case
    base = heli.preset("case_b_proposed").rbf
    assert all(heli.preset(c).rbf == base for c in SECTION_IV)


def test_unused_overrides_are_left_out_and_change_nothing() -> None:
    comparison = heli.preset("case_b_comparison").with_({"simulation.t_end": 0.05})
    o = {"rbf.controller.width": 2.8, "observer.h_law": "printed"}
    assert used_overrides(comparison, o) == {"observer.h_law": "printed"}
    uncompensated = heli.preset("case_c_no_compensation")
    assert used_overrides(uncompensated, o) == {"rbf.controller.width": 2.8}
    a = heli.simulate(comparison)
    b = heli.simulate(comparison.with_({"rbf.controller.width": 2.8}))
    assert a.metrics == b.metrics and (a.u == b.u).all()


_DIVERGED = {"diverged": True, "t_diverged": 3.76, "diverged_reason": "simulation.envelope.pitch",
             "diverged_value": 0.87, "diverged_bound": 0.86, "tracking_rms_pre": None}


def test_a_diverged_run_shows_its_divergence_never_numbers() -> None:
    s = heli.preset("case_b_proposed")
    e = Entry("case_b_proposed", "x", ("case_b_proposed",), s, _DIVERGED, None)
    text = "diverged at t = 3.76 s (simulation.envelope.pitch: 0.87 > 0.86)"
    assert e.divergence == text
    assert shown(e, ("1.0", "2.0")) == (text, NO_NUMBER)
    assert num(e, "0.5") == text
    row = {"run": "x", "set": "s", "cases": "c", "status": "diverged", "t_end": 30.0, "wall_s": 0.3,
           "tracking_rms_pre_0": None, "t_diverged": 3.76, "diverged_value": 0.87,
           "diverged_bound": 0.86, "diverged_reason": "simulation.envelope.pitch"}
    cells = _cells(row, list(row))
    assert cells[3] == text and all(c == "-" for c in cells[6:])


def test_design_counts_and_the_values_that_move_a_verdict() -> None:
    variants = design_variants()
    c2 = next(i for i, f in enumerate(FACTORS) if f.option == "controller.c2_sign")

    findings = {}
    for v in variants:
        printed = point_of(v)[c2] == "printed"
        findings[v.name] = {"comparison_overshoot": Finding(PARTLY if printed else FAILS, "")}
    space = summarise(findings, variants)["comparison_overshoot"]
    assert space.default == FAILS and space.n == len(variants)
    assert space.counts[HOLDS] == 0 and space.counts[PARTLY] == space.flipped
    assert [(f.option, lv, v) for f, lv, v in space.moves] == [("controller.c2_sign", "printed", PARTLY)]
    by = {(f.option, lv): (k, n) for f, lv, k, n in space.by_level}
    k, n = by[("controller.c2_sign", "printed")]
    assert k == n == sum(point_of(v)[c2] == "printed" for v in variants)


def test_a_diverged_order_check_row_fills_every_step_column() -> None:
    """A case whose run diverged is one row, with a value cell per step of
    the check (the table's columns), none of them a number."""
    s = heli.preset("case_b_proposed")
    runs = [Entry("case_b_proposed", "x", ("case_b_proposed",), s, _DIVERGED, None)] * len(ORDER_STEPS)
    (row,) = compare("case_b_proposed", runs)
    assert row.status == "diverged" and not row.passed
    assert row.values == (None,) * len(ORDER_STEPS)
    assert "diverged at t = 3.76 s" in row.note
