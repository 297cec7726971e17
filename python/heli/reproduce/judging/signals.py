"""The measured-signal form against the oracle one (docs/measured-signals.md):
on which cases of a run set lambda_hat settles (the core's
``lambda_settle_time``); the writing sets the runs of each pair of
:data:`..planning.signals.PAIRS` side by side."""

from __future__ import annotations

from ..running.store import Store
from .finding import case_label

__all__ = ["settles"]


def settles(store: Store, set_name: str) -> tuple[list[str], list[str]]:
    """Cases of a set (with an estimator) whose lambda_hat settles, and those that do not."""
    yes: list[str] = []
    no: list[str] = []
    for c in store.plan.cases(set_name):
        e = store.entry(set_name, c)
        if e.scenario.controller.kind == "no_fault_compensation":
            continue
        (yes if e.metrics.get("lambda_settle_time") is not None else no).append(case_label(c))
    return yes, no
