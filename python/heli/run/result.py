"""The outcome of a run: trajectories as numpy arrays, its metrics and the
scenario that produced it, saved to and loaded from one ``.npz`` file."""

from __future__ import annotations

import json
import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, overload

import numpy as np

from .. import _core
from ..io.atomic import atomic_open
from ..config import Scenario
from ..errors import FileError
from ..io.extras import require
from ..io.loading import json_problem, reading
from ..io.npz import read_npz
from .schema import metrics_problem, trajectory_problem
from .units import METRIC_TABLE, SIGNAL_UNITS, STATE_COMPONENTS, STATE_UNITS, signal_attrs, state_variables

if TYPE_CHECKING:  # optional dependencies, imported only when used
    import pandas
    import xarray
    from matplotlib.figure import Figure

    from .plotting import AxesT

__all__ = ["Result", "load_result", "describe_divergence", "SIGNALS", "CHANNELS", "METRIC_NAMES",
           "METRIC_WIDTHS"]

#: The two channels (rotors) of the per-channel signals and metrics.
CHANNELS = ("pitch", "yaw")

#: The trajectories of a result, with their column names.
SIGNALS: dict[str, tuple[str, ...]] = {
    "t": (),
    "x": STATE_COMPONENTS,
    "x_hat": STATE_COMPONENTS,
    "x_d": ("theta", "psi"),
    "u": ("pitch", "yaw"),
    "u_applied": ("pitch", "yaw"),
    "y_f": ("theta", "psi"),
    "lambda_hat": (),
    "zeta_hat": (),
}

#: The core's numeric metrics and their widths: 0 for a number, 2 per channel
#: (pitch, yaw), 4 per state (the flag "diverged" and the reason are not numbers).
METRIC_WIDTHS: dict[str, int] = {e["name"]: len(e["components"]) for e in METRIC_TABLE
                                 if e["kind"] in ("number", "outcome")}

#: The unit of each metric, as one string (its components share it, or the first's).
METRIC_UNITS: dict[str, str] = {e["name"]: (e["units"][0] if e["units"] else "") for e in METRIC_TABLE}

#: Metrics that describe how a run diverged, or when it ended.
_OUTCOME = tuple(e["name"] for e in METRIC_TABLE if e["kind"] == "outcome")

#: Metrics that are numbers (or lists of numbers) for a run that did not
#: diverge, and None for one that did.
METRIC_NAMES = tuple(name for name in METRIC_WIDTHS if name not in _OUTCOME)


def describe_divergence(metrics: dict[str, Any]) -> str | None:
    """How a run diverged, in words.

    Parameters
    ----------
    metrics : dict
        A run's metrics (:attr:`Result.metrics`).

    Returns
    -------
    str or None
        ``"diverged at t = .. s (reason: value > bound)"`` for a diverged
        run, else None.
    """
    if not metrics.get("diverged"):
        return None
    reason, value, bound = (metrics.get(k) for k in ("diverged_reason", "diverged_value", "diverged_bound"))
    detail = reason or "unknown"
    if value is not None and bound is not None:
        detail += f": {value:.4g} > {bound:.4g}"
    t = metrics.get("t_diverged")
    return f"diverged at t = {t:.4g} s ({detail})" if t is not None else f"diverged ({detail})"


