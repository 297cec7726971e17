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
from typing import TYPE_CHECKING, Any, Protocol, TypeVar, overload

import numpy as np

from ..config import Scenario
from ..config.suggestions import did_you_mean
from ..errors import ConfigError
from ..io.atomic import save_figure

if TYPE_CHECKING:  # matplotlib is imported only to draw
    from matplotlib.figure import Figure

#: The Axes (one, or a sequence or array of them) a plot is drawn on and returns.
AxesT = TypeVar("AxesT")

__all__ = ["Run", "PANELS", "DEFAULT_PANELS", "DEFAULT_SIGNALS", "FAULT_STYLE", "REFERENCE_STYLE", "TIME_LABEL", "plot",
           "plot_result", "unit_label"]

#: The vertical line at the fault instant Tf: grey, dash-dot-dot, unlike any
#: data line (colours C0..C3, solid, dashed, dash-dot or dotted).
FAULT_STYLE: dict[str, Any] = {"color": "0.45", "ls": (0, (7, 2, 1, 2, 1, 2)), "lw": 1.0}
#: The desired or true value a signal is compared with.
REFERENCE_STYLE: dict[str, Any] = {"color": "k", "ls": "--", "lw": 1.0}
#: The saturation limits on the command panel.
LIMIT_STYLE: dict[str, Any] = {"color": "0.6", "ls": ":", "lw": 1.0}
#: The label of every time axis.
TIME_LABEL = r"time $t$ (s)"


class Run(Protocol):
    """What the panels read of a run (a :class:`heli.Result` has it): its
    trajectories, its scenario, status and divergence. Plotting takes this
    data, not the Result class, so the two modules do not import each other."""

    @property
    def scenario(self) -> Scenario: ...
    @property
    def t(self) -> np.ndarray: ...
    @property
    def x(self) -> np.ndarray: ...
    @property
    def x_d(self) -> np.ndarray: ...
    @property
    def u(self) -> np.ndarray: ...
    @property
    def u_applied(self) -> np.ndarray: ...
    @property
    def y_f(self) -> np.ndarray: ...
    @property
    def lambda_hat(self) -> np.ndarray: ...
    @property
    def zeta_hat(self) -> np.ndarray: ...
    @property
    def observer_error(self) -> np.ndarray: ...
    @property
    def tracking_error(self) -> np.ndarray: ...
    @property
    def status(self) -> str: ...
    @property
    def divergence(self) -> str | None: ...


def unit_label(quantity: str, unit: str) -> str:
    """An axis label.

    Parameters
    ----------
    quantity : str
        What the axis shows (mathtext allowed).
    unit : str
        Its unit.

    Returns
    -------
    str
        ``"quantity (unit)"``, a pure number (unit ``"1"``) as ``(-)``.
    """
    return f"{quantity} ({'-' if unit in ('1', '') else unit})"


def _pair(ax, t: np.ndarray, y: np.ndarray, labels: tuple[str, str]) -> None:
    for j in range(2):
        ax.plot(t, y[:, j], color=f"C{j}", lw=1.2, label=labels[j])


def _angle(j: int) -> Callable[[Any, Run], str]:
    symbol = (r"\theta", r"\psi")[j]

    def draw(ax, r: Run) -> str:
        ax.plot(r.t, r.x_d[:, j], label=f"${symbol}_d$ (desired)", **REFERENCE_STYLE)
        ax.plot(r.t, r.x[:, j], color="C0", lw=1.2, label=f"${symbol}$")
        return unit_label(f"{('pitch', 'yaw')[j]} ${symbol}$", "rad")
    return draw


def _observer_error(ax, r: Run) -> str:
    _pair(ax, r.t, r.observer_error[:, :2], (r"$e_1 = \theta - \hat\theta$", r"$e_2 = \psi - \hat\psi$"))
    return unit_label("observer error", "rad")


def _tracking_error(ax, r: Run) -> str:
    _pair(ax, r.t, r.tracking_error, (r"$\theta - \theta_d$", r"$\psi - \psi_d$"))
    return unit_label("tracking error", "rad")


def _measured(ax, r: Run) -> str:
    _pair(ax, r.t, r.y_f, (r"$y_{f,1}$ (pitch)", r"$y_{f,2}$ (yaw)"))
    return unit_label(r"measured angle $y_f$", "rad")


def _lambda_hat(ax, r: Run) -> str:
    fault = r.scenario.fault
    lam = fault.lambda_target()  # what lambda_hat estimates
    ax.plot(r.t, np.where(r.t > fault.Tf, lam, 1.0), label=r"$\lambda$ (true)", **REFERENCE_STYLE)
    ax.plot(r.t, r.lambda_hat, color="C0", lw=1.2, label=r"$\hat\lambda$")
    return unit_label(r"sensor gain $\hat\lambda$", "1")


def _zeta_hat(ax, r: Run) -> str:
    ax.plot(r.t, r.zeta_hat, color="C0", lw=1.2, label=r"$\hat\zeta$")
    return unit_label(r"adaptive parameter $\hat\zeta$", "1")


