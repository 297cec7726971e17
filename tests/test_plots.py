"""Figures by matplotlib's convention: ``Result.plot`` and the sweep plots
draw on given Axes or a new Figure and return it, never switch the backend
(only the command line selects Agg), label every axis with its unit, and
draw distinct lines in distinct styles."""

from __future__ import annotations

import os
import re
import subprocess
import sys

import matplotlib
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import pytest
from matplotlib.axes import Axes
from matplotlib.figure import Figure

import heli
from heli.run.plotting import DEFAULT_SIGNALS, FAULT_STYLE, PANELS
from heli.sweep import heatmap, histogram, plot_sweep

#: One pytest-xdist worker (pyproject.toml: -n auto --dist loadgroup) takes
#: every test of this file, so that its module-scoped runs are made once.
pytestmark = pytest.mark.xdist_group("test_plots")

#: A label ending in its unit: "(rad)", "(V)", "(s)", "(rad/s)", "(-)", "(count)".
UNIT = re.compile(r"\((rad|rad/s|V|s|-|count)\)$")
SHORT = {"fault.Tf": 0.2, "simulation.t_end": 0.4}


def dashes(line) -> str:
    """A line's dash pattern (get_linestyle says "--" for every custom one)."""
    offset, pattern = line._unscaled_dash_pattern
    return f"{offset}:{pattern}"


@pytest.fixture(scope="module")
def result() -> heli.Result:
    return heli.simulate(heli.preset("case_b_proposed").with_(SHORT))


@pytest.fixture(scope="module")
def frame() -> pd.DataFrame:
    """A stand-in for sweep results: a 2 x 3 grid, one run without a value."""
    r1, lam = np.meshgrid([0.08, 0.8], [0.5, 0.6, 0.7])
    rms = r1.ravel() * lam.ravel()
    rms[0] = np.nan
    return pd.DataFrame({"observer.r1": r1.ravel(), "fault.lam": lam.ravel(),
                         "tracking_rms_post_0": rms, "lambda_settle_time": rms * 10,
                         "status": ["ok"] * 6})


@pytest.fixture(autouse=True)
def close_figures():
    yield
    plt.close("all")


def test_drawing_never_switches_the_backend() -> None:
    """In a fresh process whose backend is SVG (MPLBACKEND, as a notebook
    sets its own), importing heli and drawing every kind of figure leaves it
    SVG: heli never calls matplotlib.use."""
    code = """
import matplotlib
before = matplotlib.get_backend()
import heli, heli.run.plotting, heli.sweep, heli.cli, heli.reproduce.writing.figures
import numpy as np, pandas as pd
r = heli.simulate(heli.preset("case_b_proposed").with_({"fault.Tf": 0.05, "simulation.t_end": 0.1}))
fig = r.plot()
heli.run.plotting.plot_result(r, "r.png")
f = pd.DataFrame({"a.b": [1.0, 2.0, 1.0, 2.0], "c.d": [1.0, 1.0, 2.0, 2.0], "tracking_rms_post_0": [1.0, 2, 3, 4]})
heli.sweep.heatmap(f, "a.b", "c.d", "tracking_rms_post_0")
heli.sweep.histogram(f, "tracking_rms_post_0")
heli.sweep.plot_sweep(f, "s.png", hist="tracking_rms_post_0")
print(before, matplotlib.get_backend())
"""
    env = {**os.environ, "MPLBACKEND": "svg"}
    out = subprocess.run([sys.executable, "-W", "ignore", "-c", code], capture_output=True, text=True,
                         env=env, cwd=os.environ.get("TMPDIR", "/tmp"))
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["svg", "svg"]


def test_no_backend_is_selected_in_this_process(result, frame, monkeypatch) -> None:
    def refuse(*args, **kwargs):
        raise AssertionError("heli selected a matplotlib backend")

    before = matplotlib.get_backend()
    monkeypatch.setattr(matplotlib, "use", refuse)
    monkeypatch.setattr(plt, "switch_backend", refuse)
    result.plot()
    heatmap(frame, "observer.r1", "fault.lam", "tracking_rms_post_0")
    plot_sweep(frame, hist="lambda_settle_time")
    assert matplotlib.get_backend() == before


def test_result_plot_returns_a_new_figure_with_units_on_every_axis(result) -> None:
    fig = result.plot()
    assert isinstance(fig, Figure)
    assert len(fig.axes) == len(DEFAULT_SIGNALS) == 6
    ylabels = [ax.get_ylabel() for ax in fig.axes]
    assert all(UNIT.search(label) for label in ylabels), ylabels
    assert any("applied voltage" in label for label in ylabels)  # the applied voltage is a panel
    assert any(r"\hat\lambda" in label for label in ylabels) and any(r"\theta" in label for label in ylabels)
    xlabels = [ax.get_xlabel() for ax in fig.axes if ax.get_xlabel()]
    assert len(xlabels) == 2 and all(label == r"time $t$ (s)" for label in xlabels)


