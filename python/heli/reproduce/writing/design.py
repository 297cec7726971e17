"""The design space in REPORT.md: the verdict table's column, the section with
the counts per claim and the option values that move each verdict, and the
figure of the proposed / comparison tracking ratio over the controller
network's range x width plane. Every number is read from the design runs."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ...io.atomic import save_figure
from ...io.paths import inside
from ..judging.claims import CLAIMS
from ..judging.design import CONTROL_CLAIMS, FIXED_CLAIMS, ClaimSpace
from ..judging.inert import flags
from ..judging.outcome import Outcome
from ..judging.rules import FAILS, HOLDS, MARGIN, PARTLY
from ..planning.cases import SECTION_IV_MAP
from ..planning.design import DESIGN_SEED, FACTORS, POOL, point_of
from ..planning.plan import DESIGN_AFTER_TF
from .tables import markdown_table

__all__ = ["design_column", "design_section", "draw_design_figure", "FIGURE"]

#: The design figure's file name (png, svg).
FIGURE = "design_ratio"


def _counts(s: ClaimSpace) -> str:
    c = s.counts
    return (f"holds in {c[HOLDS]}, in part in {c[PARTLY]}, does not hold in {c[FAILS]} "
            f"of {s.n} designs")


def _moves(s: ClaimSpace) -> str:
    return ", ".join(f"{f.option} = {f.show(lv)} ({v})" for f, lv, v in s.moves)


def design_column(o: Outcome, claim: str) -> str:
    """The verdict table's design-space cell of one claim."""
    s = o.design_space.get(claim)
    if s is None:
        return "not run"
    if s.flipped:
        options = list(dict.fromkeys(f.option for f, *_ in s.moves))
        head = f"**depends on {', '.join(options) if options else 'combinations of options'}**: "
    else:
        head = "the same in every design: "
    main = o.findings["main"][claim].verdict
    tail = f" (default at Tf + {DESIGN_AFTER_TF:g} s: {s.default})" if s.default != main else ""
    return head + _counts(s) + tail


def _levels_table(o: Outcome) -> list[str]:
    spaces = list(o.design_space.values())
    heads = ("option = value", *(s.claim for s in spaces))
    rows = []
    for f in FACTORS:
        for level in f.levels:
            if level == f.default:
                continue
            cells = []
            for s in spaces:
                hit = next(((k, n) for g, lv, k, n in s.by_level if g is f and lv == level), None)
                cells.append("-" if hit is None else f"{hit[0]} of {hit[1]}")
            rows.append((f"{f.option} = {f.show(level)}", *cells))
    return markdown_table(heads, rows)


def _inert(o: Outcome) -> list[str]:
    lines = []
    for s in o.design_space.values():
        claim = next(c for c in CLAIMS if c.id == s.claim)
        entries = [o.store.entry(v.name, c) for v in o.design_variants if v.name in s.verdicts
                   for c in claim.needs(SECTION_IV_MAP)]
        text = flags(list({e.run_id: e for e in entries}.values()), claim.networks)
        if text:
            lines.append(f"- {s.claim}: {text}")
    return lines


def design_section(o: Outcome) -> list[str]:
    """REPORT.md's "Design space" section, as lines."""
    if not o.design_space:
        return ["(not run)"]
    vs = o.design_variants
    n = {s.claim: s.n for s in o.design_space.values()}
    n_obs = next((k for c, k in n.items() if c not in CONTROL_CLAIMS + FIXED_CLAIMS), 0)
    factors = [(f.name, f"`{f.option}`", ", ".join(("**" + f.show(v) + "**") if v == f.default
                                                   else f.show(v) for v in f.levels)) for f in FACTORS]
    rows = [(s.claim, s.n, s.counts[HOLDS], s.counts[PARTLY], s.counts[FAILS], s.default,
             s.flipped, _moves(s) or "none") for s in o.design_space.values()]
    lines = [
        f"{len(vs)} design points over the options the paper does not state (default in bold; "
        "controller range scales the default half ranges of the network's inputs):", "",
        *markdown_table(("option", "key", "values"), factors), "",
        "The design: the default; the controller network's range x width plane with every other "
        "option at its default; each value of the other options one at a time; then seeded draws "
        f"(seed {DESIGN_SEED}): a plane point, in a shuffled cycle, with the next of {POOL} "
        "combinations of the other options, each value of each option as often as the others. "
        f"Every point runs Case B's two controllers ({', '.join(CONTROL_CLAIMS)}: "
        f"{n.get(CONTROL_CLAIMS[0], 0)} points); the default, the plane and every value alone also "
        f"run Case C's uncompensated run ({', '.join(FIXED_CLAIMS)}: "
        f"{n.get(FIXED_CLAIMS[0], 0)} points); the default and the other options one at a time "
        f"also run Cases 1-3 (the observer claims: {n_obs} points). Horizon: Tf + "
        f"{DESIGN_AFTER_TF:g} s (the 1 s transient and as long again after it); the default point "
        "is the reference. A verdict that differs between points depends on an option the paper "
        "leaves open: that is a property of the reading, **not a finding about the paper**.", "",
        "An option value *moves* a claim when the point with that value alone (every other option "
        "at its default) gives another verdict than the default point; a claim whose verdict "
        "differs only at points that change several options depends on combinations of options.", "",
        *markdown_table(("claim", "designs", "holds", "in part", "does not hold", "default point",
                         "differ from the default", "values that move it alone (their verdict)"),
                        rows), "",
        "Points that differ from the default point's verdict, per option value:", "",
        *_levels_table(o), ""]
    inert = _inert(o)
    if inert:
        lines += ["Inert networks in the design runs (share below 1 % on both channels):", "",
                  *inert, ""]
    lines += [f"`{FIGURE}.png`: the proposed / comparison tracking RMS after Tf over the "
              f"controller network's range x width plane, the other options at their defaults.", ""]
    return lines


