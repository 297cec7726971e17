"""Section V's wind in the audit (docs/wind.md): the claim "the proposed
controller keeps tracking under wind disturbances", judged on the wind set
of :mod:`..planning.wind` beside the no-wind ``section_v`` runs, and where
each controller's tracking after the fault leaves the accurate band in the
amplitude sweep. Every number is read from this run's metrics and measures."""

from __future__ import annotations

from ...config import Disturbance
from ..planning.wind import (PROPOSED, SWEEP_AMPLITUDES, SWEEP_SET, WIND_CASES, WIND_MEASURED_SET,
                             WIND_SET, sweep_label)
from ..running.store import Entry, Lookup, Store
from .finding import Claim, Finding, case_label, num, pair
from .rules import ACCURATE_FRACTION, QUICK_S, tally

__all__ = ["WIND_CLAIM", "judge_wind", "in_band", "windows", "leaves_band"]


def in_band(values: list[float] | None, amp: tuple[float, float]) -> list[bool]:
    """Per channel: within the accurate band (False where undefined)."""
    if values is None:
        return [False, False]
    return [values[j] < ACCURATE_FRACTION * amp[j] for j in range(2)]


def windows(e: Entry) -> tuple[list[float] | None, list[float] | None]:
    """Tracking RMS before Tf (the core's) and after the transient (rad)."""
    if e.diverged:
        return None, None
    return e.metrics.get("tracking_rms_pre"), e.measures.tracking_rms_settled


def leaves_band(store: Store, case: str) -> str:
    """Where ``case``'s tracking RMS after the transient leaves the accurate
    band on a channel (or the run diverges): the smallest swept amplitude."""
    points = [a for a in SWEEP_AMPLITUDES if (SWEEP_SET, sweep_label(case, a)) in store.plan.index]
    for a in points:
        e = store.entry(SWEEP_SET, sweep_label(case, a))
        if not all(in_band(windows(e)[1], e.amplitude)):
            return "at 0 (outside already without wind)" if a == 0.0 else f"at {a:g} N m"
    return f"beyond {points[-1]:g} N m (in the band at every point)" if points else "not run"


def _calm(store: Store, key: tuple[str, str]) -> str:
    """The tracking RMS after the transient of a run without wind, if planned."""
    if key not in store.plan.index:
        return "not run"
    e = store.entry(*key)
    return num(e, pair(windows(e)[1]))


def _row(e: Entry, signals: str, calm: str, sweep: str) -> tuple[tuple[str, ...], list[bool]]:
    """A controller's row of the claim's table, and its four in-band tests."""
    pre, settled = windows(e)
    ok = in_band(pre, e.amplitude) + in_band(settled, e.amplitude)
    return (case_label(e.case), signals, num(e, pair(pre)), num(e, pair(settled)),
            "yes" if all(ok) else "no", calm, sweep), ok


def _judge(get: Lookup, store: Store) -> Finding:
    """The proposed controller under the default gusts: tracking RMS before Tf
    and after the transient within the accurate band, both channels."""
    rows, met = [], []
    for case in WIND_CASES:
        calm = case.removesuffix("_wind")
        row, ok = _row(get(case), "oracle", _calm(store, ("section_v", calm)), leaves_band(store, calm))
        rows.append(row)
        if case == PROPOSED:
            met = ok
    if (WIND_MEASURED_SET, PROPOSED) in store.plan.index:
        twin = ("section_v_measured", PROPOSED.removesuffix("_wind"))
        rows.append(_row(store.entry(WIND_MEASURED_SET, PROPOSED), "measured", _calm(store, twin),
                         "not swept")[0])
    p = get(PROPOSED)
    pre, settled = windows(p)
    summary = (f"proposed under {Disturbance().amplitude[0]:g} N m gusts: RMS before Tf "
               f"{num(p, pair(pre) + ' rad')}, after the transient {num(p, pair(settled) + ' rad')} "
               f"({sum(met)} of 4 in the band); in the sweep it leaves the band "
               f"{leaves_band(store, PROPOSED.removesuffix('_wind'))}")
    return Finding(tally(met), summary,
                   ("controller", "signals", "theta/psi RMS before Tf (rad)",
                    "after the transient (rad)", "accurate (both windows, both channels)",
                    "after the transient without wind (rad)", "sweep: leaves the band"), rows)


def _not_by_audit(get: Lookup, m: object) -> Finding:
    raise NotImplementedError("the wind claim reads two run sets: judge it with judge_wind")


#: The claim; judged by :func:`judge_wind`, not by ``claims.audit`` (it reads
#: the wind set, the no-wind ``section_v`` and the sweep). Its inert-network
#: flags read the proposed and comparison runs of the wind set.
WIND_CLAIM = Claim(
    "wind_tracking",
    "The proposed controller keeps tracking under wind disturbances (Section V).",
    f"under the fan's gusts (docs/wind.md defaults: {Disturbance().amplitude[0]:g} N m RMS per "
    f"channel, {Disturbance().bandwidth:g} Hz), the proposed controller's theta and psi tracking "
    f"RMS before Tf and after the transient (Tf + {QUICK_S:g} s to the end) within "
    f"{ACCURATE_FRACTION:.0%} of the amplitude (4 numbers). All four: holds; some: in part; none: "
    "does not hold. The other controllers and the measured-signal form are shown, not judged.",
    _not_by_audit, sections=("V",),
    needs=lambda m: WIND_CASES[:2], networks=("controller", "observer"))


def judge_wind(store: Store) -> dict[str, Finding]:
    """The wind claim's finding, if the plan ran the wind set."""
    if WIND_SET not in store.plan.sets:
        return {}
    finding = _judge(store.lookup(WIND_SET), store)
    finding.claim, finding.section = WIND_CLAIM, "V"
    return {WIND_CLAIM.id: finding}
