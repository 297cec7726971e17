"""The paper's cases: the presets of Section IV, those of Section V (run as
simulations), and the part each plays in the claims of its section
(:class:`CaseMap`): the plan runs these cases, the claims read them."""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["SECTION_IV", "SECTION_V", "EXPERIMENT_CASES", "CaseMap", "SECTION_IV_MAP",
           "SECTION_V_MAP"]

#: Section IV simulation cases (Figs. 3-7), in the paper's order.
SECTION_IV = (
    "case_1_1", "case_1_2", "case_1_3", "case_2_1", "case_2_2", "case_2_3",
    "case_3_1", "case_3_2", "case_b_proposed", "case_b_comparison",
    "case_c_proposed", "case_c_no_compensation",
)
#: Section V experiment settings (Figs. 9-13), run as simulations only.
SECTION_V = (
    "case_4_1", "case_4_2", "case_4_3", "case_5_1", "case_5_2", "case_5_3",
    "case_6_1", "case_6_2", "exp_b_proposed", "exp_b_comparison",
    "exp_c_proposed", "exp_c_no_compensation",
)
#: The experiment's controller cases (Figs. 12-13).
EXPERIMENT_CASES = ("exp_b_proposed", "exp_b_comparison", "exp_c_no_compensation")


@dataclass(frozen=True)
class CaseMap:
    """Which presets play which role in the claims of one section."""

    section: str
    observer: tuple[str, ...]
    r2_sweep: tuple[str, str, str]
    r1_sweep: tuple[str, str, str]
    best: str
    b_pair: tuple[str, str]  # proposed, comparison
    c_pair: tuple[str, str]  # proposed, without fault compensation
    r1_note: str = ""

    def every(self) -> tuple[str, ...]:
        """Every case that plays a role, each once, in the order of the roles."""
        roles = (*self.observer, *self.r2_sweep, *self.r1_sweep, self.best, *self.b_pair, *self.c_pair)
        return tuple(dict.fromkeys(roles))


SECTION_IV_MAP = CaseMap(
    "IV", ("case_1_1", "case_1_2", "case_1_3", "case_2_1", "case_2_2", "case_2_3",
           "case_3_1", "case_3_2"),
    ("case_1_1", "case_1_2", "case_1_3"), ("case_2_1", "case_2_2", "case_2_3"), "case_1_2",
    ("case_b_proposed", "case_b_comparison"), ("case_c_proposed", "case_c_no_compensation"))
SECTION_V_MAP = CaseMap(
    "V", ("case_4_1", "case_4_2", "case_4_3", "case_5_1", "case_5_2", "case_5_3",
          "case_6_1", "case_6_2"),
    ("case_4_1", "case_4_2", "case_4_3"), ("case_5_1", "case_5_2", "case_5_3"), "case_4_2",
    ("exp_b_proposed", "exp_b_comparison"), ("exp_c_proposed", "exp_c_no_compensation"),
    r1_note="Case 5 as printed also changes r2 (1e-5, 1e-5, 1e-4): not a pure r1 sweep.")
