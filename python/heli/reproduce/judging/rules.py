"""The thresholds of the claims audit, each with the reason for its value,
and the three verdicts. ``docs/reproduce.md`` and REPORT.md print these
numbers from here, so the rules stated and the rules applied are one."""

from __future__ import annotations

from ..running.measures import ACCURATE_FRACTION, MERGE_S, QUICK_S, RAIL_V

__all__ = [
    "HOLDS", "PARTLY", "FAILS", "VERDICTS", "ACCURATE_FRACTION", "QUICK_S", "RAIL_V",
    "MERGE_S", "FAILED_FRACTION", "PRECISE_FRACTION", "MARGIN", "OVERSHOOT_RATIO",
    "UNSTABLE_U_RATIO", "MIN_ORDER", "ROUND_OFF", "ROUND_OFF_ABS", "SPIKE_RATIO", "THRESHOLDS", "tally",
]

HOLDS, PARTLY, FAILS = "holds", "holds in part", "does not hold"
VERDICTS = (HOLDS, PARTLY, FAILS)

#: "Tracking fails": tracking RMS above 10 % of the amplitude, five times the
#: "accurate" band; a miss that size is plain in a figure of the sine.
FAILED_FRACTION = 0.10
#: "Precisely": |lambda_hat - lambda| at the end of the run within 1 % of lambda.
PRECISE_FRACTION = 0.01
#: "Better" / "best": at least 5 % lower than the other, on the same horizon.
#: Far above the numerical error (see the order check), and small enough
#: that a difference below it would not be visible in a figure.
MARGIN = 0.05
#: "Voltage overshoot" of the comparison controller: its peak |u| more than
#: 10 % above the proposed controller's on a channel, or more separate
#: excursions beyond the rail than the proposed controller has.
OVERSHOOT_RATIO = 1.10
#: "Instability" of the comparison controller: it diverges, or after the fault
#: transient its command RMS exceeds 1.5 times the proposed controller's on a
#: channel (a sustained voltage oscillation the proposed controller lacks).
UNSTABLE_U_RATIO = 1.5
#: The order check: RK4 is fourth order; an observed order of at least 3.5
#: (dt 2e-4, 1e-4, 5e-5 s) leaves half an order for a step that is not yet
#: wholly in the asymptotic range.
MIN_ORDER = 3.5
#: Differences below this fraction of the value, or below ROUND_OFF_ABS in its
#: unit (a few ulps of the state, whose angles and rates are ~0.3), are
#: round-off, not a truncation error with an order.
ROUND_OFF = 1e-10
ROUND_OFF_ABS = 1e-15
#: A peak over every step more than 1 % above the peak on the recorded samples
#: is a spike narrower than the record interval ("set by a spike").
SPIKE_RATIO = 1.01

#: (name, value, meaning and reason) for the report.
THRESHOLDS = (
    ("accurate", f"error within {ACCURATE_FRACTION:.0%} of the reference amplitude of its channel",
     "an error this size is about a line width in a figure of the whole sine"),
    ("quickly", f"{QUICK_S:g} s", "a sixth of the 2 pi s reference period"),
    ("precisely", f"{PRECISE_FRACTION:.0%} of lambda", "lambda_hat at the end of the run"),
    ("settled (lambda_hat)", "within 2 % of lambda to the end", "the core's lambda_settle_time"),
    ("fails (tracking)", f"RMS above {FAILED_FRACTION:.0%} of the amplitude",
     "five times the accurate band"),
    ("better / best", f"at least {MARGIN:.0%} lower",
     "above the numerical error, below what a figure would show"),
    ("overshoot", f"peak |u| > {OVERSHOOT_RATIO:g} x the proposed's, or more excursions beyond "
     f"{RAIL_V:g} V (gaps under {MERGE_S * 1000:g} ms merged)", "the paper's 'multiple voltage overshoot'"),
    ("unstable", f"diverged, or command RMS after the transient > {UNSTABLE_U_RATIO:g} x the proposed's",
     "a sustained voltage oscillation"),
    ("after the transient", f"from Tf + {QUICK_S:g} s to the end of the run",
     "the window in which the claims say tracking and estimation are accurate again"),
)


def tally(met: list[bool]) -> str:
    """All met: holds; some: holds in part; none (or nothing to judge): does not hold."""
    if met and all(met):
        return HOLDS
    return PARTLY if any(met) else FAILS
