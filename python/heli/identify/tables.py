"""The identification's numbers as Markdown: the free parameters with their
standard errors, what the data could not split, and each experiment's step
metrics, measured against predicted, with the targets of
docs/identification.md where they apply (in sample and out of sample)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

__all__ = ["parameter_table", "metrics_table", "TARGETS"]

#: The targets of an identification of the Aero 2 (docs/identification.md):
#: metric -> (kind, bound): "rel" a relative error, "abs" an absolute one (in
#: the metric's unit), "nrmse" a largest NRMSE.
TARGETS: dict[str, tuple[str, float]] = {
    "pitch": ("nrmse", 0.10), "period": ("rel", 0.05), "final": ("abs", 0.02), "liftoff": ("abs", 0.1),
    "rotor0_t63": ("rel", 0.05), "rotor0_t90": ("rel", 0.05), "rotor0_final_current": ("rel", 0.10),
}
_UNITS = {"liftoff": "s", "rise": "s", "period": "s", "overshoot": "%", "final": "rad", "rotor0_t63": "s",
          "rotor0_t90": "s", "rotor0_final_speed": "file units", "rotor0_final_current": "A"}


def _g(v: Any) -> str:
    return "n/a" if v is None or (isinstance(v, float) and not math.isfinite(v)) else f"{v:.4g}"


def parameter_table(ident: Any) -> str:
    """Each free parameter: stage, value, naive and effective standard error."""
    rows = ["| parameter | stage | value | standard error | effective standard error |", "|---|---|---:|---:|---:|"]
    for name, p in ident.parameters.items():
        rows.append(f"| `{name}` | {p['stage']} | {_g(p['value'])} | {_g(p['stderr'])} | "
                    f"{_g(p['stderr_effective'])} |")
    for name, why in ident.not_identifiable.items():
        rows.append(f"| `{name}` | | not identifiable: {why} | | |")
    out = "\n".join(rows)
    if ident.combinations:
        pairs = "; ".join(f"`{a}` and `{b}` (correlation {r:+.4f})" for a, b, r in ident.combinations)
        out += f"\n\nIdentified only in combination: {pairs}."
    return out


def _verdict(name: str, measured: Any, predicted: Any) -> str:
    if name not in TARGETS or measured is None or predicted is None:
        return ""
    kind, bound = TARGETS[name]
    if kind == "rel":
        err = predicted / measured - 1
        return f"{err:+.1%} (target {bound:.0%}): {'met' if abs(err) <= bound else 'NOT met'}"
    err = predicted - measured
    return f"{err:+.3g} (target {bound:g}): {'met' if abs(err) <= bound else 'NOT met'}"


def metrics_table(fits: Sequence[Any], labels: Sequence[str]) -> str:
    """One block per experiment fit (in or out of sample, as ``labels``
    says): NRMSE per channel, then each step metric measured, predicted, its
    error and the target's verdict."""
    rows = ["| experiment | metric | measured | predicted | error and target |", "|---|---|---:|---:|---|"]
    for fit, label in zip(fits, labels):
        name = f"{fit.experiment.name} ({label})"
        for channel, value in fit.nrmse.items():
            bound = TARGETS.get(channel, ("", math.nan))[1]
            verdict = "" if channel not in TARGETS else (
                f"target <= {bound:.0%}: {'met' if value <= bound else 'NOT met'}")
            rows.append(f"| {name} | NRMSE {channel} | | {value:.2%} | {verdict} |")
        for metric, measured in fit.metrics.items():
            predicted = fit.predicted.get(metric)
            if measured is None and predicted is None:
                continue
            unit = _UNITS.get(metric, "")
            rows.append(f"| {name} | {metric} ({unit}) | {_g(measured)} | {_g(predicted)} | "
                        f"{_verdict(metric, measured, predicted)} |")
    return "\n".join(rows)
