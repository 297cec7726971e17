"""The order check: each case of :data:`..planning.convergence.CONVERGENCE_CASES`
at the steps of :data:`..planning.convergence.ORDER_STEPS` (2e-4, 1e-4, 5e-5,
2.5e-5 s), metric by metric, and the observed order p = log2(|m(2e-4) - m(1e-4)| / |m(1e-4) - m(5e-5)|).
RK4 is fourth order; :data:`.rules.MIN_ORDER` is the least p accepted of a
metric that is not set by a spike or located on a chord (those are shown,
excluded). A metric whose p is low is judged again one halving further down
(1e-4, 5e-5, 2.5e-5 s): if it meets the rule there, its status is "from dt"
(2 dt lies outside the asymptotic range, dt inside), shown as such."""

from __future__ import annotations

import math
from dataclasses import dataclass

from ...run.result import METRIC_TABLE
from ..planning.convergence import CONVERGENCE_CASES, HALF_STEP, ORDER_STEPS, dt_label
from ..running.store import Entry
from .finding import fmt
from .rules import MIN_ORDER, ROUND_OFF, ROUND_OFF_ABS, SPIKE_RATIO

__all__ = ["COMPARED", "OrderRow", "compare", "order_rows", "EXCLUDED", "GRID_SUFFIX", "show_order"]

#: The metrics whose order is checked.
_CHECKED = ("tracking_rms_pre", "tracking_rms_post", "tracking_max_post", "observer_rms_pre",
            "observer_rms_post", "lambda_settle_time", "lambda_hat_final", "peak_u", "peak_u_applied")

#: (metric, component names, unit of each component), from the core's metric
#: table ("" for a scalar's name and for a pure number's unit).
COMPARED: tuple[tuple[str, tuple[str, ...], tuple[str, ...]], ...] = tuple(
    (e["name"], tuple(e["components"]) or ("",), tuple("" if u == "1" else u for u in e["units"]))
    for name in _CHECKED for e in METRIC_TABLE if e["name"] == name
)
#: The RMS metrics also recomputed on the recorded samples (Measures.grid_rms).
_GRID = ("tracking_rms_pre", "tracking_rms_post", "observer_rms_pre", "observer_rms_post")
GRID_SUFFIX = " (record grid)"
#: Statuses that leave a metric out of the rule, and why (the report prints these).
EXCLUDED = {
    "spike": "set by a spike: the peak over every step lies above the peak on the recorded "
             f"samples by more than {SPIKE_RATIO - 1:.0%}, so it is a spike narrower than the "
             "record interval, resolved only by the step itself (an observed order says nothing "
             "about the integration elsewhere)",
    "chord": "a crossing time, located by linear interpolation between the steps on either "
             "side of it: second order in dt (the chord's error), whatever the integrator's order",
}
_PASS = {"order", "exact", "round-off", "undefined", "from dt", *EXCLUDED}


@dataclass(frozen=True)
class OrderRow:
    case: str
    metric: str
    unit: str
    values: tuple  # at 2 dt, dt, dt / 2, dt / 4 (None: not defined)
    order: float | None
    status: str    # "order", "from dt", "low order", "exact", "round-off", "undefined", "diverged", or EXCLUDED
    note: str = ""

    @property
    def passed(self) -> bool:
        return self.status in _PASS


def _components(value, n: int) -> list:
    if isinstance(value, (list, tuple)):
        return list(value)
    return [value] * n if n == 1 else [None] * n


def _order(a: float, b: float, c: float) -> tuple[float | None, str]:
    """p from the values at 2 h, h, h / 2."""
    d1, d2 = abs(a - b), abs(b - c)
    if d1 == 0 and d2 == 0:
        return None, "exact"
    if max(d1, d2) <= max(ROUND_OFF * max(abs(a), abs(b), abs(c)), ROUND_OFF_ABS):
        return None, "round-off"
    p = math.inf if d2 == 0 else (-math.inf if d1 == 0 else math.log2(d1 / d2))
    return p, "order" if p >= MIN_ORDER else "low order"


