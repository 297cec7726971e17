"""Names and units of heli's signals, metrics, parameters and log columns,
for the attributes of xarray data (CF conventions: ``units`` in UDUNITS
spelling, ``"1"`` for a pure number, and a ``long_name``), the tidy frame of
:meth:`heli.Result.to_pandas`, the axes of figures and exported logs.

Channel 0 is pitch (theta), channel 1 yaw (psi); the state is
(theta, psi, theta_dot, psi_dot) in rad, rad, rad/s, rad/s."""

from __future__ import annotations

import re
from typing import Any

from .. import _core

__all__ = ["STATE_COMPONENTS", "STATE_UNITS", "SIGNAL_UNITS", "state_variables", "COORDINATES", "signal_attrs",
           "metric_attrs",
           "parameter_attrs", "column_unit", "attrs_of"]

#: The state's components, in order.
STATE_COMPONENTS = ("theta", "psi", "theta_dot", "psi_dot")
#: Units of the state's components.
STATE_UNITS = ("rad", "rad", "rad/s", "rad/s")
_STATE_UNITS_TEXT = "rad (theta, psi), rad/s (theta_dot, psi_dot)"

#: signal -> (long name, units); ``x`` and ``x_hat`` mix angles and rates:
#: a Dataset holds them per component (:func:`state_variables`).
SIGNAL_UNITS: dict[str, tuple[str, str]] = {
    "t": ("time", "s"),
    "x": ("plant state", _STATE_UNITS_TEXT),
    "x_hat": ("observer's state estimate", _STATE_UNITS_TEXT),
    "x_d": ("desired angles", "rad"),
    "u": ("commanded voltage", "V"),
    "u_applied": ("voltage applied to the plant, O(sat(u))", "V"),
    "y_f": ("measured (faulty) angles", "rad"),
    "lambda_hat": ("estimated sensor gain lambda_hat", "1"),
    "zeta_hat": ("controller's adaptive parameter zeta_hat", "1"),
}

#: coordinate -> (long name, units).
COORDINATES: dict[str, tuple[str, str]] = {
    "time": ("time", "s"),
    "channel": ("channel (pitch, yaw)", "1"),
    "run": ("run index of the sweep", "1"),
}


def attrs_of(long_name: str, units: str) -> dict[str, str]:
    """The CF attributes of a variable.

    Parameters
    ----------
    long_name : str
        What it is, in words.
    units : str
        Its unit, UDUNITS spelling (``"1"`` for a pure number).

    Returns
    -------
    dict of str to str
        ``{"long_name": ..., "units": ...}``.
    """
    return {"long_name": long_name, "units": units}


def signal_attrs(name: str) -> dict[str, str]:
    """CF attributes of a signal of :data:`heli.run.result.SIGNALS` or a coordinate.

    Parameters
    ----------
    name : str
        The signal (``"u"``) or coordinate (``"time"``).

    Returns
    -------
    dict of str to str
        ``{"long_name": ..., "units": ...}``.
    """
    long_name, units = SIGNAL_UNITS.get(name) or COORDINATES[name]
    return attrs_of(long_name, units)


def state_variables(name: str, values: Any, dims: tuple[str, ...]) -> dict[str, tuple[Any, Any, dict[str, str]]]:
    """The variables of a Dataset that hold a state signal, one per component,
    as each has its own unit (pint-xarray reads one unit per variable).

    Parameters
    ----------
    name : str
        ``"x"`` or ``"x_hat"``.
    values : numpy.ndarray
        The signal, its last axis the four components of :data:`STATE_COMPONENTS`.
    dims : tuple of str
        The dimensions of one component (``("time",)``, ``("run", "time")``).

    Returns
    -------
    dict
        ``"{name}_{component}"`` (``x_theta``, ``x_hat_psi_dot``) ->
        ``(dims, values[..., k], CF attributes)``, in component order.
    """
    long_name = SIGNAL_UNITS[name][0]
    return {f"{name}_{c}": (dims, values[..., k], attrs_of(f"{long_name}, {c}", unit))
            for k, (c, unit) in enumerate(zip(STATE_COMPONENTS, STATE_UNITS))}


#: The core's metric table (``_core.metric_table()``, metrics.rs): per metric
#: its name, component labels, units, long name and kind.
METRIC_TABLE: tuple[dict[str, Any], ...] = tuple(_core.metric_table())

#: metric (without its channel / state suffix) -> (long name, units of each
#: component), from the core's metric table.
_METRICS: dict[str, tuple[str, tuple[str, ...]]] = {
    e["name"]: (e["long_name"], tuple(e["units"])) for e in METRIC_TABLE if e["kind"] != "text"
}

_SUFFIX = re.compile(r"^(?P<name>.+?)_(?P<k>\d)$")


