"""The results of a sweep as tables: a pandas DataFrame (one row per run) and,
with trajectories, an xarray Dataset (run, time[, channel]).

Columns, in order: ``run``, ``seed``, each varied path (``observer.r1``,
``fault.lam[0]``; a non-scalar value as JSON text), the flattened metrics
(``tracking_rms_post_0``, ...; NaN where a run has none), ``status`` ("ok",
"diverged", "invalid"), ``field`` (the offending path of an invalid run) and
``message`` (why it is not "ok"; empty otherwise). ``attrs["heli.sweep"]`` is
the JSON text of the sweep's description (:func:`describe`).
"""

from __future__ import annotations

import json
import math
from typing import TYPE_CHECKING, Any

import numpy as np

from ..run.result import CHANNELS, SIGNALS
from ..run.units import attrs_of, metric_attrs, parameter_attrs, signal_attrs, state_variables
from .distributions import Grid
from .plan import Run, column_value

if TYPE_CHECKING:  # the [sweep] extra's, imported only when used
    import pandas
    import xarray

__all__ = ["ATTR", "describe", "to_frame", "to_dataset", "description", "frame_of", "column_units"]

#: The key, in DataFrame.attrs and Dataset.attrs, of the sweep's description.
ATTR = "heli.sweep"

_STATUS = ("status", "field", "message")


def describe(base, vary: dict, n: int | None, seed: int) -> str:
    """JSON text of what produced a sweep: base scenario, vary (spec form), n,
    seed and the heli version."""
    from .._core import __version__

    spec = {path: list(d.values) if isinstance(d, Grid) else d.spec() for path, d in vary.items()}
    return json.dumps({"base": base.to_dict(), "vary": spec, "n": n, "seed": seed, "version": __version__})


def description(result: pandas.DataFrame | xarray.Dataset) -> dict[str, Any]:
    """The description stored with a DataFrame or Dataset of sweep results.

    Parameters
    ----------
    result : pandas.DataFrame or xarray.Dataset
        Sweep results.

    Returns
    -------
    dict
        The base scenario, ``vary`` in spec form, ``n``, ``seed`` and the heli
        version.
    """
    return json.loads(result.attrs[ATTR])


def _columns(runs: list[Run], outcomes: list[dict], paths: list[str]) -> dict[str, Any]:
    """Column name -> values, in column order."""
    cols: dict[str, Any] = {
        "run": np.array([r.index for r in runs], dtype=np.int64),
        "seed": np.array([r.seed for r in runs], dtype=np.int64),
    }
    for path in paths:
        cells = [column_value(r.values[path]) for r in runs]
        if len({isinstance(c, str) for c in cells}) > 1:  # mixed (0.5 and [0.5, 0.6]): all as JSON
            cells = [json.dumps(r.values[path]) for r in runs]
        cols[path] = cells
    names = list(dict.fromkeys(k for o in outcomes for k in o["metrics"]))
    for name in names:
        cols[name] = np.array([o["metrics"].get(name, math.nan) for o in outcomes], dtype=float)
    for name in _STATUS:
        cols[name] = [o[name] for o in outcomes]
    return cols


def to_frame(runs: list[Run], outcomes: list[dict], paths: list[str], info: str) -> pandas.DataFrame:
    """The DataFrame of a sweep, one row per run in run order."""
    import pandas as pd

    frame = pd.DataFrame(_columns(runs, outcomes, paths))
    frame.attrs[ATTR] = info
    return frame


def _padded(outcomes: list[dict], name: str, length: int) -> np.ndarray:
    """Signal ``name`` of every run, NaN-padded to ``length`` samples (a diverged
    run stops early; an invalid run has no trajectory)."""
    width = len(SIGNALS[name])
    out = np.full((len(outcomes), length) + ((width,) if width else ()), np.nan)
    for i, o in enumerate(outcomes):
        if o["trajectory"] is not None:
            a = np.asarray(o["trajectory"][name])
            out[i, : len(a)] = a
    return out


