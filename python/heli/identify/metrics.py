"""The step metrics of an experiment, measured or predicted, by one set of
rules so that the two compare: the body's lift-off, rise, period, first
overshoot and final level, the rotors' 63 % and 90 % times and final
current. A metric that does not apply (no stop to leave, no oscillation, a
rotor that never ran) is None."""

from __future__ import annotations

import numpy as np

__all__ = ["step_metrics", "quantum", "liftoff", "FINAL_SHARE", "SETTLED_FROM"]

#: The final level and final current are means over this last share of the record.
FINAL_SHARE = 0.2
#: The rotors' final speed and current are means from this time on, s (their
#: transient is over within 1 s), or over the last half of a shorter record.
SETTLED_FROM = 5.0
#: An extremum of the swing counts when it stands this many encoder counts
#: (and 2 % of the swing's range) out from its neighbours.
PROMINENCE_COUNTS = 10
#: The body has left its start when it is this many counts away: past the
#: flicker of one count that noise makes on a reading at rest.
LIFTOFF_COUNTS = 2.5
#: The period is taken over the swing's first this many extrema (its first
#: four cycles, while the amplitude is large: a real pivot's period shortens
#: as the swing decays, and a late disturbance must not count).
PERIOD_EXTREMA = 8


def quantum(angle: np.ndarray) -> float:
    """The angle's resolution: its smallest nonzero step (an encoder's count;
    1e-9 rad for a continuous prediction)."""
    steps = np.abs(np.diff(angle))
    steps = steps[steps > 1e-12]
    return float(steps.min()) if steps.size else 1e-9


def _crossing(t: np.ndarray, y: np.ndarray, level: float, rising: bool = True) -> float | None:
    """The first time y crosses ``level`` (linear between samples), or None."""
    past = y >= level if rising else y <= level
    hit = np.argmax(past)
    if not past[hit]:
        return None
    if hit == 0:
        return float(t[0])
    y0, y1 = y[hit - 1], y[hit]
    return float(t[hit - 1] + (t[hit] - t[hit - 1]) * (level - y0) / (y1 - y0))


def liftoff(t: np.ndarray, angle: np.ndarray, q: float) -> float | None:
    """When the body leaves where it rested: the last time the reading is
    within half a count of its resting value (the median reading before it
    is first :data:`LIFTOFF_COUNTS` counts from the first sample) before it
    is that far away, interpolated to the half count; a reading that
    flickers by a count in the noise at rest has not left. For a noise-free
    trajectory, its half-count crossing."""

    def first_gone(ref: float) -> int | None:
        far = np.abs(angle - ref) > LIFTOFF_COUNTS * q
        k = int(np.argmax(far))
        return k if far[k] else None

    gone = first_gone(float(angle[0]))
    if gone is None:
        return None
    rest = float(np.median(angle[:gone])) if gone > 0 else float(angle[0])
    gone = first_gone(rest)
    if gone is None:
        return None
    away = np.abs(angle - rest)
    home = np.flatnonzero(away[:gone] < 0.5 * q)
    last = int(home[-1]) if home.size else 0
    return _crossing(t[last:gone + 1], away[last:gone + 1], 0.5 * q)


def _extrema(t: np.ndarray, y: np.ndarray, q: float) -> np.ndarray:
    """Indices of the swing's alternating extrema (a local maximum or minimum
    standing out by :data:`PROMINENCE_COUNTS` counts and 2 % of the range)."""
    from scipy.signal import find_peaks

    prominence = max(PROMINENCE_COUNTS * q, 0.02 * float(np.ptp(y)))
    peaks, _ = find_peaks(y, prominence=prominence)
    troughs, _ = find_peaks(-y, prominence=prominence)
    found = sorted([(int(i), 1) for i in peaks] + [(int(i), -1) for i in troughs])
    out: list[tuple[int, int]] = []
    for i, kind in found:  # a quantised top that flickers is one extremum: keep the outermost
        if out and out[-1][1] == kind:
            if kind * y[i] > kind * y[out[-1][0]]:
                out[-1] = (i, kind)
            continue
        out.append((i, kind))
    return np.array([i for i, _ in out], dtype=int)


def _body(t: np.ndarray, pitch: np.ndarray, q: float) -> dict[str, float | None]:
    n = len(t)
    final = float(pitch[int(n * (1 - FINAL_SHARE)):].mean())
    start, change = float(pitch[0]), final - float(pitch[0])
    lift = liftoff(t, pitch, q)
    extrema = _extrema(t, pitch, q)
    first = extrema[:PERIOD_EXTREMA]
    period = 2.0 * float(np.mean(np.diff(t[first]))) if len(first) >= 3 else None
    overshoot = None
    if len(extrema) and abs(change) > 10 * q:
        first = pitch[extrema[0]]
        overshoot = 100.0 * float((first - final) / change)
    rise = None
    if abs(change) > 10 * q:
        t10 = _crossing(t, (pitch - start) / change, 0.1)
        t90 = _crossing(t, (pitch - start) / change, 0.9)
        rise = None if t10 is None or t90 is None else t90 - t10
    return {"liftoff": lift, "rise": rise, "period": period, "overshoot": overshoot, "final": final}


def _rotor(t: np.ndarray, speed: np.ndarray, current: np.ndarray | None) -> dict[str, float | None]:
    settled = t >= SETTLED_FROM if t[-1] > 2 * SETTLED_FROM else t >= t[-1] / 2
    final = float(speed[settled].mean())
    if not np.isfinite(final) or abs(final) < 1e-9:
        return {"t63": None, "t90": None, "final_speed": None, "final_current": None}
    out: dict[str, float | None] = {"t63": _crossing(t, speed / final, 0.63),
                                    "t90": _crossing(t, speed / final, 0.90), "final_speed": final}
    out["final_current"] = None if current is None else float(current[settled].mean())
    return out


def step_metrics(t: np.ndarray, channels: dict[str, np.ndarray], q: float | None = None) -> dict[str, float | None]:
    """The step metrics of one experiment's channels (module docstring);
    ``q``: the pitch's resolution (by default read off the pitch itself).
    Rotor metrics are per rotor that ran: ``rotor0_t63``, ...

    Parameters
    ----------
    t : numpy.ndarray, shape (n,)
        Sample times, s.
    channels : dict of str to numpy.ndarray
        ``"pitch"``, ``"speed"``, ``"current"``, ... as measured or predicted.
    q : float, optional
        The pitch's resolution, rad.

    Returns
    -------
    dict of str to float or None
        Metric -> value (None where a channel does not show it).
    """
    out: dict[str, float | None] = {}
    if "pitch" in channels:
        pitch = channels["pitch"]
        out.update(_body(t, pitch, quantum(pitch) if q is None else q))
    if "speed" in channels:
        for j in (0, 1):
            speed = channels["speed"][:, j]
            if np.isnan(speed).all():
                continue
            current = channels["current"][:, j] if "current" in channels else None
            for name, value in _rotor(t, speed, current).items():
                out[f"rotor{j}_{name}"] = value
    return out