def test_result_plot_draws_on_the_axes_given(result) -> None:
    fig, ax = plt.subplots()
    assert result.plot(ax=ax, panels="u_applied") is ax
    lines = {line.get_label(): line for line in ax.get_lines()}
    pitch = lines[r"$O(\mathrm{sat}(u_1))$ (pitch)"]
    np.testing.assert_array_equal(pitch.get_ydata(), result.u_applied[:, 0])
    assert UNIT.search(ax.get_ylabel()) and UNIT.search(ax.get_xlabel())
    fig, axes = plt.subplots(2, 2)
    assert result.plot(ax=axes, panels=["theta", "psi", "u", "lambda_hat"]) is axes
    with pytest.raises(heli.ConfigError, match="one Axes per panel"):
        result.plot(ax=ax)  # six panels, one Axes
    with pytest.raises(heli.ConfigError, match="unknown panel 'voltage'; expected some of theta, psi"):
        result.plot(panels=["voltage"])
    with pytest.raises(heli.ConfigError, match="unknown panel 'lambda'; did you mean 'lambda_hat'"):
        result.plot(panels="lambda")


def test_the_former_name_of_panels_still_works_and_says_so(result) -> None:
    with pytest.warns(DeprecationWarning, match=r"renamed plot\(panels=...\)"):
        fig = result.plot(signals="theta")
    assert len(fig.axes) == 1
    with pytest.raises(TypeError, match="panels= only"):
        result.plot(panels="theta", signals="psi")


def test_every_panel_draws_distinct_lines_in_distinct_styles(result) -> None:
    fig = result.plot(panels=list(PANELS))
    for ax in fig.axes:
        styles = [(matplotlib.colors.to_hex(line.get_color()), dashes(line)) for line in ax.get_lines()]
        assert len(set(styles)) == len(styles), (ax.get_ylabel(), styles)
        fault = [line for line in ax.get_lines() if "fault" in line.get_label()]
        assert len(fault) == 1 and [ls for _, ls in styles].count(dashes(fault[0])) == 1


def test_reproduce_figures_tell_the_fault_instant_from_every_line(result) -> None:
    """The hardware-faithful figure draws four run sets (the fourth, "sampled
    500 Hz", in C3 = red, dotted) and the fault instant: once both were red
    dotted lines."""
    from heli.reproduce.writing.figures import _panel_pair, _u

    fig = Figure()
    axes = fig.subplots(1, 2)
    lines = [(name, result) for name in ("main", "sat24", "sampled_1000", "sampled_500")]
    _panel_pair(axes, lines, _u(0), "$u_1$ (V)", relative=False, zoom_window=(0.05, 0.1))
    for ax in axes:
        drawn = [(matplotlib.colors.to_hex(line.get_color()), dashes(line)) for line in ax.get_lines()]
        assert len(set(drawn)) == len(drawn) == 5, drawn
        # the fault instant differs from every run's line in colour and in dash pattern
        fault = matplotlib.colors.to_hex(FAULT_STYLE["color"])
        (fault_ls,) = [ls for colour, ls in drawn if colour == fault]
        assert [ls for _, ls in drawn].count(fault_ls) == 1, drawn


def test_sweep_plots_draw_on_the_axes_given_and_label_units(frame, tmp_path) -> None:
    fig, (a, b) = plt.subplots(1, 2)
    assert heatmap(frame, "observer.r1", "fault.lam", "tracking_rms_post_0", ax=a) is a
    assert histogram(frame, "lambda_settle_time", ax=b) is b
    assert a.get_xlabel() == "observer.r1 (-)" and a.get_ylabel() == "fault.lam (-)"
    assert fig.axes[-1].get_ylabel() == "tracking_rms_post_0 (rad)"  # the colour bar
    assert b.get_xlabel() == "lambda_settle_time (s)" and b.get_ylabel() == "runs (count)"
    new = heatmap(frame, "observer.r1", "fault.lam", "lambda_settle_time")
    assert isinstance(new, Axes) and new.figure is not fig
    whole = plot_sweep(frame, tmp_path / "f.png", x="observer.r1", y="fault.lam",
                       metric="tracking_rms_post_0", hist="lambda_settle_time")
    assert isinstance(whole, Figure) and (tmp_path / "f.png").stat().st_size > 10_000
    assert isinstance(plot_sweep(frame, hist="lambda_settle_time"), Figure)  # no file asked


def test_the_command_line_draws_with_agg(tmp_path) -> None:
    """Only the command line selects a backend: Agg, even where another is the default."""
    s = heli.preset("case_b_proposed").with_({**SHORT, "name": "short"})
    s.save(tmp_path / "short.toml")
    env = {**os.environ, "MPLBACKEND": "svg"}
    code = ("import sys, matplotlib; from heli.cli import main; "
            f"code = main(['simulate', {str(tmp_path / 'short.toml')!r}, '--out', {str(tmp_path)!r}, '--plot']); "
            "print(matplotlib.get_backend()); sys.exit(code)")
    out = subprocess.run([sys.executable, "-W", "ignore", "-c", code], capture_output=True, text=True, env=env)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split()[-1].lower() == "agg"
    assert (tmp_path / "short.png").stat().st_size > 10_000