def _time(outcomes: list[dict]) -> np.ndarray:
    """The common time grid: the longest run's; every other run's must be a
    prefix of it (the same record_dt), else the trajectories cannot share a
    time axis."""
    from ..errors import HeliError

    ts = [np.asarray(o["trajectory"]["t"]) for o in outcomes if o["trajectory"] is not None]
    if not ts:
        return np.zeros(0)
    t = max(ts, key=len)
    for other in ts:
        if not np.array_equal(other, t[: len(other)]):
            raise HeliError("keep='trajectories' needs one time grid: the runs' record_dt "
                            "or start times differ")
    return t


def _variable_attrs(name: str, paths: list[str]) -> dict[str, str]:
    """CF attributes of a per-run variable of the Dataset (:mod:`heli.run.units`)."""
    if name in paths:
        return parameter_attrs(name)
    if name in _TEXT:
        return attrs_of(_TEXT[name], "1")
    return metric_attrs(name) or attrs_of(name.replace("_", " "), "1")


def column_units(frame: pandas.DataFrame) -> dict[str, str]:
    """The unit of every column of a DataFrame of sweep results.

    Parameters
    ----------
    frame : pandas.DataFrame
        A table of sweep results, with its description in ``attrs`` (which
        names the swept paths; without it, they are pure numbers).

    Returns
    -------
    dict of str to str
        Column -> its unit in UDUNITS spelling: a metric's component from
        the core's metric table, a swept path's as docs/scenario.md gives
        it, ``"1"`` for a pure number or a text (what the Dataset's
        ``units`` attributes say, :mod:`heli.run.units`).
    """
    paths = list(description(frame)["vary"]) if ATTR in frame.attrs else []  # none: every path "1"
    return {name: _variable_attrs(name, paths)["units"] for name in frame.columns}


#: The per-run variables that are not parameters or metrics.
_TEXT = {"seed": "seed the run's draws come from (heli.sweep.plan.run_seed)",
         "status": "outcome of the run: ok, diverged or invalid",
         "field": "offending scenario path of a run that is not ok",
         "message": "why the run is not ok"}


def to_dataset(runs: list[Run], outcomes: list[dict], paths: list[str], info: str) -> xarray.Dataset:
    """The xarray Dataset of a sweep: the trajectories (run, time[, channel];
    a state per component, :func:`heli.run.units.state_variables`) NaN-padded after a run's last sample, and every column of
    :func:`to_frame` as a variable along ``run``; every variable and
    coordinate has CF ``units`` and ``long_name`` attributes."""
    import xarray as xr

    t = _time(outcomes)
    # object (variable-length) strings: Zarr 3 has a specification for those,
    # not for fixed-width unicode
    coords = {"run": ("run", np.array([r.index for r in runs], dtype=np.int64), signal_attrs("run")),
              "time": ("time", t, signal_attrs("time")),
              "channel": ("channel", np.array(CHANNELS, dtype=object), signal_attrs("channel"))}
    dims = {0: ("run", "time"), 2: ("run", "time", "channel")}
    data: dict[str, Any] = {}
    for name, value in _columns(runs, outcomes, paths).items():
        if name != "run":
            data[name] = ("run", np.asarray(value, dtype=object) if isinstance(value, list)
                          and any(isinstance(v, str) for v in value) else np.asarray(value),
                          _variable_attrs(name, paths))
    for name, cols in SIGNALS.items():
        if len(cols) == 4:  # a state: one variable per component, each with its unit
            data.update(state_variables(name, _padded(outcomes, name, len(t)), ("run", "time")))
        elif name != "t":
            data[name] = (dims[len(cols)], _padded(outcomes, name, len(t)), signal_attrs(name))
    return xr.Dataset(data, coords=coords, attrs={ATTR: info})


def frame_of(result: pandas.DataFrame | xarray.Dataset) -> pandas.DataFrame:
    """The one-row-per-run DataFrame of sweep results.

    Parameters
    ----------
    result : pandas.DataFrame or xarray.Dataset
        Sweep results.

    Returns
    -------
    pandas.DataFrame
        Itself for a DataFrame, the per-run variables (no trajectories) for
        a Dataset.
    """
    if hasattr(result, "columns"):
        return result
    per_run = result.drop_dims([d for d in result.dims if d != "run"])
    frame = per_run.to_dataframe().reset_index()
    frame.attrs[ATTR] = result.attrs.get(ATTR, "{}")
    return frame
