"""Figures of a run (matplotlib, imported only here, with the Agg backend)."""

from __future__ import annotations

import os

from .atomic import save_figure
from .result import Result

__all__ = ["plot_result"]


def plot_result(result: Result, path: str | os.PathLike) -> None:
    """Tracking, observer error, lambda_hat and voltages of one run, one figure."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t, tf = result.t, result.scenario.fault.Tf
    fig, axes = plt.subplots(3, 2, figsize=(11, 8), sharex=True, constrained_layout=True)
    names = ("theta", "psi")
    for j in range(2):
        ax = axes[0, j]
        ax.plot(t, result.x_d[:, j], "k--", lw=1, label=f"{names[j]}_d")
        ax.plot(t, result.x[:, j], lw=1.2, label=names[j])
        ax.set_ylabel(f"{names[j]} (rad)")
        ax = axes[1, j]
        ax.plot(t, result.observer_error[:, j], lw=1, label=f"e{j + 1}")
        ax.set_ylabel(f"e{j + 1} (rad)")
    axes[2, 0].plot(t, result.lambda_hat, label="lambda_hat")
    axes[2, 0].axhline(result.scenario.fault.lam[0], color="k", ls=":", lw=1, label="lambda")
    axes[2, 0].set_ylabel("lambda_hat")
    axes[2, 1].plot(t, result.u[:, 0], lw=1, label="u1 (pitch)")
    axes[2, 1].plot(t, result.u[:, 1], lw=1, label="u2 (yaw)")
    axes[2, 1].set_ylabel("command (V)")
    for ax in axes.flat:
        ax.axvline(tf, color="r", ls=":", lw=0.8)
        ax.legend(loc="upper right", fontsize=8)
    for ax in axes[-1]:
        ax.set_xlabel("t (s)")
    fig.suptitle(f"{result.scenario.name}: {result.status} (fault at Tf = {tf:g} s)")
    try:
        save_figure(fig, path, dpi=110)
    finally:
        plt.close(fig)
