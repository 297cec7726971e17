"""The measured 8 V rotor step of a real Aero 2 and the fit of the rotor
model's unknowns to it (docs/twin.md).

The step (``heli/data/aero2/rotor0_step_8V.csv``, shipped with the package;
its provenance in its header) gives the rotor speed's shape and the motor current. The model of
``[plant.rotor]`` (``model = "motor"``, ``crates/heli_core/src/rotor.rs``) is
linear below its current limit: the amplifier's voltage ``v`` follows the
command with the lag ``amp_tau``, the quasi-static armature current is
``i = (v - km w) / Rm`` and ``(Jm + J_prop) w' = kt i - b w``. Its step
response has the closed form of two real poles, ``1 / amp_tau`` and
``(kt km / Rm + b) / (Jm + J_prop)``, which :func:`fit` uses:

- ``b`` from the final current: at steady state ``kt i = b w`` and
  ``V = Rm i + km w``, so ``b = kt km i / (V - Rm i)``;
- ``J_prop`` and ``amp_tau`` by least squares of the normalised speed
  (grid search, then a finer grid around the best point: numpy only).

The speed column's unit is not documented; only its shape (the speed over
its final value) is used, and the final speed the model gives follows from
the manual's constants (docs/twin.md, "Assumptions")."""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..config import Rotor
from ..io.atomic import save_figure

__all__ = ["Step", "Fit", "STEP_CSV", "FRACTIONS", "read_step", "crossing_times", "fit", "response",
           "MANUAL"]

#: The measured step, relative to the repository root.
STEP_CSV = Path(__file__).resolve().parents[1] / "data" / "aero2" / "rotor0_step_8V.csv"

#: The fractions of the final speed whose crossing times are compared.
FRACTIONS = (0.1, 0.5, 0.632, 0.9)

#: The Aero 2 manual's motor constants (docs/twin.md): Rm (ohm), kt (N m/A),
#: km (V s/rad), Jm (kg m^2), which are the core's defaults of ``[plant.rotor]``.
MANUAL = {k: getattr(Rotor(), k) for k in ("Rm", "kt", "km", "Jm")}

#: The final values are the means over t >= this (s): the speed has settled
#: (within its 0.3 % ripple) by 1.2 s.
SETTLED_FROM = 1.5


@dataclass(frozen=True)
class Step:
    """The measured step: time (s), voltage (V), current (A), speed (recorded units)."""

    t: np.ndarray
    voltage: np.ndarray
    current: np.ndarray
    speed: np.ndarray

    @property
    def settled(self) -> np.ndarray:
        return self.t >= SETTLED_FROM

    @property
    def final_speed(self) -> float:
        return float(self.speed[self.settled].mean())

    @property
    def final_current(self) -> float:
        return float(self.current[self.settled].mean())

    @property
    def volts(self) -> float:
        return float(self.voltage[0])


def read_step(path: Path = STEP_CSV) -> Step:
    """The CSV's columns (lines starting with '#' are its provenance)."""
    with open(path, newline="") as f:
        rows = [r for r in csv.reader(line for line in f if not line.startswith("#"))]
    cols = np.array([[float(v) for v in r] for r in rows[1:]]).T
    return Step(t=cols[0], voltage=cols[1], current=cols[2], speed=cols[3])


def crossing_times(t: np.ndarray, y: np.ndarray, fractions: tuple[float, ...] = FRACTIONS) -> list[float]:
    """The first instant y (normalised to 1 at the end) reaches each fraction,
    linearly interpolated between samples."""
    out = []
    for f in fractions:
        k = int(np.argmax(y >= f))
        if y[k] < f:
            out.append(math.nan)
            continue
        out.append(float(t[k - 1] + (f - y[k - 1]) / (y[k] - y[k - 1]) * (t[k] - t[k - 1])) if k else float(t[0]))
    return out


@dataclass(frozen=True)
class Fit:
    """The fitted unknowns and what they give."""

    J_prop: float
    b: float
    amp_tau: float
    #: The mechanical time constant (Jm + J_prop) / (kt km / Rm + b), s.
    tau_m: float
    #: Root-mean-square error of the normalised speed.
    rms: float
    #: The time constant (s) of the best first-order fit ``1 - exp(-t / tau)``
    #: (the ``rotor.tau`` shortcut's default).
    tau_first_order: float


def response(t: np.ndarray, j_total: float, b: float, amp_tau: float) -> np.ndarray:
    """The model's normalised speed after a step at t = 0 (two real poles)."""
    rm, kt, km = MANUAL["Rm"], MANUAL["kt"], MANUAL["km"]
    p1, p2 = 1.0 / amp_tau, (kt * km / rm + b) / j_total
    return 1.0 - (p2 * np.exp(-p1 * t) - p1 * np.exp(-p2 * t)) / (p2 - p1)


