"""Figures of sweep results: a heat map of a metric over two swept parameters
and a histogram of a metric. By matplotlib's convention, each draws on the
Axes it is given or on a new Figure and returns what it drew on; none
selects a backend (only the command line does). matplotlib is imported only
when drawing. Axis labels carry the unit of the parameter or metric
(:mod:`heli.run.units`)."""

from __future__ import annotations

import os
from typing import TYPE_CHECKING

import numpy as np

from ..config.suggestions import did_you_mean
from ..io.atomic import save_figure
from ..errors import ConfigError
from ..run.plotting import unit_label
from ..run.units import metric_attrs, parameter_attrs

if TYPE_CHECKING:  # imported only to draw
    import pandas
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["heatmap", "histogram", "plot_sweep"]

#: A parameter with at most this many distinct values is shown value by value
#: (a grid axis); one with more (a drawn parameter) is binned.
MAX_LEVELS = 25
#: Bins per axis for a drawn parameter, and cells up to which values are written in.
BINS, ANNOTATE = 10, 12


def _column(frame, name: str, what: str):
    if name not in frame.columns:
        raise ConfigError(what, name, f"{what}: no column {name!r} in the results"
                          f"{did_you_mean(name, frame.columns)}; columns: {', '.join(map(str, frame.columns))}")
    return frame[name]


def _metric(frame, name: str, what: str = "metric") -> np.ndarray:
    values = _column(frame, name, what)
    if values.dtype.kind not in "fiu":
        raise ConfigError(what, name, f"{what}: column {name!r} is not numeric")
    return values.to_numpy(dtype=float)


def axis_label(name: str) -> str:
    """A column's axis label with its unit: a metric's (``tracking_rms_post_0
    (rad)``), a swept scenario path's (``fault.Tf (s)``), else a number's."""
    attrs = metric_attrs(name) or (parameter_attrs(name) if "." in name else {"units": "1"})
    return unit_label(name, attrs["units"])


def _levels(values) -> tuple[np.ndarray, list[str]]:
    """Per row, the index of its cell along one axis, and the cells' labels."""
    uniques = sorted(set(values.tolist()), key=lambda v: (isinstance(v, str), v))
    if len(uniques) <= MAX_LEVELS or values.dtype.kind not in "fiu":
        lookup = {v: k for k, v in enumerate(uniques)}
        return np.array([lookup[v] for v in values.tolist()]), [f"{v:.3g}" if isinstance(v, float) else str(v)
                                                                 for v in uniques]
    v = values.to_numpy(dtype=float)
    lo, hi = v.min(), v.max()
    log = lo > 0 and hi / lo > 100  # a drawn log-uniform parameter: bin by decades
    edges = np.geomspace(lo, hi, BINS + 1) if log else np.linspace(lo, hi, BINS + 1)
    index = np.clip(np.searchsorted(edges, v, side="right") - 1, 0, BINS - 1)
    centres = np.sqrt(edges[:-1] * edges[1:]) if log else (edges[:-1] + edges[1:]) / 2
    return index, [f"{c:.3g}" for c in centres]