@dataclass(frozen=True, eq=False)
class Result:
    """One run: its scenario, its trajectories, its metrics and its status.

    Arrays ``t`` (n,), ``x`` (n,4), ``x_hat`` (n,4), ``x_d`` (n,2), ``u`` (n,2,
    the command), ``u_applied`` (n,2, after saturation and dead zone), ``y_f``
    (n,2), ``lambda_hat`` (n,), ``zeta_hat`` (n,); ``metrics`` (every entry
    on the metrics page, docs/metrics.md); ``status`` is ``"ok"`` or
    ``"diverged"``.

    A diverged run keeps its trajectory up to the last sane sample, and its
    numeric metrics are ``None``: they are not numbers to compare."""

    scenario: Scenario
    t: np.ndarray
    x: np.ndarray
    x_hat: np.ndarray
    x_d: np.ndarray
    u: np.ndarray
    u_applied: np.ndarray
    y_f: np.ndarray
    lambda_hat: np.ndarray
    zeta_hat: np.ndarray
    metrics: dict[str, Any] = field(default_factory=dict)

    @property
    def diverged(self) -> bool:
        return bool(self.metrics.get("diverged", False))

    @property
    def status(self) -> str:
        return "diverged" if self.diverged else "ok"

    @property
    def divergence(self) -> str | None:
        """How the run diverged, in words ("diverged at t = 12.3 s
        (simulation.envelope.pitch: 0.91 > 0.86)"), or None."""
        return describe_divergence(self.metrics)

    def _summary_rows(self) -> list[tuple[str, str]]:
        """(metric, its value as text) for the short views."""
        rows = [("status", self.divergence or self.status)]
        for key in ("tracking_rms_pre", "tracking_rms_post", "lambda_hat_final", "lambda_settle_time",
                    "peak_u"):
            value = self.metrics.get(key)
            if isinstance(value, list):
                text = " / ".join("n/a" if v is None else f"{v:.4g}" for v in value)
            else:
                text = "n/a" if value is None else f"{value:.4g}"
            unit = METRIC_UNITS.get(key, "")
            rows.append((key, f"{text} {unit}".strip()))
        return rows

    def __repr__(self) -> str:
        name = self.scenario.name or "scenario"
        span = f"{len(self.t)} records to t = {self.t[-1]:g} s" if len(self.t) else "no records"
        rms = self.metrics.get("tracking_rms_post")
        tracking = (f", tracking RMS after Tf {rms[0] * 1e3:.3g} / {rms[1] * 1e3:.3g} mrad"
                    if isinstance(rms, list) and None not in rms else "")
        return f"<heli.Result {name}: {self.divergence or self.status}, {span}{tracking}>"

    def _repr_html_(self) -> str:
        """A notebook's view: the run's name and a table of its main metrics."""
        import html

        cells = "".join(f"<tr><td><code>{html.escape(k)}</code></td><td>{html.escape(v)}</td></tr>"
                        for k, v in self._summary_rows())
        return (f"<p><b>heli.Result</b> {html.escape(self.scenario.name or 'scenario')}: "
                f"{len(self.t)} records</p><table>{cells}</table>")

    @property
    def tracking_error(self) -> np.ndarray:
        """x1 - x_d, (n, 2)."""
        return self.x[:, :2] - self.x_d

    @property
    def observer_error(self) -> np.ndarray:
        """x - x_hat, (n, 4): e1..e4 of (27)."""
        return self.x - self.x_hat

    @overload
    def plot(self, ax: None = None, panels: str | Sequence[str] | None = None, *,
             signals: str | Sequence[str] | None = None) -> Figure: ...
    @overload
    def plot(self, ax: AxesT, panels: str | Sequence[str] | None = None, *,
             signals: str | Sequence[str] | None = None) -> AxesT: ...
    def plot(self, ax: Any = None, panels: str | Sequence[str] | None = None, *,
             signals: str | Sequence[str] | None = None) -> Any:
        """Draw the run (:func:`heli.run.plotting.plot`). The matplotlib
        backend is left as it is.

        Parameters
        ----------
        ax : matplotlib.axes.Axes or sequence of them, optional
            Draw on these, one per panel; by default on a new Figure.
        panels : str or sequence of str, optional
            Names in :data:`heli.run.plotting.PANELS`; default theta, psi,
            observer error, lambda_hat, the command and the applied voltage.
        signals : str or sequence of str, optional
            The former name of ``panels`` (a DeprecationWarning).

        Returns
        -------
        matplotlib.figure.Figure or the given Axes
            The new Figure (shown once as a notebook cell's value), or ``ax``.

        Raises
        ------
        ConfigError
            An unknown panel, or not one Axes per panel.
        """
        from .plotting import plot

        return plot(self, ax=ax, panels=panels, signals=signals)

    def arrays(self) -> dict[str, np.ndarray]:
        """The trajectories by name.

        Returns
        -------
        dict of str to numpy.ndarray
            Every signal of :data:`SIGNALS` (``t``, ``x``, ...), as held.
        """
        return {name: getattr(self, name) for name in SIGNALS}

    def save(self, path: str | os.PathLike) -> None:
        """Write arrays, metrics and scenario to one ``.npz`` file;
        :func:`load_result` reads it back equal.

        Parameters
        ----------
        path : str or os.PathLike
            The file, replaced whole or not at all (:mod:`heli.io.atomic`).

        Raises
        ------
        FileError
            ``path`` cannot be written.
        """
        meta = {"scenario": self.scenario.to_dict(), "metrics": self.metrics, "version": _core.__version__}
        arrays: dict[str, Any] = {**self.arrays(), "meta": np.array(json.dumps(meta))}
        with atomic_open(path, "wb") as f:
            np.savez_compressed(f, **arrays)

    def to_xarray(self) -> xarray.Dataset:
        """The run as an ``xarray.Dataset`` with dimensions time and channel
        (pitch, yaw).

        The states x and x_hat are one variable per component (``x_theta``,
        ``x_psi``, ``x_theta_dot``, ``x_psi_dot``, ``x_hat_theta``, ...), as
        angles and rates have different units; the others are ``x_d``,
        ``u``, ``u_applied``, ``y_f`` (time, channel), ``lambda_hat`` and
        ``zeta_hat`` (time). Every variable and coordinate has CF ``units``
        (one UDUNITS string, which pint-xarray's ``quantify()`` reads) and
        ``long_name`` attributes (:mod:`heli.run.units`).

        Returns
        -------
        xarray.Dataset
            The trajectories; ``attrs`` hold the scenario and the metrics as
            JSON text.

        Raises
        ------
        MissingDependencyError
            xarray is not installed (the ``[data]`` extra).
        """
        (xr,) = require("Result.to_xarray", "data", "xarray")
        coords = {
            "time": ("time", self.t, signal_attrs("time")),
            "channel": ("channel", list(CHANNELS), signal_attrs("channel")),
        }
        data: dict[str, Any] = {}
        for name, a in self.arrays().items():
            if name in ("x", "x_hat"):
                data.update(state_variables(name, a, ("time",)))
            elif name != "t":
                data[name] = (("time", "channel") if a.ndim == 2 else ("time",), a, signal_attrs(name))
        attrs = {"scenario": self.scenario.to_json(), "metrics": json.dumps(self.metrics)}
        return xr.Dataset(data, coords=coords, attrs=attrs)

    def to_pandas(self) -> pandas.DataFrame:
        """The time series as a tidy (long) ``pandas.DataFrame``, one row per
        sample of each column of each signal: ``time`` (s), ``signal`` (``x``,
        ``u_applied``, ...), ``channel`` (pitch / yaw for the per-channel
        signals; theta, psi, theta_dot, psi_dot for ``x`` and ``x_hat``;
        empty for ``lambda_hat`` and ``zeta_hat``), ``value`` and ``unit``.
        ``attrs`` hold the scenario and metrics as JSON text.

        Returns
        -------
        pandas.DataFrame
            Columns ``time``, ``signal``, ``channel``, ``value``, ``unit``.

        Raises
        ------
        MissingDependencyError
            pandas is not installed (the ``[data]`` extra).
        """
        (pd,) = require("Result.to_pandas", "data", "pandas")
        n = len(self.t)
        series = [(name, channel, unit, column)
                  for name, a in self.arrays().items() if name != "t"
                  for channel, unit, column in zip(_columns_of(name), _units_of(name),
                                                   a.reshape(n, len(_columns_of(name))).T)]
        names, channels, units, columns = zip(*series)

        def category(labels: tuple[str, ...]):
            """One label per sample, as a categorical in order of appearance."""
            return pd.Categorical(np.repeat(labels, n), categories=list(dict.fromkeys(labels)))

        frame = pd.DataFrame({"time": np.tile(self.t, len(series)), "signal": category(names),
                              "channel": category(channels), "value": np.concatenate(columns),
                              "unit": category(units)})
        frame.attrs = {"scenario": self.scenario.to_json(), "metrics": json.dumps(self.metrics)}
        return frame


