"""``heli reproduce``: every simulation case of the paper's Section IV (and
the Section V settings, simulated), figures beside Figs. 3-7, a metrics
table, run.toml and a claims audit REPORT.md written from the numbers.

>>> from heli.reproduce import reproduce
>>> outcome = reproduce("heli-results", quick=True)  # doctest: +SKIP

``docs/reproduce.md`` lists the runs, the verdict rules and how to
regenerate one figure from run.toml."""

from __future__ import annotations

from .judging.outcome import Outcome
from .pipeline import FILES, reproduce, regenerate_figure
from .planning.assemble import plan
from .writing.figures import FIGURES
from .writing.runfile import RunFile, load_runfile

__all__ = ["reproduce", "regenerate_figure", "plan", "Outcome", "FIGURES", "FILES",
           "RunFile", "load_runfile"]
