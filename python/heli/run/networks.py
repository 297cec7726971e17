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

from ..errors import InertNetworkWarning

__all__ = ["INERT_SHARE", "NETWORKS", "inert_networks", "warn_if_inert"]

#: Below this share (1 %) on both channels a network counts as inert.
INERT_SHARE = 0.01

#: network name -> its share metric.
NETWORKS = {"controller": "controller_network_share", "observer": "observer_network_share"}


def inert_networks(metrics: dict[str, Any]) -> dict[str, list[float]]:
    """The networks of a run whose share is below :data:`INERT_SHARE` on both
    channels, with their shares; networks the controller does not have, and
    diverged runs, are left out."""
    out = {}
    for name, key in NETWORKS.items():
        share = metrics.get(key)
        if not share or any(v is None for v in share):
            continue
        if max(share) < INERT_SHARE:
            out[name] = list(share)
    return out


def warn_if_inert(metrics: dict[str, Any], what: str) -> None:
    """An :class:`~heli.errors.InertNetworkWarning` for each inert network of
    a run (``what`` names it)."""
    for name, share in inert_networks(metrics).items():
        warnings.warn(
            f"{what}: the {name} network is inert (share {share[0]:.2%} / {share[1]:.2%} pitch / yaw, "
            f"below {INERT_SHARE:.0%}): its centres, width or learning rate leave it doing nothing "
            f"(docs/networks.md)", InertNetworkWarning, stacklevel=3)
