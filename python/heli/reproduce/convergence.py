"""The half-step check: the cases of :data:`.cases.CONVERGENCE_CASES` at
``simulation.dt`` and at ``dt / 2``, metric by metric, with the relative
difference and the pass rule of :mod:`.rules`."""

from __future__ import annotations

from dataclasses import dataclass

from .rules import CONVERGENCE_FLOOR, CONVERGENCE_TOL

__all__ = ["COMPARED", "Comparison", "compare"]

#: (metric, component names, unit of each component)
COMPARED: tuple[tuple[str, tuple[str, ...], tuple[str, ...]], ...] = (
    ("tracking_rms_pre", ("theta", "psi"), ("rad", "rad")),
    ("tracking_rms_post", ("theta", "psi"), ("rad", "rad")),
    ("tracking_max_post", ("theta", "psi"), ("rad", "rad")),
    ("observer_rms_pre", ("e1", "e2", "e3", "e4"), ("rad", "rad", "rad/s", "rad/s")),
    ("observer_rms_post", ("e1", "e2", "e3", "e4"), ("rad", "rad", "rad/s", "rad/s")),
    ("lambda_settle_time", ("",), ("s",)),
    ("lambda_hat_final", ("",), ("",)),
    ("peak_u", ("u1", "u2"), ("V", "V")),
    ("peak_u_applied", ("u1", "u2"), ("V", "V")),
)


@dataclass(frozen=True)
class Comparison:
    case: str
    metric: str
    unit: str
    at_dt: float | None
    at_half: float | None
    relative: float | None
    passed: bool


def _components(value, n: int) -> list:
    if isinstance(value, (list, tuple)):
        return list(value)
    return [value] * n if n == 1 else [None] * n


def compare(case: str, coarse: dict, fine: dict) -> list[Comparison]:
    """One row per metric component: ``coarse`` at dt, ``fine`` at dt / 2."""
    rows = []
    for name, parts, units in COMPARED:
        a, b = _components(coarse.get(name), len(parts)), _components(fine.get(name), len(parts))
        for part, unit, x, y in zip(parts, units, a, b):
            label = f"{name}[{part}]" if part else name
            if x is None or y is None:
                rows.append(Comparison(case, label, unit, x, y, None, x is None and y is None))
                continue
            diff = abs(y - x)
            rel = diff / abs(y) if y != 0 else (0.0 if diff == 0 else float("inf"))
            passed = diff <= CONVERGENCE_TOL * abs(y) or diff <= CONVERGENCE_FLOOR[unit]
            rows.append(Comparison(case, label, unit, x, y, rel, passed))
    return rows
