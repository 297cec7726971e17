"""Settings that make a run say less than it seems to, raised as a
:class:`~heli.errors.SuspiciousSettingWarning` (an inert RBF network has its
own warning, :mod:`heli.run.networks`):

- the run ends at or before the fault time ``fault.Tf`` (with a fault gain
  other than 1): the fault never happens, so the run says nothing about the
  fault-tolerant part of the scheme;
- the voltage saturation (``[saturation]``) clamps the command on a channel
  for more than :data:`SATURATED_SHARE` of the samples of a run that did
  not diverge: the controller is then mostly not the one in (55), its
  command being cut to the limit (the core's metrics have no saturation
  share, so it is counted here from ``Result.u``).

Silence one with ``warnings.filterwarnings("ignore",
category=heli.errors.SuspiciousSettingWarning)``."""

from __future__ import annotations

import warnings

import numpy as np

from .. import _core
from ..config import Scenario
from ..errors import SuspiciousSettingWarning

__all__ = ["SATURATED_SHARE", "fault_never_happens", "saturated_share", "warn_if_fault_never_happens",
           "warn_if_saturated", "inactive_settings", "warn_if_inactive"]

#: Above this share of the samples clamped, on either channel, a run is
#: "mostly saturated".
SATURATED_SHARE = 0.5


def fault_never_happens(scenario: Scenario, duration: float | None = None) -> bool:
    """Whether a run of ``duration`` s (default: ``simulation.t_end``) ends at
    or before ``fault.Tf`` while the fault is one (a gain other than 1).

    Parameters
    ----------
    scenario : Scenario
        The run's scenario.
    duration : float, optional
        The run's length, s; by default ``simulation.t_end``.

    Returns
    -------
    bool
        True when the fault never happens in the run.
    """
    end = scenario.simulation.t_end if duration is None else duration
    return end <= scenario.fault.Tf and any(lam != 1.0 for lam in scenario.fault.lam)


def warn_if_fault_never_happens(scenario: Scenario, what: str, duration: float | None = None,
                                stacklevel: int = 2) -> None:
    """A SuspiciousSettingWarning when :func:`fault_never_happens`.

    Parameters
    ----------
    scenario : Scenario
        The run's scenario.
    what : str
        Names the run in the message.
    duration : float, optional
        The run's length, s; by default ``simulation.t_end``.
    stacklevel : int, optional
        As for :func:`warnings.warn`, from the caller.
    """
    if not fault_never_happens(scenario, duration):
        return
    end = scenario.simulation.t_end if duration is None else duration
    length = "simulation.t_end" if duration is None else "the duration"
    warnings.warn(f"{what}: {length} = {end:g} s ends at or before fault.Tf = {scenario.fault.Tf:g} s: "
                  "the fault never happens", SuspiciousSettingWarning, stacklevel=stacklevel + 1)


def saturated_share(scenario: Scenario, u: np.ndarray) -> tuple[float, float] | None:
    """Per channel, the share of the commands ``u`` (n, 2) at or beyond the
    saturation limit.

    Parameters
    ----------
    scenario : Scenario
        The run's scenario.
    u : numpy.ndarray, shape (n, 2)
        The commands, V.

    Returns
    -------
    tuple of float or None
        (pitch, yaw) shares in [0, 1]; None when the saturation is off or
        there are no samples.
    """
    sat = scenario.saturation
    if not sat.enabled or len(u) == 0:
        return None
    clamped = np.abs(np.asarray(u, dtype=float)) >= np.asarray(sat.limit)
    pitch, yaw = clamped.mean(axis=0)
    return float(pitch), float(yaw)


def warn_if_saturated(scenario: Scenario, u: np.ndarray, what: str, diverged: bool = False,
                      stacklevel: int = 2) -> None:
    """A SuspiciousSettingWarning when the saturation clamps the command of
    a channel for more than :data:`SATURATED_SHARE` of the samples of a run
    that did not diverge (a diverged run's status says enough).

    Parameters
    ----------
    scenario : Scenario
        The run's scenario.
    u : numpy.ndarray, shape (n, 2)
        The commands, V.
    what : str
        Names the run in the message.
    diverged : bool, optional
        The run diverged: no warning.
    stacklevel : int, optional
        As for :func:`warnings.warn`, from the caller.
    """
    if diverged:
        return
    share = saturated_share(scenario, u)
    if share is None or max(share) <= SATURATED_SHARE:
        return
    limit = scenario.saturation.limit
    warnings.warn(f"{what}: the saturation clamps the command for {share[0]:.0%} / {share[1]:.0%} "
                  f"of the run (pitch / yaw, limit {limit[0]:g} / {limit[1]:g} V): the controller "
                  "is mostly not acting as designed", SuspiciousSettingWarning,
                  stacklevel=stacklevel + 1)


def inactive_settings(scenario: Scenario) -> list[tuple[str, str]]:
    """The keys ``scenario`` sets away from their defaults that its own modes
    make inactive, each with the setting that ignores it (the core's one
    rule, ``heli_core::scenario::inactive``): ``plant.rotor.tau`` with
    ``plant.rotor.model = "off"``, say.

    Parameters
    ----------
    scenario : Scenario
        The run's scenario.

    Returns
    -------
    list of tuple of str
        ``(key, the setting that ignores it)`` for each.
    """
    return _core.inactive_settings(scenario.to_json())


def warn_if_inactive(scenario: Scenario, what: str, stacklevel: int = 2) -> None:
    """A SuspiciousSettingWarning naming each key the scenario's modes ignore
    (:func:`inactive_settings`).

    Parameters
    ----------
    scenario : Scenario
        The run's scenario.
    what : str
        Names the run in the message.
    stacklevel : int, optional
        As for :func:`warnings.warn`, from the caller.
    """
    found = inactive_settings(scenario)
    if found:
        listed = "; ".join(f"{key} (ignored with {why})" for key, why in found)
        warnings.warn(f"{what}: set but inactive: {listed}", SuspiciousSettingWarning, stacklevel=stacklevel + 1)