def _voltage(applied: bool) -> Callable[[Any, Run], str]:
    def draw(ax, r: Run) -> str:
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
PANELS: dict[str, Callable[[Any, Run], str]] = {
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
#: The panels of ``Run.plot()``: tracking, observer error, lambda_hat and
#: both voltages (the command, and what reaches the plant).
DEFAULT_PANELS = ("theta", "psi", "observer_error", "lambda_hat", "u", "u_applied")
#: The former name of :data:`DEFAULT_PANELS` (0.x), kept as an alias.
DEFAULT_SIGNALS = DEFAULT_PANELS


def _draw(ax, result: Run, name: str, xlabel: bool) -> None:
    ylabel = PANELS[name](ax, result)
    ax.axvline(result.scenario.fault.Tf, label=r"fault instant $T_f$", **FAULT_STYLE)
    ax.set_ylabel(ylabel)
    if xlabel:
        ax.set_xlabel(TIME_LABEL)
    ax.grid(True, lw=0.3, alpha=0.6)
    ax.legend(loc="upper right", fontsize=7)


def _names(panels: str | Sequence[str]) -> list[str]:
    names = [panels] if isinstance(panels, str) else list(panels)
    for name in names:
        if name not in PANELS:
            raise ConfigError("panels", name, f"panels: unknown panel {name!r}"
                              f"{did_you_mean(name, PANELS) or '; expected some of ' + ', '.join(PANELS)}")
    if not names:
        raise ConfigError("panels", panels, "panels must name at least one panel")
    return names


def _renamed(panels: str | Sequence[str] | None, signals: str | Sequence[str] | None,
             default: Sequence[str]) -> str | Sequence[str]:
    """``panels``, or the value of its former name ``signals`` (with a
    DeprecationWarning), or ``default``."""
    if signals is None:
        return default if panels is None else panels
    if panels is not None:
        raise TypeError("plot: give panels= only (signals= is its former name)")
    import warnings

    warnings.warn("plot(signals=...) is renamed plot(panels=...): it names panels, not signals",
                  DeprecationWarning, stacklevel=3)
    return signals


@overload
def plot(result: Run, ax: None = None, panels: str | Sequence[str] | None = None, *,
         signals: str | Sequence[str] | None = None) -> Figure: ...
@overload
def plot(result: Run, ax: AxesT, panels: str | Sequence[str] | None = None, *,
         signals: str | Sequence[str] | None = None) -> AxesT: ...
def plot(result: Run, ax: Any = None, panels: str | Sequence[str] | None = None, *,
         signals: str | Sequence[str] | None = None) -> Any:
    """Draw the panels ``panels`` (names of :data:`PANELS`; default
    :data:`DEFAULT_PANELS`) of a run. ``signals`` is the former name of
    ``panels`` (a DeprecationWarning).

    Without ``ax``: on a new Figure (two columns), which is returned; no
    pyplot state holds it (:class:`heli.run.figure.RunFigure`), so a notebook
    shows it once, as the cell's value, and nothing keeps it alive; in a
    script, ``savefig`` it. With ``ax``: on that Axes (one panel) or
    those Axes (one per panel, any shape), which are returned. The fault
    instant is a grey dash-dot-dot line on every panel.

    Parameters
    ----------
    result : Result
        The run (anything with a :class:`Run`'s data).
    ax : matplotlib.axes.Axes or sequence or array of them, optional
        Where to draw, one Axes per panel; by default a new Figure.
    panels : str or sequence of str, optional
        Names of :data:`PANELS`; by default :data:`DEFAULT_PANELS`.
    signals : str or sequence of str, optional
        The former name of ``panels``.

    Returns
    -------
    matplotlib.figure.Figure or the given Axes
        A new :class:`heli.run.figure.RunFigure`, or ``ax`` as given.

    Raises
    ------
    ConfigError
        An unknown panel, or not one Axes per panel.
    """
    names = _names(_renamed(panels, signals, DEFAULT_PANELS))
    if ax is not None:
        axes = list(np.ravel(ax)) if isinstance(ax, (list, tuple, np.ndarray)) else [ax]
        if len(axes) != len(names):
            raise ConfigError("ax", len(axes), f"ax: {len(axes)} Axes for {len(names)} panels "
                              f"({', '.join(names)}); give one Axes per panel")
        for a, name in zip(axes, names):
            _draw(a, result, name, xlabel=True)
        return ax
    from .figure import RunFigure

    cols = 1 if len(names) == 1 else 2
    rows = math.ceil(len(names) / cols)
    fig = RunFigure(figsize=(5.6 * cols, 0.8 + 2.5 * rows), layout="constrained")
    grid = fig.subplots(rows, cols, sharex=True, squeeze=False)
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


def plot_result(result: Run, path: str | os.PathLike) -> None:
    """Write :func:`plot`'s default figure of a run to ``path``.

    Parameters
    ----------
    result : Result
        The run.
    path : str or os.PathLike
        The file, in the format of its suffix (``.png``, ``.pdf``, ``.svg``),
        written atomically (:func:`heli.io.atomic.save_figure`).
    """
    save_figure(plot(result), path, dpi=110)
