"""The claims over the design space (:mod:`..planning.design`): :func:`judge`
applies the claims to each design point, on the cases that point ran, and
:func:`summarise` counts, per claim, the points where it holds, holds in
part and does not, and the option values that move it off the default's
verdict. Nothing here is about a result: every count is computed."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from ..planning.cases import SECTION_IV_MAP
from ..planning.design import FACTORS, Factor, point_of
from ..planning.plan import Variant
from ..running.store import Lookup
from .claims import CLAIMS, audit
from .finding import Finding
from .rules import VERDICTS

__all__ = ["CONTROL_CLAIMS", "FIXED_CLAIMS", "judge", "ClaimSpace", "summarise"]

#: The claims of Case B's pair (Claims 7, 8), which every point runs, and of
#: Case C's (Claim 9), which the fixed points run (:mod:`..planning.design`);
#: the observer claims are judged on the observer tier only.
CONTROL_CLAIMS = ("proposed_better", "comparison_overshoot")
FIXED_CLAIMS = ("no_compensation_fails",)


def judge(lookup: Callable[[str], Lookup], available: Callable[[str, str], bool],
          variants: list[Variant]) -> dict[str, dict[str, Finding]]:
    """Design point -> claim -> finding, for every claim whose cases the point ran."""
    def ran_in(name: str) -> Callable[[str], bool]:
        return lambda case: available(name, case)

    return {v.name: audit(lookup(v.name), SECTION_IV_MAP, ran_in(v.name)) for v in variants}


@dataclass
class ClaimSpace:
    """One claim over the design: its verdict per point, the counts, the default's."""

    claim: str
    verdicts: dict[str, str]            # point name -> verdict
    default: str                         # the default point's verdict
    counts: dict[str, int] = field(default_factory=dict)
    #: (factor, level, points with that level whose verdict differs from the default's, points with it)
    by_level: list[tuple[Factor, Any, int, int]] = field(default_factory=list)
    #: (factor, level, verdict) of the one-at-a-time points whose verdict differs
    moves: list[tuple[Factor, Any, str]] = field(default_factory=list)

    @property
    def n(self) -> int:
        return len(self.verdicts)

    @property
    def flipped(self) -> int:
        return sum(v != self.default for v in self.verdicts.values())


def summarise(findings: dict[str, dict[str, Finding]], variants: list[Variant]) -> dict[str, ClaimSpace]:
    """Claim -> its :class:`ClaimSpace` over the points that judged it. An
    option value *moves* a claim when its one-at-a-time point (every other
    option at the default) gives another verdict than the default point."""
    pts = {v.name: point_of(v) for v in variants}
    single = {p: n for n, p in pts.items() if sum(a != f.default for a, f in zip(p, FACTORS)) == 1}
    default = variants[0].name
    out: dict[str, ClaimSpace] = {}
    for claim in CLAIMS:
        verdicts = {n: f[claim.id].verdict for n, f in findings.items() if claim.id in f}
        if default not in verdicts:
            continue
        s = ClaimSpace(claim.id, verdicts, verdicts[default],
                       {v: sum(x == v for x in verdicts.values()) for v in VERDICTS})
        for i, f in enumerate(FACTORS):
            for level in f.levels:
                if level == f.default:
                    continue
                names = [n for n in verdicts if pts[n][i] == level]
                if names:
                    s.by_level.append((f, level, sum(verdicts[n] != s.default for n in names), len(names)))
                p = pts[default][:i] + (level,) + pts[default][i + 1:]
                name = single.get(p)
                if name in verdicts and verdicts[name] != s.default:
                    s.moves.append((f, level, verdicts[name]))
        out[claim.id] = s
    return out