def _plane(o: Outcome) -> tuple[list, list, np.ndarray]:
    """Ranges, widths and the ratio [channel, range, width] of the plane's
    points (the other options at their defaults; NaN: a run diverged)."""
    others = tuple(f.default for f in FACTORS[2:])
    plane = {point_of(v)[:2]: v for v in o.design_variants if point_of(v)[2:] == others}
    ranges, widths = sorted({r for r, _ in plane}), sorted({w for _, w in plane})
    ratio = np.full((2, len(ranges), len(widths)), np.nan)
    for (r, w), v in plane.items():
        prop, comp = (o.store.entry(v.name, c).metrics.get("tracking_rms_post") for c in SECTION_IV_MAP.b_pair)
        if prop and comp:
            ratio[:, ranges.index(r), widths.index(w)] = [prop[j] / comp[j] for j in range(2)]
    return ranges, widths, ratio


def draw_design_figure(o: Outcome, out_dir: str | os.PathLike) -> list[Path]:
    """``design_ratio.png`` / ``.svg``: the ratio per channel, the default boxed."""
    # matplotlib loads only when a figure is drawn (figures.py).
    from matplotlib.colors import TwoSlopeNorm
    from matplotlib.figure import Figure
    from matplotlib.patches import Rectangle

    ranges, widths, ratio = _plane(o)
    fig = Figure(figsize=(11.0, 4.6), dpi=100)
    axes = fig.subplots(1, 2)
    finite = ratio[np.isfinite(ratio)]
    lo, hi = (min(finite.min(), 0.9), max(finite.max(), 1.1)) if finite.size else (0.9, 1.1)
    norm = TwoSlopeNorm(vcenter=1.0, vmin=min(lo, 0.999), vmax=max(hi, 1.001))
    d = (ranges.index(FACTORS[0].default), widths.index(FACTORS[1].default))
    for j, (ax, name) in enumerate(zip(axes, ("pitch (theta)", "yaw (psi)"))):
        im = ax.imshow(ratio[j], cmap="RdBu_r", norm=norm, origin="lower", aspect="auto")
        for a in range(len(ranges)):
            for b in range(len(widths)):
                v = ratio[j, a, b]
                ax.text(b, a, "diverged" if np.isnan(v) else f"{v:.3f}", ha="center", va="center",
                        fontsize=9, weight="bold" if (a, b) == d else "normal")
        ax.add_patch(Rectangle((d[1] - 0.5, d[0] - 0.5), 1, 1, fill=False, lw=2.5, ec="k"))
        ax.set_xticks(range(len(widths)), [f"{w:g}" for w in widths])
        ax.set_yticks(range(len(ranges)), [f"{r:g} x" for r in ranges])
        ax.set_xlabel("controller network width (rbf.controller.width)")
        ax.set_ylabel("controller half ranges x default")
        ax.set_title(f"{name}", fontsize=10)
        fig.colorbar(im, ax=ax, label="proposed / comparison tracking RMS after Tf")
    fig.suptitle("Design space: proposed / comparison tracking RMS after Tf (Case B), other options "
                 f"at their defaults; boxed: the default. Simulation, Tf + {DESIGN_AFTER_TF:g} s.",
                 fontsize=10)
    fig.text(0.5, 0.01, f"Below {1 - MARGIN:g}: the proposed controller is better by the audit's "
             f"{MARGIN:.0%} margin; above 1: the comparison controller tracks better.",
             ha="center", fontsize=8)
    fig.subplots_adjust(left=0.09, right=0.97, top=0.86, bottom=0.16, wspace=0.35)
    paths = [inside(out_dir, f"{FIGURE}.png"), inside(out_dir, f"{FIGURE}.svg")]
    save_figure(fig, paths[0], dpi=100)
    save_figure(fig, paths[1], dpi=100, metadata={"Date": None})
    return paths
