"""What works on the machine (docs/ftc-machine.md): every controller of
:mod:`..planning.machine` judged on the twin, the rotor lag, the wind, the
drawn twins and the identified twin, and the claim "a controller in heli
tracks on the twin within the paper's accuracy after the fault". Tracking is
judged from Tf + 1 s to the end of the run (the measures'
``tracking_rms_settled``); every number is read from the runs."""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from ..planning.machine import CONTROLLERS
from ..planning.twin import parse_label
from ..running.machine import MachineMeasures
from ..running.store import Store
from .rules import ACCURATE_FRACTION, HOLDS, FAILS

__all__ = ["CLAIM", "SWEEP_FRACTION", "LABELS", "Judged", "judged", "point_rows", "largest_point",
           "MonteCarlo", "monte_carlo", "claim_finding"]

#: The claim row's text.
CLAIM = "a controller in heli tracks on the twin within the paper's accuracy after the fault"
#: "Tracks" in the sweeps and the Monte Carlo (the issue's 5 %); on the twin
#: and the identified twin the paper's accuracy, ACCURATE_FRACTION (2 %).
SWEEP_FRACTION = 0.05

LABELS = {"exp_b_proposed": "proposed (V.B gains)", "exp_b_comparison": "comparison (V.B gains)",
          "exp_b_lqr": "LQR baseline", "exp_b_pid": "PID baseline",
          "exp_b_ftc_twin": "lag-aware backstepping (ftc)",
          "exp_b_ftlqr_twin": "fault-tolerant LQ servo (ftlqr)"}


@dataclass(frozen=True)
class Judged:
    """One run: stable (inside its bounds to the end), tracks (RMS from Tf + 1 s
    within ``fraction`` of the amplitude on both channels), that RMS over
    the amplitude per channel, lambda_hat's settle time (s, the core's; None:
    not settled), the peaks of |u| (V) and of the current (A; None where the
    run did not replay it), and how it diverged."""

    stable: bool
    tracks: bool
    relative: tuple[float, float] | None
    rms: tuple[float, float] | None
    settle: float | None
    peak_u: float
    peak_current: float | None
    divergence: str | None

    @property
    def worst(self) -> float:
        """The larger channel's RMS over its amplitude (inf: diverged)."""
        return math.inf if self.relative is None else max(self.relative)


def judged(store: Store, run_id: str, fraction: float) -> Judged:
    """One run judged with the tracking band ``fraction``."""
    m, run = store.metrics[run_id], store.plan.runs[run_id]
    amp = run.scenario.reference.amplitude
    rms = store.measures[run_id].tracking_rms_settled
    stable = not m.get("diverged") and rms is not None
    rel = (rms[0] / amp[0], rms[1] / amp[1]) if stable and rms is not None else None
    machine: MachineMeasures | None = store.machine.get(run_id)
    return Judged(stable, stable and rel is not None and max(rel) <= fraction, rel,
                  None if not stable or rms is None else (rms[0], rms[1]),
                  m.get("lambda_settle_time") if stable else None,
                  max(store.measures[run_id].peak_u_recorded),
                  machine.peak_current if machine else None,
                  store.entry(*run.members[0]).divergence)


def _points(store: Store, set_name: str) -> Iterator[tuple[str, dict[str, float], str]]:
    """(case, the point's values, run id) of every run of a machine set."""
    for (s, name), rid in store.plan.index.items():
        if s == set_name:
            case, _, values = parse_label(name)
            yield case, values, rid


def point_rows(store: Store, set_name: str, key: str) -> dict[str, list[tuple[float, Judged]]]:
    """Per controller, its runs of a sweep (``key``: "tau", "wind") by point."""
    out: dict[str, list[tuple[float, Judged]]] = {c: [] for c in CONTROLLERS}
    for case, values, rid in _points(store, set_name):
        out[case].append((values[key], judged(store, rid, SWEEP_FRACTION)))
    return {c: sorted(v, key=lambda p: p[0]) for c, v in out.items() if v}


def largest_point(points: list[tuple[float, Judged]]) -> tuple[str, str]:
    """(largest point it stays stable at, largest it tracks at), each with every
    smaller point survived too."""
    out = []
    for attr in ("stable", "tracks"):
        ok = None
        for value, j in points:
            if not getattr(j, attr):
                break
            ok = value
        out.append("none" if ok is None else f"{ok:g}")
    return out[0], out[1]


@dataclass(frozen=True)
class MonteCarlo:
    """One controller over the drawn twins."""

    draws: int
    stable: int
    within_sweep: int
    within_accurate: int
    worst: list[float]          # per draw: the larger channel's RMS / amplitude (inf: diverged)
    settle_max: float | None    # over the draws that settled (None: none did)
    unsettled: int              # draws whose lambda_hat did not settle
    peak_u: float
    failures: list[str]         # the draws that do not track within SWEEP_FRACTION


def monte_carlo(store: Store) -> dict[str, MonteCarlo]:
    """Per controller, its Monte Carlo summary."""
    by_case: dict[str, list[tuple[int, Judged]]] = {}
    for case, values, rid in _points(store, "machine_mc"):
        by_case.setdefault(case, []).append((int(values["draw"]), judged(store, rid, SWEEP_FRACTION)))
    out = {}
    for case in CONTROLLERS:
        runs = sorted(by_case.get(case, []))
        if not runs:
            continue
        settles = [j.settle for _, j in runs if j.settle is not None]
        out[case] = MonteCarlo(
            len(runs), sum(j.stable for _, j in runs), sum(j.tracks for _, j in runs),
            sum(j.stable and j.worst <= ACCURATE_FRACTION for _, j in runs), [j.worst for _, j in runs],
            max(settles) if settles else None, sum(j.stable and j.settle is None for _, j in runs),
            float(np.nanmax([j.peak_u for _, j in runs])),
            [f"#{k}" for k, j in runs if not j.tracks])
    return out


def claim_finding(store: Store) -> tuple[str, str, list[Judged]]:
    """(verdict, measured summary, the twin's row per controller) of :data:`CLAIM`:
    holds when at least one controller is stable and tracks within
    ACCURATE_FRACTION from Tf + 1 s on both channels of the twin."""
    rows = [judged(store, store.plan.index[("machine", c)], ACCURATE_FRACTION) for c in CONTROLLERS]
    names = [LABELS[c] for c, j in zip(CONTROLLERS, rows) if j.tracks]
    verdict = HOLDS if names else FAILS
    summary = (f"{len(names)} of {len(rows)} controllers track within {ACCURATE_FRACTION:.0%}: "
               + (", ".join(names) if names else "none"))
    return verdict, summary, rows
