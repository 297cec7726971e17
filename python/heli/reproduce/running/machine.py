"""What the machine's section (docs/ftc-machine.md) measures beyond the
core's metrics, from a run's recorded trajectory: the rotors' armature
current, which the record does not hold, replayed exactly from the applied
voltages (the rotors' states depend on the voltages alone: the plant feeds
nothing back into them), and the tracking after Tf + 1 s with the peaks of
the whole run. The run must record every sample (``simulation.record_dt``
the sample period), as the twin's settings do."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from ...run.result import Result
from ...run.simulate import open_loop

__all__ = ["MachineMeasures", "rotor_current", "machine_measures", "SETTLED_AFTER_TF"]

#: The tracking target is judged from Tf + this to the end (s).
SETTLED_AFTER_TF = 1.0


@dataclass(frozen=True)
class MachineMeasures:
    """Per run: tracking RMS over [Tf + 1 s, end] per channel (rad; None if
    diverged), the largest |theta| (rad), |u| (V) and armature current (A;
    None without the motor model) of the run."""

    rms_settled: list[float] | None
    peak_theta: float
    peak_u: float
    peak_current: float | None

    def to_dict(self) -> dict:
        return asdict(self)


def rotor_current(result: Result) -> np.ndarray | None:
    """The rotors' armature currents (A, within the amplifier's limit
    i_peak: a current at i_peak is one the amplifier cut) at every sub-step
    of the run, None without the motor model: the applied voltages replayed
    through the plant's rotors (:func:`heli.open_loop`) with the run's
    sub-steps, which the rotors' states follow exactly."""
    s = result.scenario
    sim = s.simulation
    if s.plant.rotor.model != "motor" or len(result.t) < 2:
        return None
    period = 1.0 / sim.sample_rate
    if not math.isclose(result.t[1] - result.t[0], period, rel_tol=1e-9):
        raise ValueError(f"{s.name}: the replay needs every sample recorded (record_dt = {period} s)")
    n = max(1, round(period / sim.dt))
    volts = np.repeat(result.u_applied[:-1], n, axis=0)
    _, out = open_loop(s.plant, s.simulation.x0, volts, period / n, rotor_outputs=True)
    return out["current"]


def machine_measures(result: Result) -> MachineMeasures:
    """The section's measures of one run (module docstring)."""
    tf = result.scenario.fault.Tf
    settled = result.t >= tf + SETTLED_AFTER_TF
    rms = None
    if not result.diverged and settled.any():
        rms = [float(v) for v in np.sqrt(np.mean(result.tracking_error[settled] ** 2, axis=0))]
    current = rotor_current(result)
    return MachineMeasures(
        rms_settled=rms, peak_theta=float(np.abs(result.x[:, 0]).max()),
        peak_u=float(np.abs(result.u).max()),
        peak_current=None if current is None else float(np.abs(current).max()))
