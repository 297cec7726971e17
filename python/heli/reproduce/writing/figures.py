"""Figures to hold beside the paper's Figs. 3-7 (Section IV) and simulations
of the settings of Figs. 9-13 (Section V), PNG and SVG.

Each figure has a left column with the whole run and a right column zoomed on
the fault instant, where the paper's figures show the transient. The spec of
each figure (:data:`FIGURES`) names its run set and cases, so
:func:`draw` needs only the results and can redraw a figure from run.toml."""

from __future__ import annotations

import os
import textwrap
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..._core import SETTLE_BAND
from ...io.atomic import save_figure
from ...io.paths import inside
from ...run.plotting import FAULT_STYLE, TIME_LABEL
from ...run.result import Result
from ..judging.finding import case_label
from ..judging.rules import ACCURATE_FRACTION, RAIL_V

__all__ = ["FigureSpec", "FIGURES", "draw", "pixel_size", "DPI", "WIDTH_IN", "ZOOM"]

DPI = 100
WIDTH_IN = 13.0
ROW_IN = 2.3
#: Space above the axes (title, banner, legend) and below (caption), inches.
HEAD_IN = 1.35
FOOT_IN = 0.62
#: Margins and gaps between the axes, inches (room for tick and axis labels).
LEFT_IN, RIGHT_IN, COL_GAP_IN, ROW_GAP_IN = 0.9, 0.2, 0.95, 0.42
#: Lower limit of the log axes of |e| (rad): the errors start at exactly 0.
LOG_FLOOR = 1e-7
#: The zoom windows, seconds before and after Tf (observer / controller figures).
ZOOM = (0.1, 1.5)
ZOOM_CONTROL = (0.05, 0.8)
#: Points per line in the whole-run column (min/max envelope: peaks survive).
_BUCKETS = 900

_SIM_IV = "Simulation, Section IV settings."
_SIM_V = ("SIMULATION of the Section V experiment settings (plant: Quanser's identified Aero 2; "
          "no wind): NOT hardware data.")
_SIM_V_WIND = ("SIMULATION of the Section V experiment settings with the fan's gusts of docs/wind.md "
               "(plant: Quanser's identified Aero 2): NOT hardware data.")


@dataclass(frozen=True)
class FigureSpec:
    name: str
    paper: str          # "Fig. 3"
    title: str
    run_set: str
    cases: tuple[str, ...]
    kind: str           # "observer", "tracking_b", "tracking_c", "variants", "signals"
    banner: str = _SIM_IV
    #: for kinds "variants" and "signals": the run sets compared on cases[0]
    sets: tuple[str, ...] = ()
    #: their legend labels, where not the default of _SET_LABELS
    labels: tuple[tuple[str, str], ...] = ()

    @property
    def rows(self) -> int:
        return {"observer": 3, "tracking_b": 6, "tracking_c": 4, "variants": 6, "signals": 5}[self.kind]

    @property
    def zoom(self) -> tuple[float, float]:
        """Seconds before and after Tf in the zoomed column: the observer and
        lambda_hat settle within about 1.5 s, the controllers' transient in 0.8 s."""
        return ZOOM if self.kind == "observer" else ZOOM_CONTROL


