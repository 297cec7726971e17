"""Numbers the claims audit needs beyond ``heli.Result.metrics``, taken from a
run's recorded trajectory (every ``simulation.record_dt``): how long the
observer takes to recover after the fault, the tracking and control after
the fault transient, and how often the command leaves the +-24 V range.

Each is computed for diverged runs too, on the trajectory up to divergence."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np

from ...run.result import Result

__all__ = [
    "Measures", "measure", "ACCURATE_FRACTION", "QUICK_S", "RAIL_V", "MERGE_S",
]

#: "Accurate": an error within 2 % of the reference amplitude of its channel
#: (0.0056 rad pitch, 0.0066 rad yaw for the paper's x_d = [0.28, 0.33] sin t):
#: at the scale of a figure of the whole sine it is about a line width.
ACCURATE_FRACTION = 0.02
#: "Quickly": within 1 s, a sixth of the reference period 2 pi s.
QUICK_S = 1.0
#: The Aero 2's voltage range (Section V).
RAIL_V = 24.0
#: Excursions beyond the rail closer than this are one excursion.
MERGE_S = 0.05


@dataclass(frozen=True)
class Measures:
    """Per run; per-channel values are (pitch, yaw) lists; None = not defined
    (e.g. never recovered within the horizon)."""

    #: Time after Tf after which |e1|, |e2| stay within ACCURATE_FRACTION of the
    #: amplitude to the end of the run; None if they do not by then.
    recovery_time: float | None
    #: Peak |e1|, |e2| after Tf (rad).
    observer_peak_post: list[float]
    #: RMS of x1 - x_d over [Tf + QUICK_S, end] (rad): tracking after the transient.
    tracking_rms_settled: list[float] | None
    #: RMS of e1, e2 over [Tf + QUICK_S, end] (rad).
    observer_rms_settled: list[float] | None
    #: RMS of the command u over [Tf + QUICK_S, end] (V).
    u_rms_settled: list[float] | None
    #: Number of separate excursions of |u| beyond RAIL_V (whole run).
    rail_excursions: list[int]
    #: Peak |u| on the recorded samples (V); defined for diverged runs too.
    peak_u_recorded: list[float]
    #: When the recorded |u| peaks (s), per channel.
    t_peak_u: list[float]
    t_end: float
    diverged: bool
    #: The core's RMS metrics (tracking_rms_pre/post, observer_rms_pre/post)
    #: recomputed on the recorded samples, the same instants (every
    #: record_dt) whatever dt: the core sums every integration step, a
    #: rectangle rule whose error is first order in dt; these are not. None
    #: for a diverged run.
    grid_rms: dict[str, list[float] | None] = field(default_factory=dict)

    def to_dict(self) -> dict:
        return asdict(self)


def _rms(a: np.ndarray) -> list[float] | None:
    return None if len(a) == 0 else [float(v) for v in np.sqrt(np.mean(a ** 2, axis=0))]


def _excursions(u: np.ndarray, t: np.ndarray) -> int:
    """Separate stretches of |u| > RAIL_V, gaps shorter than MERGE_S merged."""
    above = np.abs(u) > RAIL_V
    if not above.any():
        return 0
    rises = np.flatnonzero(above[1:] & ~above[:-1]) + 1
    falls = np.flatnonzero(~above[1:] & above[:-1]) + 1
    starts = t[np.r_[0, rises]] if above[0] else t[rises]
    ends = t[falls]
    count = 1
    for k in range(1, len(starts)):
        if starts[k] - ends[k - 1] >= MERGE_S:
            count += 1
    return count


def recovery_time(result: Result, fraction: float = ACCURATE_FRACTION) -> float | None:
    """Seconds after Tf from which |e_j| <= fraction * amplitude_j to the end."""
    tf, t = result.scenario.fault.Tf, result.t
    if result.diverged:
        return None
    amp = np.asarray(result.scenario.reference.amplitude)
    e = np.abs(result.observer_error[:, :2]) / amp
    after = t > tf
    bad = np.flatnonzero(after & (e > fraction).any(axis=1))
    if len(bad) == 0:
        return 0.0
    last = bad[-1]
    if last == len(t) - 1:
        return None  # still outside the band at the end of the run
    return float(t[last + 1] - tf)


def measure(result: Result) -> Measures:
    """The audit's trajectory measures of one run."""
    t, tf = result.t, result.scenario.fault.Tf
    after = t > tf
    settled = t >= tf + QUICK_S
    e = result.observer_error[:, :2]
    ok = not result.diverged
    pre = t <= tf
    grid = {f"{name}_{phase}": (_rms(signal[mask]) if ok else None)
            for name, signal in (("tracking_rms", result.tracking_error),
                                 ("observer_rms", result.observer_error))
            for phase, mask in (("pre", pre), ("post", after))}
    return Measures(
        recovery_time=recovery_time(result),
        observer_peak_post=([float(v) for v in np.abs(e[after]).max(axis=0)]
                            if after.any() else [0.0, 0.0]),
        tracking_rms_settled=_rms(result.tracking_error[settled]) if ok else None,
        observer_rms_settled=_rms(e[settled]) if ok else None,
        u_rms_settled=_rms(result.u[settled]) if ok else None,
        rail_excursions=[_excursions(result.u[:, j], t) for j in range(2)],
        peak_u_recorded=[float(v) for v in np.abs(result.u).max(axis=0)],
        t_peak_u=[float(t[k]) for k in np.argmax(np.abs(result.u), axis=0)],
        t_end=float(t[-1]),
        diverged=result.diverged,
        grid_rms=grid,
    )