def metric_attrs(column: str) -> dict[str, str] | None:
    """CF attributes of a metric column (``tracking_rms_post_0``: pitch,
    ``observer_rms_pre_2``: theta_dot, ...), or None for an unknown one.

    Parameters
    ----------
    column : str
        A metric's name, with ``_k`` for its component k.

    Returns
    -------
    dict of str to str or None
        ``{"long_name": ..., "units": ...}`` from the core's metric table.
    """
    if column in _METRICS:
        long_name, units = _METRICS[column]
        text = _STATE_UNITS_TEXT if units == STATE_UNITS else ", ".join(dict.fromkeys(units))
        return attrs_of(long_name, text)
    m = _SUFFIX.match(column)
    if m is None or m["name"] not in _METRICS:
        return None
    long_name, units = _METRICS[m["name"]]
    k = int(m["k"])
    if k >= len(units) or len(units) == 1:
        return None
    names = ("theta", "psi", "theta_dot", "psi_dot") if len(units) == 4 else ("pitch", "yaw")
    return attrs_of(f"{long_name}, {names[k]}", units[k])


#: Scenario keys (the last part of a dotted path) with a physical unit, as
#: docs/scenario.md gives them; every other key is a pure number or a gain
#: in the paper's units.
_PARAMETER_UNITS: dict[str, str] = {
    "plant.m": "kg", "plant.G": "m/s^2", "plant.l": "m", "plant.Jp": "kg m^2", "plant.Jy": "kg m^2",
    "plant.Kpp": "N m/V", "plant.Kpy": "N m/V", "plant.Kyp": "N m/V", "plant.Kyy": "N m/V",
    "dead_zone.hr": "V", "dead_zone.hl": "V", "saturation.limit": "V",
    "fault.Tf": "s",
    "controller.filter_tau": "s",
    "estimator.omega_f": "rad/s", "estimator.rate_limit": "1/s", "estimator.antiwindup_tau": "s",
    "sensor.noise": "rad", "sensor.resolution": "rad",
    "disturbance.amplitude": "N m", "disturbance.bandwidth": "Hz", "disturbance.mean": "N m",
    "disturbance.sample_dt": "s",
    "reference.amplitude": "rad", "reference.omega": "rad/s", "reference.phase": "rad",
    "reference.offset": "rad",
    "simulation.t_end": "s", "simulation.dt": "s", "simulation.sample_rate": "Hz",
    "simulation.record_dt": "s", "simulation.command_limit": "V",
    "simulation.envelope.pitch": "rad", "simulation.envelope.yaw_error": "rad",
    "simulation.envelope.rate": "rad/s",
}


def parameter_attrs(path: str) -> dict[str, str]:
    """CF attributes of a swept scenario path (``fault.Tf``, ``fault.lam[0]``,
    ``model.Kpp``): its unit from docs/scenario.md, ``"1"`` for the rest.

    Parameters
    ----------
    path : str
        The dotted path, ``[i]`` for one entry of a list.

    Returns
    -------
    dict of str to str
        ``{"long_name": ..., "units": ...}``.
    """
    plain = re.sub(r"\[\d+\]$", "", path)
    key = re.sub(r"^model\.", "plant.", re.sub(r"^model_dead_zone\.", "dead_zone.", plain))
    return attrs_of(f"scenario parameter {path} (docs/scenario.md)", _PARAMETER_UNITS.get(key, "1"))


#: Units of the columns of a real-time log (heli.realtime.log.COLUMNS).
_LOG_UNITS: dict[str, str] = {
    "t": "s", "theta": "rad", "psi": "rad", "theta_dot": "rad/s", "psi_dot": "rad/s",
    "y_f_theta": "rad", "y_f_psi": "rad", "x_hat_theta": "rad", "x_hat_psi": "rad",
    "x_hat_theta_dot": "rad/s", "x_hat_psi_dot": "rad/s", "x_d_theta": "rad", "x_d_psi": "rad",
    "u_pitch": "V", "u_yaw": "V", "u_applied_pitch": "V", "u_applied_yaw": "V",
    "lambda_hat": "1", "zeta_hat": "1", "current_0": "A", "current_1": "A",
    "rotor_speed_0": "rad/s", "rotor_speed_1": "rad/s",
    "start_error": "s", "compute_time": "s", "work_time": "s", "overrun": "1", "missed": "1",
}


def column_unit(column: str) -> str:
    """The unit of a real-time log column.

    Parameters
    ----------
    column : str
        A column of :data:`heli.realtime.log.COLUMNS`.

    Returns
    -------
    str
        Its unit (``"1"`` for one heli does not know).
    """
    return _LOG_UNITS.get(column, "1")
