"""Which RBF networks act in the runs behind a verdict (:mod:`heli.run.networks`):
the flag the report sets beside every verdict that depends on an inert
network, and ``networks.md``, the shares and activations of every distinct run
of ``main`` and ``section_v``. Every number is read from the runs' metrics."""

from __future__ import annotations

import os

from ..io.atomic import atomic_open
from ..run.networks import INERT_SHARE, NETWORKS, inert_networks
from .audit import CaseMap, Claim, Entry, Lookup, case_label, distinct, num
from .outcome import Outcome
from .tables import markdown_table


__all__ = ["flags", "claim_flags", "write_networks", "NETWORK_SETS"]

#: The run sets networks.md covers.
NETWORK_SETS = ("main", "section_v")


def _pct(v: float | None) -> str:
    return "n/a" if v is None else f"{100 * v:.3g} %"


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
                         f"(share <= {_pct(top)})")
    return "; ".join(parts)


def claim_flags(get: Lookup, case_map: CaseMap, claim: Claim) -> str:
    """The inert flags of the runs one claim read."""
    return flags(distinct(get, claim.needs(case_map)), claim.networks)


def _row(set_name: str, e: Entry) -> list[str]:
    m = e.metrics
    cells = ["/".join(_pct(x) for x in m[k]) if m.get(k) and None not in m[k] else "none"
             for k in NETWORKS.values()]
    acts = [f"{m[f'{n}_activation_peak']:.3g} / {m[f'{n}_activation_mean']:.3g}"
            if m.get(f"{n}_activation_peak") is not None else "none" for n in NETWORKS]
    inert = ", ".join(inert_networks(m)) or "none"
    numbers = [num(e, c) for c in (*cells, *acts, inert)]
    return [set_name, e.run_id, " = ".join(case_label(c) for c in e.aliases), *numbers]


def write_networks(path: str | os.PathLike, o: Outcome) -> None:
    """networks.md: per distinct run of NETWORK_SETS, each network's share and activation."""
    p = o.store.plan
    rows = []
    for set_name in NETWORK_SETS:
        if set_name in p.sets:
            rows += [_row(set_name, e) for e in distinct(o.store.lookup(set_name), tuple(p.cases(set_name)))]
    names = list(NETWORKS)
    lines = [
        "# The RBF networks of every run of `main` and `section_v`", "",
        "Written by `heli reproduce` from the runs' metrics (`heli.run.networks`). Share, per channel "
        "(pitch / yaw): for the controller network, the RMS of its effect on the command (u less "
        "u with W3^T S3 taken out of gamma (53)) over the RMS of u; for the observer network, the "
        "RMS of W^T S (26) over the RMS of x_hat2' (23). Activation: the peak and the mean over "
        "the run of max_i S_i (16). A network whose share is below "
        f"{INERT_SHARE:.0%} on both channels is **inert**: it does nothing that matters in that "
        "run. `none`: the controller has no such network (the comparison controller (66) has no "
        "W3^T S3).", "",
        *markdown_table(("run set", "run", "cases", *(f"{n} share" for n in names),
                         *(f"{n} activation peak / mean" for n in names), "inert"), rows), ""]
    with atomic_open(path, "w") as f:
        f.write("\n".join(lines))