#: Every figure ``heli reproduce`` draws, by file name: what it shows and of which runs.
FIGURES: dict[str, FigureSpec] = {f.name: f for f in (
    FigureSpec("fig3_case1", "Fig. 3", "Case 1: observer accuracy, r1 = 0.8, r2 varied", "main",
               ("case_1_1", "case_1_2", "case_1_3"), "observer"),
    FigureSpec("fig4_case2", "Fig. 4", "Case 2: observer accuracy, r2 = 0.01, r1 varied", "main",
               ("case_2_1", "case_2_2", "case_2_3"), "observer"),
    FigureSpec("fig5_case3", "Fig. 5", "Case 3: observer accuracy, two fault instants",
               "main", ("case_3_1", "case_3_2"), "observer"),
    FigureSpec("fig6_case_b", "Fig. 6", "Case B: proposed vs comparison controller", "main",
               ("case_b_proposed", "case_b_comparison"), "tracking_b"),
    FigureSpec("fig7_case_c", "Fig. 7", "Case C: proposed controller with / without fault "
               "compensation", "main", ("case_c_proposed", "case_c_no_compensation"), "tracking_c"),
    FigureSpec("fig9_case4_sim", "Fig. 9", "Case 4 settings: r1 = 0.15, r2 varied", "section_v",
               ("case_4_1", "case_4_2", "case_4_3"), "observer", _SIM_V),
    FigureSpec("fig10_case5_sim", "Fig. 10", "Case 5 settings: r1 varied (r2 as printed)",
               "section_v", ("case_5_1", "case_5_2", "case_5_3"), "observer", _SIM_V),
    FigureSpec("fig11_case6_sim", "Fig. 11", "Case 6 settings: two fault instants",
               "section_v", ("case_6_1", "case_6_2"), "observer", _SIM_V),
    FigureSpec("fig12_exp_b_sim", "Fig. 12", "Experiment B settings: proposed vs comparison",
               "section_v", ("exp_b_proposed", "exp_b_comparison"), "tracking_b", _SIM_V),
    FigureSpec("fig13_exp_c_sim", "Fig. 13", "Experiment C settings: with / without fault "
               "compensation", "section_v", ("exp_c_proposed", "exp_c_no_compensation"),
               "tracking_c", _SIM_V),
    FigureSpec("fig6_baselines", "Fig. 6", "Case B settings: proposed vs the LQR and PID baselines",
               "baselines", ("case_b_proposed", "case_b_lqr", "case_b_pid"), "tracking_b"),
    FigureSpec("fig12_baselines_sim", "Fig. 12", "Experiment settings, sampled at 500 Hz: proposed "
               "vs the LQR and PID baselines", "baselines_v", ("exp_b_proposed", "exp_b_lqr", "exp_b_pid"),
               "tracking_b", _SIM_V),
    FigureSpec("fig12_exp_b_wind_sim", "Fig. 12", "Experiment B settings under the fan's wind: "
               "proposed vs comparison", "section_v_wind", ("exp_b_proposed_wind", "exp_b_comparison_wind"),
               "tracking_b", _SIM_V_WIND),
    FigureSpec("hw_case_b_proposed", "Fig. 6", "Case B, proposed controller: hardware-faithful "
               "variants", "main", ("case_b_proposed",), "variants",
               sets=("main", "sat24", "sampled_1000", "sampled_500")),
    FigureSpec("signals_case_b", "Fig. 6", "Case B, proposed controller: oracle against "
               "measured signals", "main", ("case_b_proposed",), "signals",
               sets=("main", "measured", "measured_sat24"),
               labels=(("main", "oracle signals (the paper's)"),)),
)}

_SET_LABELS = {"main": "continuous, unsaturated", "sat24": "+-24 V saturation",
               "sampled_1000": "sampled 1000 Hz", "sampled_500": "sampled 500 Hz",
               "measured": "measured signals", "measured_sat24": "measured, +-24 V"}


def pixel_size(spec: FigureSpec) -> tuple[int, int]:
    """(width, height) in pixels of the PNG of ``spec``."""
    return round(WIDTH_IN * DPI), round((HEAD_IN + FOOT_IN + ROW_IN * spec.rows) * DPI)


def _envelope(t: np.ndarray, y: np.ndarray, buckets: int = _BUCKETS):
    """At most 2 * buckets points keeping each bucket's min and max, in order."""
    n = len(t)
    if n <= 2 * buckets:
        return t, y
    edges = np.linspace(0, n, buckets + 1).astype(int)
    idx: list[int] = []
    for a, b in zip(edges[:-1], edges[1:]):
        seg = y[a:b]
        i, j = a + int(np.argmin(seg)), a + int(np.argmax(seg))
        idx.extend(sorted((i, j)))
    keep = np.asarray(idx)
    return t[keep], y[keep]


def _setting_label(result: Result, case: str) -> str:
    s = result.scenario
    head = f"{case_label(case)}"
    if case.startswith(("case_b", "case_c", "exp_")):
        return head + ("" if not result.diverged else " (diverged)")
    o = s.observer
    return f"{head}: r1 = {o.r1:g}, r2 = {o.r2:g}, Tf = {s.fault.Tf:g} s" + \
        (" (diverged)" if result.diverged else "")


#: Successive lines: a wide solid one under narrower dashed ones, so equal
#: results (Case B's two controllers nearly coincide) stay visible.
_STYLES = ({"lw": 3.2, "ls": "-", "alpha": 0.45}, {"lw": 1.2, "ls": "--"},
           {"lw": 1.2, "ls": "-."}, {"lw": 1.4, "ls": ":"})

Line = tuple[str, Result]
Signal = Callable[[Result], np.ndarray]


