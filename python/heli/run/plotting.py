"""Figures of one run, by matplotlib's convention: :func:`plot` (also
:meth:`heli.Result.plot`) draws on the Axes it is given, or on a new Figure,
and returns what it drew on. It never selects a backend (only the command
line does, :func:`heli.cli.headless_matplotlib`), so it draws into a
notebook as into a file. matplotlib is imported only when drawing.

The panels (:data:`PANELS`) are named after what they show; every axis is
labelled with its quantity, in mathtext symbols, and its unit."""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from ..io.atomic import save_figure
from ..errors import ConfigError
from .result import Result

__all__ = ["PANELS", "DEFAULT_SIGNALS", "FAULT_STYLE", "REFERENCE_STYLE", "TIME_LABEL", "plot",
           "plot_result", "unit_label"]

#: The vertical line at the fault instant Tf: grey, dash-dot-dot, unlike any
#: data line (colours C0..C3, solid, dashed, dash-dot or dotted).
FAULT_STYLE: dict[str, Any] = {"color": "0.45", "ls": (0, (7, 2, 1, 2, 1, 2)), "lw": 1.0}
#: The desired or true value a signal is compared with.
REFERENCE_STYLE: dict[str, Any] = {"color": "k", "ls": "--", "lw": 1.0}
#: The saturation limits on the command panel.
LIMIT_STYLE: dict[str, Any] = {"color": "0.6", "ls": ":", "lw": 1.0}
TIME_LABEL = r"time $t$ (s)"


def unit_label(quantity: str, unit: str) -> str:
    """``"quantity (unit)"``, a pure number (unit ``"1"``) as ``(-)``."""
    return f"{quantity} ({'-' if unit in ('1', '') else unit})"


def _pair(ax, t: np.ndarray, y: np.ndarray, labels: tuple[str, str]) -> None:
    for j in range(2):
        ax.plot(t, y[:, j], color=f"C{j}", lw=1.2, label=labels[j])


def _angle(j: int) -> Callable[[Any, Result], str]:
    symbol = (r"\theta", r"\psi")[j]

    def draw(ax, r: Result) -> str:
        ax.plot(r.t, r.x_d[:, j], label=f"${symbol}_d$ (desired)", **REFERENCE_STYLE)
        ax.plot(r.t, r.x[:, j], color="C0", lw=1.2, label=f"${symbol}$")
        return unit_label(f"{('pitch', 'yaw')[j]} ${symbol}$", "rad")
    return draw


def _observer_error(ax, r: Result) -> str:
    _pair(ax, r.t, r.observer_error[:, :2], (r"$e_1 = \theta - \hat\theta$", r"$e_2 = \psi - \hat\psi$"))
    return unit_label("observer error", "rad")


def _tracking_error(ax, r: Result) -> str:
    _pair(ax, r.t, r.tracking_error, (r"$\theta - \theta_d$", r"$\psi - \psi_d$"))
    return unit_label("tracking error", "rad")


def _measured(ax, r: Result) -> str:
    _pair(ax, r.t, r.y_f, (r"$y_{f,1}$ (pitch)", r"$y_{f,2}$ (yaw)"))
    return unit_label(r"measured angle $y_f$", "rad")


def _lambda_hat(ax, r: Result) -> str:
    fault = r.scenario.fault
    lam = fault.lambda_target()  # what lambda_hat estimates
    ax.plot(r.t, np.where(r.t > fault.Tf, lam, 1.0), label=r"$\lambda$ (true)", **REFERENCE_STYLE)
    ax.plot(r.t, r.lambda_hat, color="C0", lw=1.2, label=r"$\hat\lambda$")
    return unit_label(r"sensor gain $\hat\lambda$", "1")


def _zeta_hat(ax, r: Result) -> str:
    ax.plot(r.t, r.zeta_hat, color="C0", lw=1.2, label=r"$\hat\zeta$")
    return unit_label(r"adaptive parameter $\hat\zeta$", "1")