def fit(step: Step | None = None) -> Fit:
    """J_prop, b and amp_tau fitted to the measured step (module docstring)."""
    s = step or read_step()
    rm, kt, km, jm = MANUAL["Rm"], MANUAL["kt"], MANUAL["km"], MANUAL["Jm"]
    i_f, v = s.final_current, s.volts
    b = kt * km * i_f / (v - rm * i_f)
    y = s.speed / s.final_speed

    def cost(j: float, a: float) -> float:
        return float(np.mean((response(s.t, j, b, a) - y) ** 2))

    j_grid, a_grid = np.linspace(1e-5, 1e-4, 181), np.linspace(1e-3, 0.05, 197)
    for _ in range(3):  # the best grid point, then finer grids around it
        costs = np.array([[cost(j, a) for a in a_grid] for j in j_grid])
        kj, ka = np.unravel_index(np.argmin(costs), costs.shape)
        j0, a0 = j_grid[kj], a_grid[ka]
        dj, da = j_grid[1] - j_grid[0], a_grid[1] - a_grid[0]
        j_grid, a_grid = np.linspace(j0 - 2 * dj, j0 + 2 * dj, 41), np.linspace(max(a0 - 2 * da, 1e-4), a0 + 2 * da, 41)
    taus = np.linspace(0.05, 0.3, 2501)
    tau1 = taus[np.argmin([np.mean((1.0 - np.exp(-s.t / tau) - y) ** 2) for tau in taus])]
    return Fit(J_prop=float(j0 - jm), b=float(b), amp_tau=float(a0),
               tau_m=float(j0 / (kt * km / rm + b)), rms=math.sqrt(cost(j0, a0)),
               tau_first_order=float(tau1))


def model_step(volts: float, secs: float = 2.0, dt: float = 1e-3) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(t, speed rad/s, current A) of the Rust rotor model of the ``aero2_twin``
    set (``heli._core.PlantSim``, no dead zone) under a held ``volts`` on rotor 0."""
    import json

    from .. import _core
    from ..config import PlantParams, Scenario

    sc = Scenario().with_({"plant": PlantParams.aero2_twin(), "dead_zone.enabled": False})
    p = _core.PlantSim(sc.to_json())
    n = round(secs / dt)
    t, w, i = np.arange(n + 1) * dt, np.zeros(n + 1), np.zeros(n + 1)
    for k in range(n + 1):
        if k:
            p.advance((volts, 0.0), dt)
        w[k] = p.rotor_speeds[0]
        i[k] = (p.currents or (math.nan, math.nan))[0]
    return t, w, i


def step_table(step: Step | None = None) -> str:
    """The Markdown table of docs/twin.md: the measured step against the model."""
    s = step or read_step()
    f = fit(s)
    t, w, i = model_step(s.volts)
    settled = t >= SETTLED_FROM
    measured = crossing_times(s.t, s.speed / s.final_speed)
    model = crossing_times(t, w / w[settled].mean())
    rows = ["| quantity | measured | model | model / measured - 1 |", "|---|---|---|---|"]
    for frac, m, d in zip(FRACTIONS, model, measured):
        rows.append(f"| time to {frac * 100:g} % of the final speed (s) | {d:.4f} | {m:.4f} | {m / d - 1:+.1%} |")
    for name, d, m in (("final current (A)", s.final_current, float(i[settled].mean())),
                       ("peak current (A)", float(s.current.max()), float(i.max()))):
        rows.append(f"| {name} | {d:.3f} | {m:.3f} | {m / d - 1:+.1%} |")
    rows.append(f"| final speed (rad/s) | {s.final_speed:.1f} (unit not documented) | "
                f"{float(w[settled].mean()):.1f} | |")
    rows += ["", "| fitted | value |", "|---|---|",
             f"| J_prop (kg m^2) | {f.J_prop:.3e} |", f"| b (N m s/rad) | {f.b:.3e} |",
             f"| amp_tau (s) | {f.amp_tau:.4f} |", f"| mechanical time constant (s) | {f.tau_m:.4f} |",
             f"| RMS error of the normalised speed | {f.rms:.4f} |",
             f"| first-order fit tau (s), the lag model's default | {f.tau_first_order:.4f} |"]
    return "\n".join(rows) + "\n"


def step_figure(path: str | Path, step: Step | None = None) -> None:
    """The figure of docs/twin.md: normalised speed and current, measured and modelled."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    s = step or read_step()
    t, w, i = model_step(s.volts)
    fig, (a, b) = plt.subplots(2, 1, figsize=(6.4, 5.2), sharex=True)
    a.plot(s.t, s.speed / s.final_speed, ".", ms=3, label="measured (Aero 2)")
    a.plot(t, w / w[t >= SETTLED_FROM].mean(), label="model (aero2_twin)")
    a.set_ylabel("speed / final speed")
    a.legend()
    b.plot(s.t, s.current, ".", ms=3, label="measured")
    b.plot(t, i, label="model")
    b.set_ylabel("current (A)")
    b.set_xlabel("t (s) after the 8 V step")
    fig.tight_layout()
    save_figure(fig, path, dpi=110)
    plt.close(fig)
