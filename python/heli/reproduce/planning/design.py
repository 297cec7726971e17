"""The design space of what the paper does not state (docs/reproduce.md,
"Design space"): the centres and width of the controller network (51), the
width of the observer network (26) (both RBF networks of (16)), the sign of
c2 z2 in (53), (66), the form of alpha1' (45) and the bracket of the fault
law (33).

Each design point is a :class:`~.plan.Variant` of kind "design", planned,
shared and run like every other run set; :mod:`..judging.design` applies the
claims to each point and counts them over the design."""

from __future__ import annotations

import random
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from ...config import Scenario
from ...config.presets import preset
from .cases import SECTION_IV, SECTION_IV_MAP
from .plan import Variant

__all__ = ["Factor", "FACTORS", "DESIGN_SEED", "POOL", "SIZE", "Point", "points", "singles",
           "observer_tier", "describe", "design_variants", "point_of", "fixed", "used_overrides"]

#: The seed of the design (the draw of the other options, below).
DESIGN_SEED = 20240611
#: The Section IV presets share Case B's networks (a test checks it).
_BASE = preset("case_b_proposed")
_CTRL, _OBS = _BASE.rbf.controller, _BASE.rbf.observer


@dataclass(frozen=True)
class Factor:
    """One unstated option: the scenario key it sets, its levels (the default among them)."""

    name: str
    option: str
    levels: tuple[Any, ...]
    default: Any
    to_overrides: Callable[[Any], dict[str, Any]]
    unit: str = ""

    def show(self, level: Any) -> str:
        return f"{level:g}{self.unit}" if isinstance(level, float) else str(level)


def _key(option: str) -> Callable[[Any], dict[str, Any]]:
    return lambda level: {option: level}


FACTORS = (
    # Scale on the default half ranges of the controller's 8 inputs (51).
    Factor("controller range", "rbf.controller.half_range", (0.5, 1.0, 2.0), 1.0,
           lambda k: {"rbf.controller.half_range": tuple(k * h for h in _CTRL.half_range)}, " x"),
    Factor("controller width", "rbf.controller.width",
           tuple(f * _CTRL.width for f in (0.5, 1.0, 2.0, 4.0)), _CTRL.width,
           _key("rbf.controller.width")),
    Factor("observer width", "rbf.observer.width", tuple(f * _OBS.width for f in (0.5, 1.0, 2.0)),
           _OBS.width, _key("rbf.observer.width")),
    Factor("c2 sign", "controller.c2_sign", ("lyapunov", "printed"), _BASE.controller.c2_sign,
           _key("controller.c2_sign")),
    Factor("alpha1' form", "controller.z1_dot", ("consistent", "printed"), _BASE.controller.z1_dot,
           _key("controller.z1_dot")),
    Factor("(33) bracket", "observer.h_law", ("corrected", "printed"), _BASE.observer.h_law,
           _key("observer.h_law")),
)
#: --quick: a coarser plane of the controller network.
_QUICK_LEVELS = {"controller width": (_CTRL.width, 4.0 * _CTRL.width)}
#: The design's size (--quick: a coarser one): the plane at the other defaults,
#: each other option's values one at a time, then seeded draws up to this.
SIZE, QUICK_SIZE = 48, 12
#: The pool of combinations of the other options the draws take in turn; each
#: differs from the default in two options or more, so no draw repeats a
#: one-at-a-time point.
POOL = 9

Point = tuple  # one level per factor, in FACTORS order


def _levels(f: Factor, quick: bool) -> tuple:
    return _QUICK_LEVELS.get(f.name, f.levels) if quick else f.levels


def _pool(size: int, rng: random.Random) -> list[tuple]:
    """``size`` distinct combinations of the other options, each at least two
    away from the default, each level of each option as often as the others
    (columns shuffled independently)."""
    others = FACTORS[2:]
    default = tuple(f.default for f in others)
    while True:
        cols = []
        for f in others:
            col = [f.levels[i % len(f.levels)] for i in range(size)]
            rng.shuffle(col)
            cols.append(col)
        pool = list(zip(*cols))
        if len(set(pool)) == size and all(sum(a != b for a, b in zip(c, default)) >= 2 for c in pool):
            return pool


