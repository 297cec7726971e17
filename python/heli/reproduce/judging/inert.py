"""Which RBF networks act in the runs behind a verdict (:mod:`heli.run.networks`):
the flag the report sets beside every verdict that depends on an inert
network. Every number is read from the runs' metrics."""

from __future__ import annotations

from ...run.networks import NETWORKS, inert_networks
from ..planning.cases import CaseMap
from ..running.store import Entry, Lookup
from .finding import Claim, distinct, percent

__all__ = ["flags", "claim_flags"]


def flags(entries: list[Entry], networks: tuple[str, ...]) -> str:
    """"observer network inert in 6 of 6 runs (share <= 0.036 %)" for each of
    ``networks`` inert (share below INERT_SHARE on both channels) in some of
    ``entries``; runs without that network, or diverged, are not counted."""
    parts = []
    for name in networks:
        having = [e for e in entries if not e.diverged and e.metrics.get(NETWORKS[name])
                  and None not in e.metrics[NETWORKS[name]]]
        inert = [inert_networks(e.metrics)[name] for e in having if name in inert_networks(e.metrics)]
        if inert:
            top = max(max(s) for s in inert)
            parts.append(f"{name} network inert in {len(inert)} of {len(having)} runs "
                         f"(share <= {percent(top)})")
    return "; ".join(parts)


def claim_flags(get: Lookup, case_map: CaseMap, claim: Claim) -> str:
    """The inert flags of the runs one claim read."""
    return flags(distinct(get, claim.needs(case_map)), claim.networks)