def _voltage(applied: bool) -> Callable[[Any, Result], str]:
    def draw(ax, r: Result) -> str:
        if applied:
            _pair(ax, r.t, r.u_applied, (r"$O(\mathrm{sat}(u_1))$ (pitch)", r"$O(\mathrm{sat}(u_2))$ (yaw)"))
        else:
            _pair(ax, r.t, r.u, (r"$u_1$ (pitch)", r"$u_2$ (yaw)"))
        sat = r.scenario.saturation
        if sat.enabled and not applied:  # the clamp acts on u, before the dead zone
            for k, limit in enumerate(sorted(set(sat.limit))):
                for sign in (1, -1):
                    ax.axhline(sign * limit, label="saturation limit" if k == 0 and sign == 1 else None,
                               **LIMIT_STYLE)
        quantity = r"applied voltage $O(\mathrm{sat}(u))$" if applied else r"command $u$"
        return unit_label(quantity, "V")
    return draw


#: panel name -> function drawing it on an Axes and returning its y label.
PANELS: dict[str, Callable[[Any, Result], str]] = {
    "theta": _angle(0),
    "psi": _angle(1),
    "tracking_error": _tracking_error,
    "observer_error": _observer_error,
    "y_f": _measured,
    "lambda_hat": _lambda_hat,
    "zeta_hat": _zeta_hat,
    "u": _voltage(applied=False),
    "u_applied": _voltage(applied=True),
}
#: The panels of ``Result.plot()``: tracking, observer error, lambda_hat and
#: both voltages (the command, and what reaches the plant).
DEFAULT_SIGNALS = ("theta", "psi", "observer_error", "lambda_hat", "u", "u_applied")


def _draw(ax, result: Result, name: str, xlabel: bool) -> None:
    ylabel = PANELS[name](ax, result)
    ax.axvline(result.scenario.fault.Tf, label=r"fault instant $T_f$", **FAULT_STYLE)
    ax.set_ylabel(ylabel)
    if xlabel:
        ax.set_xlabel(TIME_LABEL)
    ax.grid(True, lw=0.3, alpha=0.6)
    ax.legend(loc="upper right", fontsize=7)


def _names(signals: str | Sequence[str]) -> list[str]:
    names = [signals] if isinstance(signals, str) else list(signals)
    for name in names:
        if name not in PANELS:
            raise ConfigError("signals", name, f"signals: unknown panel {name!r}; expected some of "
                              f"{', '.join(PANELS)}")
    if not names:
        raise ConfigError("signals", signals, "signals must name at least one panel")
    return names


def plot(result: Result, ax=None, signals: str | Sequence[str] = DEFAULT_SIGNALS):
    """Draw the panels ``signals`` (names of :data:`PANELS`) of a run.

    Without ``ax``: on a new Figure (``matplotlib.pyplot.subplots``, two
    columns), which is returned. With ``ax``: on that Axes (one panel) or
    those Axes (one per panel, any shape), which are returned. The fault
    instant is a grey dash-dot-dot line on every panel."""
    names = _names(signals)
    if ax is not None:
        axes = list(np.ravel(ax)) if isinstance(ax, (list, tuple, np.ndarray)) else [ax]
        if len(axes) != len(names):
            raise ConfigError("ax", len(axes), f"ax: {len(axes)} Axes for {len(names)} panels "
                              f"({', '.join(names)}); give one Axes per panel")
        for a, name in zip(axes, names):
            _draw(a, result, name, xlabel=True)
        return ax
    import matplotlib.pyplot as plt

    cols = 1 if len(names) == 1 else 2
    rows = math.ceil(len(names) / cols)
    fig, grid = plt.subplots(rows, cols, figsize=(5.6 * cols, 0.8 + 2.5 * rows), sharex=True,
                             squeeze=False, layout="constrained")
    cells = list(grid.flat)
    for k, name in enumerate(names):
        below = k + cols  # the cell under this one, if any, holds a panel
        _draw(cells[k], result, name, xlabel=below >= len(names))
        if below >= len(names):
            cells[k].xaxis.set_tick_params(labelbottom=True)
    for extra in cells[len(names):]:
        extra.remove()
    name = result.scenario.name or "run"
    fig.suptitle(f"{name}: {result.divergence or result.status} "
                 f"(fault at $T_f$ = {result.scenario.fault.Tf:g} s)")
    return fig


def plot_result(result: Result, path: str | os.PathLike) -> None:
    """Write :func:`plot`'s default figure of a run to ``path`` (the format
    of its suffix; atomically, :func:`heli.io.atomic.save_figure`)."""
    import matplotlib.pyplot as plt

    fig = plot(result)
    try:
        save_figure(fig, path, dpi=110)
    finally:
        plt.close(fig)
