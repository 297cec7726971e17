"""Whether each RBF network acts in a run (docs/networks.md).

The core measures, per channel, the share of each network in what it enters
(``Result.metrics``): ``controller_network_share`` is the RMS of the
controller network's effect on the command of (55) (u less u with W3^T S(X)
taken out of gamma (53)) over the RMS of u; ``observer_network_share`` is the
RMS of W^T S(x_hat) (26) over the RMS of x_hat2' (23). A network whose share
is below :data:`INERT_SHARE` on both channels does nothing that matters: a
verdict about the scheme then says nothing about that network."""

from __future__ import annotations

import warnings
from typing import Any

from ..config import Scenario
from ..errors import InertNetworkWarning

__all__ = ["INERT_SHARE", "NETWORKS", "inert_networks", "inert_by_construction", "warn_if_inert"]

#: The plant keys that are the plant's own configuration, not dynamics a
#: model could get wrong (the model may not carry them).
_PLANT_ONLY = ("rotor", "stops", "yaw_lock")

#: Below this share (1 %) on both channels a network counts as inert.
INERT_SHARE = 0.01

#: network name -> its share metric.
NETWORKS = {"controller": "controller_network_share", "observer": "observer_network_share"}


def inert_networks(metrics: dict[str, Any]) -> dict[str, list[float]]:
    """The networks of a run whose share is below :data:`INERT_SHARE` on both
    channels, with their shares; networks the controller does not have, and
    diverged runs, are left out.

    Parameters
    ----------
    metrics : dict
        A run's metrics (:attr:`heli.Result.metrics`).

    Returns
    -------
    dict of str to list of float
        Network (``"observer"``, ``"controller"``) -> its (pitch, yaw) shares.
    """
    out = {}
    for name, key in NETWORKS.items():
        share = metrics.get(key)
        if not share or any(v is None for v in share):
            continue
        if max(share) < INERT_SHARE:
            out[name] = list(share)
    return out


def inert_by_construction(scenario: Scenario) -> set[str]:
    """The networks a scenario leaves nothing to learn: the observer's, when
    its model is the plant (no Delta A, no wind, and in (22)-(23) the dead
    zone's true output or a nominal dead zone equal to the plant's): its
    velocity error then has nothing systematic in it, as
    in every Section IV case (docs/networks.md). Warning of those teaches
    nothing; ``heli reproduce`` states it once.

    Parameters
    ----------
    scenario : Scenario
        The run's scenario.

    Returns
    -------
    set of str
        The names of those networks (``{"observer"}`` or empty).
    """
    dynamics = {k: v for k, v in scenario.plant.to_dict().items() if k not in _PLANT_ONLY}
    model = {k: v for k, v in scenario.model.to_dict().items() if k not in _PLANT_ONLY}
    exact = (dynamics == model and scenario.plant.uncertainty == 0.0 and scenario.disturbance.kind == "none"
             and (scenario.observer.dead_zone_signal == "truth"
                  or (scenario.observer.dead_zone_signal == "nominal"
                      and scenario.model_dead_zone == scenario.dead_zone)))
    return {"observer"} if exact else set()


def warn_if_inert(metrics: dict[str, Any], what: str, scenario: Scenario | None = None) -> None:
    """An :class:`~heli.errors.InertNetworkWarning` for each inert network of
    a run (``what`` names it) that is not inert by construction
    (:func:`inert_by_construction`): a warning only where a setting could
    make the network act.

    Parameters
    ----------
    metrics : dict
        The run's metrics.
    what : str
        Names the run in the message.
    scenario : Scenario, optional
        The run's scenario; without it, every inert network warns.
    """
    expected = inert_by_construction(scenario) if scenario is not None else set()
    for name, share in inert_networks(metrics).items():
        if name in expected:
            continue
        warnings.warn(
            f"{what}: the {name} network is inert (share {share[0]:.2%} / {share[1]:.2%} pitch / yaw, "
            f"below {INERT_SHARE:.0%}): its centres, width or learning rate leave it doing nothing "
            f"(docs/networks.md)", InertNetworkWarning, stacklevel=3)
