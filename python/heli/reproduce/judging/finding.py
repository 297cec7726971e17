"""The vocabulary of the claims audit: a claim (:class:`Claim`) and its
finding on one run set (:class:`Finding`), and the formats of the numbers a
finding shows (a diverged run shows its divergence, never its numbers). The
claims themselves are in :mod:`.claims`."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

from ..planning.cases import CaseMap
from ..running.store import Entry, Lookup

__all__ = ["Claim", "Finding", "fmt", "pair", "percent", "case_label", "setting_label", "distinct",
           "normalised", "shown", "num", "NO_NUMBER"]


@dataclass(frozen=True)
class Claim:
    """A statement of the paper's text, the rule that judges it, and the
    same statement as Section V makes it (``text_v``)."""

    id: str
    text: str
    rule: str
    evaluate: Callable[[Lookup, CaseMap], Finding]
    sections: tuple[str, ...] = ("IV", "V")
    text_v: str = ""
    #: The cases the claim reads, in a section's case map.
    needs: Callable[[CaseMap], tuple[str, ...]] = lambda m: ()
    #: The RBF networks its verdict speaks about ("controller": W3^T S3 of
    #: (51)-(53); "observer": W^T S of (26) in (23), and DeltaA_hat of (66)).
    networks: tuple[str, ...] = ()

    def text_for(self, section: str) -> str:
        return self.text_v if section == "V" and self.text_v else self.text


@dataclass
class Finding:
    """A claim's verdict on one run set, its one-line summary, and the table
    of numbers it was decided on."""

    verdict: str
    summary: str
    headers: tuple[str, ...] = ()
    rows: Sequence[tuple[str, ...]] = field(default_factory=list)
    claim: Claim | None = None
    section: str = "IV"

    @property
    def text(self) -> str:
        return self.claim.text_for(self.section) if self.claim else ""


# -- formatting ---------------------------------------------------------------

def fmt(v: float | None, digits: int = 3) -> str:
    if v is None or (isinstance(v, float) and math.isinf(v)):
        return "n/a"
    return f"{v:.{digits}g}"


def pair(v: list | None, digits: int = 3) -> str:
    return "n/a" if v is None else "/".join(fmt(x, digits) for x in v)


def percent(v: float | None) -> str:
    """A fraction as a percentage, 3 significant digits."""
    return "n/a" if v is None else f"{100 * v:.3g} %"


#: The cell beside a diverged run's description, where a number would be.
NO_NUMBER = "-"


def shown(e: Entry, cells: tuple[str, ...]) -> tuple[str, ...]:
    """The cells of a run's numbers, or, for a diverged run, its description
    in the first cell and NO_NUMBER in the others: never its numbers."""
    if not e.diverged:
        return cells
    return (num(e, ""),) + (NO_NUMBER,) * (len(cells) - 1)


def num(e: Entry, text: str) -> str:
    """``text`` (a run's number), or the run's divergence if it diverged."""
    return (e.divergence or "diverged") if e.diverged else text


def case_label(case: str) -> str:
    """``case_1_2`` -> ``1.2``; ``case_b_comparison`` -> ``B comparison``."""
    head, _, rest = case.partition("_")
    parts = rest.split("_", 1)
    if parts[0].isdigit():
        return ".".join(parts)
    prefix = "exp. " if head == "exp" else ""
    return f"{prefix}{parts[0].upper()} {parts[1].replace('_', ' ')}"


def setting_label(e: Entry) -> str:
    o = e.scenario.observer
    names = " = ".join(case_label(c) for c in e.aliases)
    return f"{names} (r1 {o.r1:g}, r2 {o.r2:g}, Tf {e.scenario.fault.Tf:g} s)"


def distinct(get: Lookup, cases: tuple[str, ...]) -> list[Entry]:
    seen, out = set(), []
    for c in cases:
        e = get(c)
        if e.run_id not in seen:
            seen.add(e.run_id)
            out.append(e)
    return out


def normalised(values: list | None, amp) -> float:
    """Mean over the two channels of value / amplitude; inf when undefined."""
    if values is None:
        return math.inf
    return (values[0] / amp[0] + values[1] / amp[1]) / 2