def singles(quick: bool = False) -> list[Point]:
    """Every non-default value of every option with the rest at the default
    (the controller network's are on the plane)."""
    default = tuple(f.default for f in FACTORS)
    return [default[:i] + (v,) + default[i + 1:] for i, f in enumerate(FACTORS)
            for v in _levels(f, quick) if v != f.default]


def points(quick: bool = False) -> list[Point]:
    """The design: the default; the controller network's range x width plane
    at the other defaults; the other options one at a time; then seeded draws
    (a plane point in a shuffled cycle with the next combination of the pool)
    up to SIZE. The comparison controller does not read the controller
    network, so it runs once per combination of the other options."""
    rng = random.Random(DESIGN_SEED)
    plane = [(r, w) for r in _levels(FACTORS[0], quick) for w in _levels(FACTORS[1], quick)]
    pool = _pool(POOL, rng)
    order = plane[:]
    rng.shuffle(order)
    size = QUICK_SIZE if quick else SIZE
    out = fixed(quick)
    draws = [order[j % len(order)] + pool[j % len(pool)] for j in range(size)]
    return out + [p for p in draws if p not in out][:size - len(out)]


def fixed(quick: bool = False) -> list[Point]:
    """The default, the plane at the other defaults and every value alone."""
    default = tuple(f.default for f in FACTORS)
    plane = [(r, w) for r in _levels(FACTORS[0], quick) for w in _levels(FACTORS[1], quick)]
    return list(dict.fromkeys([default] + [p + default[2:] for p in plane] + singles(quick)))


def observer_tier(pts: list[Point], quick: bool = False) -> list[Point]:
    """The points the observer claims are judged on: the default and the
    other options one at a time (--quick: the c2 sign only)."""
    tier = [p for p in singles(quick) if p[:2] == pts[0][:2]]
    if quick:
        tier = [p for p in tier if p[3] != FACTORS[3].default]
    return [pts[0]] + tier


def describe(point: Point) -> str:
    """The point's options that differ from the default ("default" if none)."""
    parts = [f"{f.name} {f.show(v)}" for f, v in zip(FACTORS, point) if v != f.default]
    return ", ".join(parts) or "default"


def _cases(point: Point, fix: set[Point], tier: set[Point]) -> tuple[str, ...]:
    """Which cases a point runs (each claim is judged on the points that ran
    the cases it reads; the rest are left out to keep the command within its
    time): Case B's pair on every point (Claims 7, 8); Case C's pair on the
    fixed points (Claim 9); every case of the claims, Cases 1-3 too (the
    observer claims, five more runs a point), on the observer tier."""
    m = SECTION_IV_MAP
    wanted = {*m.b_pair, *(m.c_pair if point in fix else ()), *(m.every() if point in tier else ())}
    return tuple(c for c in SECTION_IV if c in wanted)


#: Override prefixes a controller kind never reads: the comparison controller
#: (65)-(67) has no controller network W3^T S3 (51) (it uses the observer's
#: DeltaA_hat of (26)); without fault compensation the law (33) is not run.
_UNUSED = {"comparison": ("rbf.controller.",), "no_fault_compensation": ("observer.h_law",)}


def used_overrides(scenario: Scenario, overrides: dict[str, Any]) -> dict[str, Any]:
    """``overrides`` less the keys ``scenario``'s controller does not read, so
    that such runs are shared between design points."""
    unused = _UNUSED.get(scenario.controller.kind, ())
    return {k: v for k, v in overrides.items() if not k.startswith(unused)}


def design_variants(quick: bool = False) -> list[Variant]:
    """One run set per design point (``design_00`` is the default)."""
    pts = points(quick)
    tier, fix = set(observer_tier(pts, quick)), set(fixed(quick))
    out = []
    for k, p in enumerate(pts):
        overrides: dict[str, Any] = {}
        for f, level in zip(FACTORS, p):
            if level != f.default:
                overrides.update(f.to_overrides(level))
        out.append(Variant(f"design_{k:02d}", describe(p), overrides, "design", "design",
                           cases=_cases(p, fix, tier), adapt=used_overrides))
    return out


def point_of(variant: Variant) -> Point:
    """The factor levels of a design variant (from its overrides)."""
    o = variant.overrides
    out = []
    for f in FACTORS:
        level = next((lv for lv in f.levels if lv != f.default
                      and all(o.get(k) == v for k, v in f.to_overrides(lv).items())), f.default)
        out.append(level)
    return tuple(out)
