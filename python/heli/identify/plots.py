"""The measured against the fitted trajectories of an identification: per
experiment, its pitch (and yaw when it moved), and each driven rotor's
speed and current. The figure is built without pyplot's global state, so a
notebook shows it once."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from .stages import ROTOR_WINDOW

__all__ = ["plot_identification", "panels_of"]

_LABELS = {"pitch": "pitch (rad)", "yaw": "yaw (rad)", "speed": "rotor speed (file units)",
           "current": "current (A)"}


def panels_of(fit: Any) -> list[tuple[str, int | None]]:
    """The (channel, rotor) panels of one experiment's fit."""
    e = fit.experiment
    out: list[tuple[str, int | None]] = [(n, None) for n in ("pitch", "yaw")
                                         if n in e.measured and np.ptp(e.measured[n]) > 0]
    for name in ("speed", "current"):
        if name in e.measured:
            out += [(name, j) for j in (0, 1) if np.any(e.u[:, j] != 0)]
    return out


def plot_identification(fits: Sequence[Any], ax: Any = None):
    """A Figure with a row of panels per experiment (or the given Axes,
    one per panel in order), each the measured and the predicted channel
    with the NRMSE in its title. Returns the Figure (or the Axes)."""
    rows = [(f, p) for f in fits for p in panels_of(f)]
    if ax is None:
        from matplotlib.figure import Figure

        fig = Figure(figsize=(8.0, 2.2 * len(rows)), layout="constrained")
        axes = list(np.atleast_1d(fig.subplots(len(rows), 1, squeeze=False)[:, 0]))
    else:
        axes = list(np.atleast_1d(ax))
        if len(axes) != len(rows):
            from ..errors import ConfigError

            raise ConfigError("ax", len(axes), f"plot needs {len(rows)} Axes, one per panel, got {len(axes)}")
        fig = None
    for a, (fit, (name, j)) in zip(axes, rows):
        e, p = fit.experiment, fit.prediction.channels[name]
        m = e.measured[name] if j is None else e.measured[name][:, j]
        p = p if j is None else p[:, j]
        key = name if j is None else f"{name}{j}"
        a.plot(e.t, m, ".", ms=1.5, color="C0", label="measured")
        a.plot(e.t, p, "-", lw=1.0, color="C1", label="fitted")
        a.set_ylabel(_LABELS[name] if j is None else f"rotor {j} {_LABELS[name]}")
        window = ""
        if j is not None and e.duration > ROTOR_WINDOW:  # the rotor's transient, as its stage fits it
            a.set_xlim(0.0, ROTOR_WINDOW)
            window = f" (the first {ROTOR_WINDOW:g} s)"
        a.set_title(f"{e.name}: {key}{window}, NRMSE {fit.nrmse.get(key, float('nan')):.1%}", fontsize=9)
    axes[-1].set_xlabel("t (s)")
    axes[0].legend(loc="best", fontsize=8)
    return fig if fig is not None else ax
