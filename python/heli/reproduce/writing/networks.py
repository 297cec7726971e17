"""``networks.md``: the share and activation of each RBF network
(:mod:`heli.run.networks`) in every distinct run of ``main`` and
``section_v``, for docs to link to. Every number is read from the runs' metrics."""

from __future__ import annotations

import os

from ...io.atomic import atomic_open
from ...run.networks import INERT_SHARE, NETWORKS, inert_networks
from ..judging.finding import case_label, distinct, num, percent
from ..judging.outcome import Outcome
from ..running.store import Entry
from .tables import markdown_table

__all__ = ["write_networks", "NETWORK_SETS"]

#: The run sets networks.md covers.
NETWORK_SETS = ("main", "section_v")


def _row(set_name: str, e: Entry) -> list[str]:
    m = e.metrics
    cells = ["/".join(percent(x) for x in m[k]) if m.get(k) and None not in m[k] else "none"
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