def heatmap(frame: pandas.DataFrame, x: str, y: str, metric: str, ax: Axes | None = None) -> Axes:
    """Mean of ``metric`` per (x, y) cell, NaN runs (diverged, invalid, never
    settled) left out; a cell with no finite value is blank.

    Parameters
    ----------
    frame : pandas.DataFrame
        Sweep results (:func:`heli.sweep.sweep`, :func:`heli.sweep.load`).
    x, y : str
        The columns along the axes (swept paths).
    metric : str
        The metric column (``lambda_settle_time``, ``tracking_rms_post_0``).
    ax : matplotlib.axes.Axes, optional
        Where to draw; by default a new Figure's.

    Returns
    -------
    matplotlib.axes.Axes
        The Axes drawn on.

    Raises
    ------
    ConfigError
        A column the table does not have (with the nearest names).
    """
    z = _metric(frame, metric)
    ix, xlabels = _levels(_column(frame, x, "--x"))
    iy, ylabels = _levels(_column(frame, y, "--y"))
    total, count = np.zeros((len(ylabels), len(xlabels))), np.zeros((len(ylabels), len(xlabels)))
    finite = np.isfinite(z)
    np.add.at(total, (iy[finite], ix[finite]), z[finite])
    np.add.at(count, (iy[finite], ix[finite]), 1)
    with np.errstate(invalid="ignore", divide="ignore"):
        grid = np.where(count > 0, total / count, np.nan)
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots(figsize=(7, 5.5), layout="constrained")
    image = ax.imshow(np.ma.masked_invalid(grid), origin="lower", aspect="auto", cmap="viridis")
    ax.figure.colorbar(image, ax=ax, label=axis_label(metric))
    ax.set_xticks(range(len(xlabels)), xlabels, rotation=45, ha="right")
    ax.set_yticks(range(len(ylabels)), ylabels)
    ax.set_xlabel(axis_label(x))
    ax.set_ylabel(axis_label(y))
    if grid.size <= ANNOTATE * ANNOTATE:
        for (r, c), value in np.ndenumerate(grid):
            if np.isfinite(value):
                dark = bool(np.asarray(image.norm(value)) < 0.6)  # viridis is dark at the low end
                ax.text(c, r, f"{value:.3g}", ha="center", va="center", fontsize=7,
                        color="w" if dark else "k")
    blank = int((~finite).sum())
    ax.set_title(f"{metric}: mean per cell ({len(z)} runs"
                 + (f", {blank} without a value" if blank else "") + ")", fontsize=10)
    return ax


def histogram(frame: pandas.DataFrame, metric: str, ax: Axes | None = None) -> Axes:
    """Histogram of the finite values of ``metric``; the title counts the
    runs by status.

    Parameters
    ----------
    frame : pandas.DataFrame
        Sweep results.
    metric : str
        The metric column.
    ax : matplotlib.axes.Axes, optional
        Where to draw; by default a new Figure's.

    Returns
    -------
    matplotlib.axes.Axes
        The Axes drawn on.

    Raises
    ------
    ConfigError
        A column the table does not have.
    """
    z = _metric(frame, metric, "--hist")
    finite = z[np.isfinite(z)]
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots(figsize=(7, 4.5), layout="constrained")
    ax.hist(finite, bins=min(40, max(5, int(np.sqrt(max(len(finite), 1))) * 2)), color="C0")
    ax.set_xlabel(axis_label(metric))
    ax.set_ylabel("runs (count)")
    counts = frame["status"].value_counts().to_dict() if "status" in frame.columns else {}
    status = ", ".join(f"{counts[s]} {s}" for s in ("ok", "diverged", "invalid") if counts.get(s))
    ax.set_title(f"{metric}: {len(finite)} of {len(z)} runs with a value ({status})", fontsize=10)
    return ax


def plot_sweep(frame: pandas.DataFrame, path: str | os.PathLike | None = None, x: str | None = None,
               y: str | None = None, metric: str | None = None, hist: str | None = None) -> Figure:
    """The heat map (``x``, ``y``, ``metric``) and/or the histogram
    (``hist``), side by side when both are asked, on a new Figure.

    Parameters
    ----------
    frame : pandas.DataFrame
        Sweep results.
    path : str or os.PathLike, optional
        Also write the figure there (atomically) and release it from pyplot.
    x, y, metric : str, optional
        The heat map's columns (:func:`heatmap`), all three or none.
    hist : str, optional
        The histogram's metric (:func:`histogram`).

    Returns
    -------
    matplotlib.figure.Figure
        The figure.

    Raises
    ------
    ConfigError
        Part of the heat map's columns, nothing to plot, or an unknown column.
    """
    heat = (x, y, metric)
    if any(heat) and not all(heat):
        raise ConfigError("--metric", metric, "a heat map needs --x, --y and --metric together")
    if not all(heat) and hist is None:
        raise ConfigError("--hist", None, "nothing to plot: give --x/--y/--metric or --hist")
    import matplotlib.pyplot as plt

    panels = int(all(heat)) + int(hist is not None)
    fig, axes = plt.subplots(1, panels, figsize=(7 * panels, 5.5), layout="constrained", squeeze=False)
    try:
        k = 0
        if all(heat):
            heatmap(frame, x, y, metric, axes[0, k])  # type: ignore[arg-type]
            k += 1
        if hist is not None:
            histogram(frame, hist, axes[0, k])
        if path is not None:
            save_figure(fig, path, dpi=120)
    except BaseException:
        plt.close(fig)
        raise
    if path is not None:
        plt.close(fig)
    return fig