def _panel_pair(axes, lines: list[Line], signal: Signal, ylabel: str, relative: bool,
                zoom_window: tuple[float, float],
                log_whole: bool = False, symlog: bool = False, reference: Signal | None = None,
                band: float | None = None, accurate: float | None = None) -> None:
    """One quantity: whole run (left) and zoom on Tf (right)."""
    whole, zoom = axes
    for k, (label, r) in enumerate(lines):
        style = {"color": f"C{k}", **_STYLES[k % len(_STYLES)]}
        t, y, tf = r.t, signal(r), r.scenario.fault.Tf
        yw = np.abs(y) if log_whole else y
        tw, yw = _envelope(t, yw)
        whole.plot(tw, yw, label=label, **style)
        m = (t >= tf - zoom_window[0]) & (t <= tf + zoom_window[1])
        tz = t[m] - tf if relative else t[m]
        zoom.plot(tz, y[m], label=label, **style)
        if reference is not None and k == 0:
            ref = reference(r)
            tr, yr = _envelope(t, ref)
            whole.plot(tr, yr, "k:", lw=1.0, label="desired", zorder=5)
            zoom.plot(tz, ref[m], "k:", lw=1.0, label="desired", zorder=5)
    tfs = sorted({r.scenario.fault.Tf for _, r in lines})
    for tf in tfs:
        whole.axvline(tf, **FAULT_STYLE)
    zoom.axvline(0.0 if relative else tfs[0], **FAULT_STYLE,
                 label=r"fault instant $T_f$" if len(tfs) == 1 else "fault instant")
    if band is not None:
        for ax in (whole, zoom):
            ax.axhspan(band * (1 - SETTLE_BAND), band * (1 + SETTLE_BAND), color="0.85", zorder=0)
    if log_whole:
        whole.set_yscale("log")
        whole.set_ylim(bottom=LOG_FLOOR)
        name, unit = ylabel.rsplit(" (", 1)
        symbol = name.split(" =")[0].strip("$")  # "$e_1 = ...$" -> e_1
        whole.set_ylabel(f"$|{symbol}|$ ({unit.rstrip(')')}, log axis)")
        if accurate is not None:
            whole.axhline(accurate, color="k", lw=0.7, alpha=0.7)
            whole.annotate("accurate band", (1.0, accurate), xycoords=("axes fraction", "data"),
                           xytext=(-4, 3), textcoords="offset points", ha="right", fontsize=7)
    else:
        whole.set_ylabel(ylabel)
    zoom.set_ylabel(ylabel)
    if symlog:
        for ax in (whole, zoom):
            ax.set_yscale("symlog", linthresh=RAIL_V)
            ax.axhline(RAIL_V, color="0.5", lw=0.6, ls="--")
            ax.axhline(-RAIL_V, color="0.5", lw=0.6, ls="--")
    for ax in (whole, zoom):
        ax.grid(True, lw=0.3, alpha=0.6)
    zoom.set_xlim(-zoom_window[0] if relative else tfs[0] - zoom_window[0],
                  zoom_window[1] if relative else tfs[0] + zoom_window[1])


def _err(j: int) -> Signal:
    return lambda r: r.observer_error[:, j]


def _trk(j: int) -> Signal:
    return lambda r: r.tracking_error[:, j]


def _x(j: int) -> Signal:
    return lambda r: r.x[:, j]


def _xd(j: int) -> Signal:
    return lambda r: r.x_d[:, j]


def _u(j: int) -> Signal:
    return lambda r: r.u[:, j]


def _u_applied(j: int) -> Signal:
    return lambda r: r.u_applied[:, j]


def _lam(r: Result) -> np.ndarray:
    return r.lambda_hat


def _rows(spec: FigureSpec, lines: list[Line]) -> list[tuple]:
    """(signal, ylabel, options) per row."""
    if spec.kind == "observer":
        lam = lines[0][1].scenario.fault.lam[0]
        amp = lines[0][1].scenario.reference.amplitude
        return [(_err(0), r"$e_1 = \theta - \hat\theta$ (rad)",
                 {"log_whole": True, "accurate": ACCURATE_FRACTION * amp[0]}),
                (_err(1), r"$e_2 = \psi - \hat\psi$ (rad)",
                 {"log_whole": True, "accurate": ACCURATE_FRACTION * amp[1]}),
                (_lam, r"$\hat\lambda$ (-)", {"band": lam})]
    u_rows = [(_u(0), r"$u_1$, pitch command (V)", {"symlog": True}),
              (_u(1), r"$u_2$, yaw command (V)", {"symlog": True})]
    tracking = [(_x(0), r"pitch $\theta$ (rad)", {"reference": _xd(0)}),
                (_x(1), r"yaw $\psi$ (rad)", {"reference": _xd(1)})]
    errors: list[tuple] = [(_trk(0), r"$z_{11} = \theta - \theta_d$ (rad)", {}),
              (_trk(1), r"$z_{12} = \psi - \psi_d$ (rad)", {})]
    if spec.kind == "tracking_b":
        return tracking + errors + u_rows
    if spec.kind == "tracking_c":
        return tracking + u_rows
    applied = [(_u_applied(0), r"$u_1$ applied, $O(\mathrm{sat}(u_1))$ (V)", {"symlog": True}),
               (_u_applied(1), r"$u_2$ applied, $O(\mathrm{sat}(u_2))$ (V)", {"symlog": True})]
    if spec.kind == "signals":
        lam = lines[0][1].scenario.fault.lam[0]
        return [(_lam, r"$\hat\lambda$ (-)", {"band": lam})] + errors + u_rows
    return errors + u_rows + applied  # variants