def _columns_of(name: str) -> tuple[str, ...]:
    """The column names of a signal as the tables name them: pitch / yaw for
    the per-channel signals, the state's for x and x_hat, "" for a scalar."""
    columns = SIGNALS[name]
    return CHANNELS if len(columns) == 2 else columns or ("",)


def _units_of(name: str) -> tuple[str, ...]:
    """The unit of each column of a signal (:func:`_columns_of`)."""
    columns = _columns_of(name)
    return STATE_UNITS if len(columns) == 4 else (SIGNAL_UNITS[name][1],) * len(columns)


#: The largest result file :func:`load_result` reads, and the most its arrays
#: may hold once read, bytes (an hour's run at 1 kHz is about 0.7 GB).
MAX_RESULT_BYTES = 4 * 1024**3


def _problem(z: dict[str, np.ndarray]) -> str | None:
    """What is wrong with the arrays of a result file, or None (its shapes
    here, its values and metrics by :mod:`heli.run.schema`)."""
    missing = [name for name in ("meta", *SIGNALS) if name not in z]
    if missing:
        return f"it has no {', '.join(missing)}"
    if z["meta"].shape != () or z["meta"].dtype.kind != "U":
        return "meta is not a text"
    meta, problem = json_problem(str(z["meta"]))
    if problem is not None:
        return f"meta: {problem}"
    if not isinstance(meta, dict) or not isinstance(meta.get("scenario"), dict) \
            or not isinstance(meta.get("metrics"), dict):
        return "meta must be a JSON object with the tables 'scenario' and 'metrics'"
    t = z["t"]
    n = len(t) if t.ndim == 1 else -1
    for name, columns in SIGNALS.items():
        a = z[name]
        shape = (n, len(columns)) if columns else (n,)
        if a.dtype.kind != "f" or a.shape != shape:
            want = "(n,)" if name == "t" else str(shape).replace(" ", "")
            return f"{name} is {a.dtype} of shape {a.shape}, expected float of shape {want}"
    problem = next(filter(None, (trajectory_problem(name, z[name]) for name in SIGNALS)), None)
    if problem:
        return problem
    if n == 0 and meta["metrics"].get("diverged") is not True:
        return "it holds no samples"  # only a run that diverged at t = 0 has none
    if not (np.diff(t) > 0).all():
        return "t is not finite and increasing"
    return metrics_problem(meta["metrics"])


def load_result(path: str | os.PathLike) -> Result:
    """Read a result written by :meth:`Result.save`; a file that is not one
    (not a regular file or over :data:`MAX_RESULT_BYTES`, damaged, foreign,
    with arrays of the wrong shape or not finite, metrics that are not the
    core's or an outcome they contradict: :mod:`heli.run.schema`) is a
    :class:`heli.FileError` naming it and what is wrong. Nothing is
    allocated before its size is checked (:mod:`heli.io.npz`).

    Parameters
    ----------
    path : str or os.PathLike
        A ``.npz`` file written by :meth:`Result.save`.

    Returns
    -------
    Result
        The run as it was saved.

    Raises
    ------
    FileError
        The file is missing or not a heli result (above).
    """
    contents, problem = read_npz(path, "heli result", ("meta", *SIGNALS), MAX_RESULT_BYTES)
    with reading(path, "heli result"):
        if problem is None:
            problem = _problem(contents)
        if problem is not None:
            raise FileError(path, f"{os.fspath(path)!r} is not a heli result: {problem}")
        meta = json.loads(str(contents.pop("meta")))
        return Result(scenario=Scenario.from_dict(meta["scenario"]), metrics=meta["metrics"], **contents)
