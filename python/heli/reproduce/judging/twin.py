"""The twin's claim, "the Section V controllers work on an Aero 2 with its
measured rotor lag" (docs/twin.md), and what the lag and gain sweeps of
:mod:`..planning.twin` show: the largest lag each controller survives, and
the stable gains of least tracking cost. Every number is read from the runs."""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass

from ..planning.twin import GAIN_CASES, TWIN_CASES, parse_label
from ..running.store import Store
from .rules import FAILED_FRACTION, tally

__all__ = ["CLAIM", "label", "survives", "tracking_text", "GainPoint", "gain_points", "best_gains",
           "lag_rows", "largest", "claim_finding"]

#: The claim row's text.
CLAIM = "the Section V controllers work on an Aero 2 with its measured rotor lag"

_KINDS = {"exp_b_proposed": "proposed", "exp_b_comparison": "comparison",
          "exp_c_no_compensation": "no compensation", "exp_b_lqr": "LQR baseline",
          "exp_b_pid": "PID baseline"}

#: One run of the lag sweep: (tau, its metrics, its tracking bound per channel).
LagRow = tuple[float, dict, tuple[float, float]]


def label(case: str, form: str) -> str:
    """A controller's name in the twin's tables."""
    return _KINDS[case] + (" (measured form)" if form == "measured" else "")


def _bound(amp: tuple[float, float]) -> tuple[float, float]:
    """Tracking "works": RMS after Tf within FAILED_FRACTION of the amplitude."""
    return (FAILED_FRACTION * amp[0], FAILED_FRACTION * amp[1])


def survives(m: dict, bound: tuple[float, float]) -> tuple[bool, bool]:
    """(stable: the run stayed inside its bounds to the end, tracks: and its
    tracking RMS after Tf is within ``bound`` on both channels)."""
    if m.get("diverged"):
        return False, False
    rms = m.get("tracking_rms_post") or (None, None)
    return True, all(r is not None and r <= b for r, b in zip(rms, bound))


def tracking_text(m: dict) -> str:
    """A run's tracking RMS after Tf (pitch / yaw, mrad), or when it diverged."""
    if m.get("diverged"):
        return f"diverged at {m.get('t_diverged', math.nan):.2f} s"
    r = m["tracking_rms_post"]
    return f"{r[0] * 1000:.1f} / {r[1] * 1000:.1f} mrad"


@dataclass(frozen=True)
class GainPoint:
    case: str
    form: str
    c1: float
    c2: float
    P: float
    stable: bool
    tracks: bool
    #: The larger channel's tracking RMS after Tf over its channel's amplitude (inf: diverged).
    cost: float
    rms: tuple[float, float] | None


def _sweep(store: Store, set_name: str) -> Iterator[tuple[str, str, dict[str, float], str]]:
    """(case, form, the point's values, run id) of every run of one of the twin's sweeps."""
    for (s, name), rid in store.plan.index.items():
        if s == set_name:
            yield (*parse_label(name), rid)


def gain_points(store: Store) -> list[GainPoint]:
    """Every run of the gain sweep, judged."""
    out = []
    for case, form, v, rid in _sweep(store, "twin_gains"):
        m, run = store.metrics[rid], store.plan.runs[rid]
        amp = run.scenario.reference.amplitude
        stable, tracks = survives(m, _bound(amp))
        rms = None if not stable else tuple(m["tracking_rms_post"])
        cost = math.inf if rms is None else max(r / a for r, a in zip(rms, amp))
        out.append(GainPoint(case, form, v["c1"], v["c2"], v["P"], stable, tracks, cost, rms))
    return out


def best_gains(store: Store) -> dict[tuple[str, str], GainPoint | None]:
    """Per (case, form): the stable setting of least tracking cost (None: none stable)."""
    best: dict[tuple[str, str], GainPoint | None] = {cf: None for cf in GAIN_CASES}
    for g in gain_points(store):
        b = best.get((g.case, g.form))
        if g.stable and (b is None or g.cost < b.cost):
            best[(g.case, g.form)] = g
    return best


def lag_rows(store: Store, case: str, form: str) -> list[LagRow]:
    """One controller's runs of the lag sweep, by tau."""
    rows = [(v["tau"], store.metrics[rid], _bound(store.plan.runs[rid].scenario.reference.amplitude))
            for c, f, v, rid in _sweep(store, "twin_lag") if (c, f) == (case, form)]
    return sorted(rows, key=lambda r: r[0])


def largest(rows: list[LagRow]) -> tuple[str, str]:
    """(largest tau it stays stable at, largest tau it tracks at), each with
    every smaller tau of the sweep also survived."""
    out = []
    for k in (0, 1):
        ok = None
        for tau, m, bound in rows:
            if not survives(m, bound)[k]:
                break
            ok = tau
        out.append("none" if ok is None else f"{ok:g} s")
    return out[0], out[1]


def claim_finding(store: Store, sets: tuple[tuple[str, str], ...] = (("oracle", "twin"), ("measured", "twin_measured"))
                  ) -> tuple[str, str, list[tuple]]:
    """(verdict, measured summary, rows) of :data:`CLAIM` on the twin's runs
    (or on the (form, run set) pairs ``sets``: the identified twin's)."""
    rows, met = [], []
    for form, set_name in sets:
        for case in TWIN_CASES:
            run = store.plan.run_of(set_name, case)
            m = store.metrics[run.id]
            stable, tracks = survives(m, _bound(run.scenario.reference.amplitude))
            met.append(tracks)
            rows.append((label(case, form), "yes" if stable else "no", "yes" if tracks else "no",
                         tracking_text(m)))
    verdict = tally(met)
    return verdict, f"{sum(met)} of {len(met)} controllers stay stable and track", rows