def _caption(spec: FigureSpec) -> str:
    parts = [f"Left: the whole run; right: zoom from Tf - {spec.zoom[0]:g} s to Tf + {spec.zoom[1]:g} s. "
             "Grey dash-dot-dot line: the fault instant Tf."]
    if spec.kind == "observer":
        parts.append(f"Left e1, e2 panels: |e| on a log axis clipped below {LOG_FLOOR:g} rad "
                     f"(right: signed, linear); thin black line: the accurate band. "
                     f"Grey band: lambda +- 2 % (the settle band). 'Accurate' in the audit: "
                     f"within {ACCURATE_FRACTION:.0%} of the reference amplitude.")
    else:
        parts.append(f"Voltages on a symlog axis: linear within +-{RAIL_V:g} V (dashed grey: the "
                     f"Aero 2 range), logarithmic beyond, so the spikes at start-up and at Tf fit.")
    if spec.kind == "variants":
        parts.append("Rows 3-4: the command; rows 5-6: what reaches the plant, O(sat(u)).")
    if spec.kind == "signals":
        parts.append("Oracle: the paper's signals (true errors, true dead-zone output). Measured: "
                     "y_f and the command only, fault law replaced by the regressor estimator "
                     "(docs/measured-signals.md).")
    return " ".join(parts)


def draw(spec: FigureSpec, results: dict[str, Result], out_dir: str | os.PathLike) -> list[Path]:
    """Write ``<name>.png`` and ``<name>.svg``; ``results`` maps each case (or,
    for kind "variants", each run set) to its result."""
    # The object-oriented API only (no pyplot state): safe to call from one
    # drawing thread while the simulations run in others. Imported here, so
    # that matplotlib loads only when a figure is drawn.
    from matplotlib.figure import Figure

    if spec.kind in ("variants", "signals"):
        labels = {**_SET_LABELS, **dict(spec.labels)}
        lines = [(labels.get(s, s), results[s]) for s in spec.sets if s in results]
    else:
        lines = [(_setting_label(results[c], c), results[c]) for c in spec.cases]
    relative = len({r.scenario.fault.Tf for _, r in lines}) > 1
    rows = _rows(spec, lines)
    w, h = pixel_size(spec)
    width, height = w / DPI, h / DPI
    fig = Figure(figsize=(width, height), dpi=DPI)
    # Fixed margins in inches (no layout engine: cheaper, and a fixed size).
    axes_h = ROW_IN - ROW_GAP_IN
    axes_w = (width - LEFT_IN - RIGHT_IN - COL_GAP_IN) / 2
    fig.subplots_adjust(left=LEFT_IN / width, right=1 - RIGHT_IN / width,
                        top=1 - HEAD_IN / height, bottom=(FOOT_IN + ROW_GAP_IN) / height,
                        wspace=COL_GAP_IN / axes_w, hspace=ROW_GAP_IN / axes_h)
    axes = fig.subplots(len(rows), 2, gridspec_kw={"width_ratios": (1.6, 1.0)}, squeeze=False)
    for k, (signal, ylabel, options) in enumerate(rows):
        _panel_pair(axes[k], lines, signal, ylabel, relative, spec.zoom, **options)
    axes[-1, 0].set_xlabel(TIME_LABEL)
    axes[-1, 1].set_xlabel(r"time after the fault $t - T_f$ (s)" if relative else TIME_LABEL)
    axes[0, 0].set_title("whole run", fontsize=10)
    axes[0, 1].set_title("zoom on the fault instant", fontsize=10)
    heading = f"Beyond {spec.paper}" if spec.kind in ("variants", "signals") else f"{spec.paper} counterpart"
    fig.text(0.5, 1 - 0.1 / height, f"{heading} - {spec.title}", ha="center",
             va="top", fontsize=12, weight="bold")
    fig.text(0.5, 1 - 0.4 / height, spec.banner, ha="center", va="top", fontsize=10,
             color="black" if spec.banner == _SIM_IV else "darkred",
             weight="normal" if spec.banner == _SIM_IV else "bold")
    handles, labels = axes[0, 1].get_legend_handles_labels()
    fig.legend(handles, labels, loc="upper center", bbox_to_anchor=(0.5, 1 - 0.62 / height),
               ncol=min(len(labels), 5), fontsize=9, frameon=False)
    fig.text(0.5, 0.06 / height, "\n".join(textwrap.wrap(_caption(spec), 200)), ha="center",
             va="bottom", fontsize=8)
    paths = [inside(out_dir, f"{spec.name}.png"), inside(out_dir, f"{spec.name}.svg")]
    save_figure(fig, paths[0], dpi=DPI)
    save_figure(fig, paths[1], dpi=DPI, metadata={"Date": None})
    return paths