def _judged(v: tuple) -> tuple[float | None, str, str]:
    """(p, status, note) on the first three steps, and a low order judged
    again on the last three when there are four."""
    p, status = _order(*v[:3])
    if status != "low order" or len(v) < 4:
        return p, status, ""
    p2, status2 = _order(*v[1:4])
    if status2 == "low order":
        return p, status, f"on dt, dt / 2, dt / 4 too: p = {show_order(p2)}"
    return p, "from dt", (f"2 dt lies outside the asymptotic range: on dt, dt / 2, dt / 4 "
                          f"p = {show_order(p2)} ({status2})")


def show_order(p: float | None) -> str:
    if p is None:
        return "n/a"
    return "inf" if math.isinf(p) else f"{p:.2f}"


def _spike(runs: list[Entry], name: str, j: int) -> str:
    """The spike note of a peak metric, "" if its peak is on the recorded samples."""
    worst = max(runs, key=lambda e: e.metrics["peak_u"][j] / max(e.measures.peak_u_recorded[j], 1e-300))
    step, grid = worst.metrics["peak_u"][j], worst.measures.peak_u_recorded[j]
    if step <= SPIKE_RATIO * grid:
        return ""
    dt = worst.scenario.simulation.dt
    return (f"at dt = {dt:g} s the peak over every step is {fmt(step)} V, on the recorded samples "
            f"{fmt(grid)} V (there at t = {worst.measures.t_peak_u[j]:.3f} s, Tf = "
            f"{worst.scenario.fault.Tf:g} s)")


def compare(case: str, runs: list[Entry]) -> list[OrderRow]:
    """One row per metric component, then the RMS metrics on the record grid;
    ``runs`` at 2 dt, dt, dt / 2 (and dt / 4, see :func:`_judged`)."""
    if any(e.diverged for e in runs):
        why = "; ".join(f"dt = {e.scenario.simulation.dt:g} s: {e.divergence}" for e in runs if e.diverged)
        return [OrderRow(case, "every metric", "", (None,) * len(runs), None, "diverged", why)]
    rows: list[OrderRow] = []
    for grid in (False, True):
        for name, parts, units in COMPARED:
            if grid and name not in _GRID:
                continue
            got = [e.measures.grid_rms.get(name) if grid else e.metrics.get(name) for e in runs]
            for j, (part, unit) in enumerate(zip(parts, units)):
                label = (f"{name}[{part}]" if part else name) + (GRID_SUFFIX if grid else "")
                v = tuple(_components(g, len(parts))[j] for g in got)
                if all(x is None for x in v):
                    rows.append(OrderRow(case, label, unit, v, None, "undefined"))
                    continue
                if any(x is None for x in v):
                    rows.append(OrderRow(case, label, unit, v, None, "low order", "defined at some steps only"))
                    continue
                p, status, note = _judged(v)
                if name.startswith("peak_u") and (spike := _spike(runs, name, j)):
                    status, note = "spike", spike
                elif name == "lambda_settle_time":
                    status = "chord"
                    steps = [abs(v[k] - v[k + 1]) / runs[k + 1].scenario.simulation.dt for k in range(2)]
                    note = "changes by " + ", then ".join(f"{s:.2g}" for s in steps) + " of a step"
                rows.append(OrderRow(case, label, unit, v, p, status, note))
    return _diagnose(rows)


def _diagnose(rows: list[OrderRow]) -> list[OrderRow]:
    """A low order of a core RMS metric, set beside the same RMS on the record grid."""
    grid = {(r.case, r.metric[: -len(GRID_SUFFIX)]): r for r in rows if r.metric.endswith(GRID_SUFFIX)}
    out = []
    for r in rows:
        g = grid.get((r.case, r.metric))
        if r.status == "low order" and g is not None:
            where = "p = " + ("n/a" if g.order is None else f"{g.order:.2f}") + f" ({g.status})"
            note = (f"the core's mean over every step (first order in dt at its ends); on the "
                    f"record grid {where}" if g.passed else f"on the record grid too: {where}")
            r = OrderRow(r.case, r.metric, r.unit, r.values, r.order, r.status,
                         f"{r.note}; {note}" if r.note else note)
        out.append(r)
    return out


def order_rows(entry) -> list[OrderRow]:
    """Every row of the check; ``entry(set, case)`` gives an :class:`Entry`."""
    rows = []
    for case in CONVERGENCE_CASES:
        dt = entry("main", case).scenario.simulation.dt
        rows += compare(case, [entry(HALF_STEP.name, dt_label(case, dt * f)) for f in ORDER_STEPS])
    return rows

