"""The outcome of an identification: the fitted plant, each free
parameter's value, standard errors and correlations, what the data could
not identify, and per experiment the prediction, its residuals, NRMSE per
channel and step metrics beside the measured ones. ``save`` writes a
scenario TOML with the identified ``[plant]`` and, beside it, the report as
JSON (``<stem>.identification.json``)."""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..config import PlantParams, Scenario
from ..io.atomic import atomic_paths
from .experiment import Experiment
from .stages import StageFit
from .metrics import step_metrics
from .model import Prediction, Sensors, predict

__all__ = ["Identification", "ExperimentFit", "nrmse", "assess"]


def nrmse(measured: np.ndarray, predicted: np.ndarray) -> float:
    """RMS error over the measured signal's range (max - min).

    Parameters
    ----------
    measured, predicted : numpy.ndarray
        The signal and its prediction, on the same samples (NaN measured
        samples are left out).

    Returns
    -------
    float
        The normalised RMS error; NaN for a signal that does not move.
    """
    ok = np.isfinite(measured)
    span = float(np.ptp(measured[ok])) if ok.any() else 0.0
    return float(np.sqrt(np.mean((predicted[ok] - measured[ok]) ** 2)) / span) if span > 0 else float("nan")


@dataclass(frozen=True, eq=False)
class ExperimentFit:
    """One experiment against the plant's prediction: ``nrmse`` per channel
    (rotor channels per rotor: ``speed0``, ``current1``), the step
    ``metrics`` measured and ``predicted``."""

    experiment: Experiment
    prediction: Prediction
    nrmse: dict[str, float]
    metrics: dict[str, float | None]
    predicted: dict[str, float | None]

    def residuals(self) -> dict[str, np.ndarray]:
        """Prediction minus measurement, per channel.

        Returns
        -------
        dict of str to numpy.ndarray
            Channel -> its residuals, on the experiment's samples.
        """
        return {k: self.prediction.channels[k] - v for k, v in self.experiment.measured.items()}


def assess(plant: PlantParams, sensors: Sensors, experiment: Experiment) -> ExperimentFit:
    """How well ``plant`` predicts ``experiment`` (fitted or held out).

    Parameters
    ----------
    plant : PlantParams
        The plant.
    sensors : Sensors
        The measurement model.
    experiment : Experiment
        The experiment.

    Returns
    -------
    ExperimentFit
        The NRMSE per channel and the step metrics, measured and predicted.
    """
    pred = predict(plant, experiment, sensors)
    scores: dict[str, float] = {}
    for name, m in experiment.measured.items():
        p = pred.channels[name]
        if m.ndim == 1:
            scores[name] = nrmse(m, p)
        else:
            for j in (0, 1):  # the rotors that were driven
                if np.any(experiment.u[:, j] != 0) and not np.isnan(m[:, j]).all() and np.ptp(m[:, j]) > 0:
                    scores[f"{name}{j}"] = nrmse(m[:, j], p[:, j])
    q = experiment.pitch_resolution if "pitch" in experiment.measured else None
    idle = tuple(f"rotor{j}_" for j in (0, 1) if not np.any(experiment.u[:, j] != 0))

    def driven(metrics: dict[str, float | None]) -> dict[str, float | None]:
        return {k: v for k, v in metrics.items() if not k.startswith(idle)}
    return ExperimentFit(experiment, pred, {k: v for k, v in scores.items() if v == v},
                         driven(step_metrics(experiment.t, experiment.measured, q)),
                         driven(step_metrics(experiment.t, pred.channels, q)))


@dataclass(frozen=True, eq=False)
class Identification:
    """The identified ``plant`` and ``sensors``; ``stages`` (the rotors',
    then the body's :class:`~heli.identify.stages.StageFit`); ``fits``, one
    :class:`ExperimentFit` per fitted experiment; ``seconds``, the fit's
    wall time; ``start``, the plant it started from."""

    plant: PlantParams
    sensors: Sensors
    stages: list[StageFit]
    fits: list[ExperimentFit]
    start: PlantParams
    seconds: float
    notes: list[str] = field(default_factory=list)

    @property
    def parameters(self) -> dict[str, dict[str, Any]]:
        """Each free parameter: value, stderr, stderr_effective, stage."""
        return {n: {"value": s.values[n], "stderr": s.stderr[n], "stderr_effective": s.stderr_effective[n],
                    "stage": s.stage} for s in self.stages for n in s.free}

    @property
    def not_identifiable(self) -> dict[str, str]:
        """Parameters the data could not identify, and why (held at their start)."""
        return {n: why for s in self.stages for n, why in s.not_identifiable.items()}

    @property
    def combinations(self) -> list[tuple[str, str, float]]:
        """Pairs identified only in combination (correlation beyond COLLINEAR)."""
        return [c for s in self.stages for c in s.combinations]

    def correlation(self, stage: str) -> tuple[list[str], np.ndarray]:
        """The correlation of a stage's estimates.

        Parameters
        ----------
        stage : str
            The stage's name (:attr:`StageFit.stage`: the rotors' or the body's).

        Returns
        -------
        free : list of str
            The parameters the stage fitted.
        matrix : numpy.ndarray
            Their correlation matrix, in that order.
        """
        s = next(s for s in self.stages if s.stage == stage)
        return s.free, s.correlation

    def report(self) -> dict[str, Any]:
        """Everything but the trajectories, as plain data.

        Returns
        -------
        dict of str to object
            The parameters, what is not identifiable, the correlations, the
            sensors and each experiment's scores (the JSON of :meth:`save`).
        """
        return {
            "parameters": self.parameters, "not_identifiable": self.not_identifiable,
            "combinations": [list(c) for c in self.combinations],
            "correlation": {s.stage: {"free": s.free, "matrix": s.correlation.tolist()} for s in self.stages},
            "sensors": {"speed_unit": self.sensors.speed_unit, "current_lag": self.sensors.current_lag},
            "experiments": [{"name": f.experiment.name, "notes": list(f.experiment.notes), "nrmse": f.nrmse,
                             "measured": f.metrics, "predicted": f.predicted} for f in self.fits],
            "seconds": self.seconds, "notes": self.notes,
            "stages": [{"stage": s.stage, "cost": s.cost, "nfev": s.nfev, "seconds": s.seconds,
                        "message": s.message} for s in self.stages],
        }

    def scenario(self, name: str = "twin") -> Scenario:
        """A scenario whose ``[plant]`` is the identified one.

        Parameters
        ----------
        name : str, optional
            The scenario's name.

        Returns
        -------
        Scenario
            The default scenario with the identified plant.
        """
        return Scenario().with_({"plant": self.plant, "name": name, "description": (
            f"Plant identified by heli identify from {', '.join(f.experiment.name for f in self.fits)} "
            "(docs/identification.md); the report is beside this file.")})

    def save(self, path: str | os.PathLike) -> None:
        """Write the scenario TOML and the report JSON beside it, as one set.

        Parameters
        ----------
        path : str or os.PathLike
            The scenario's file; the report is ``<stem>.identification.json``.

        Raises
        ------
        FileError
            A file cannot be written (neither is then replaced).
        """
        path = Path(path)
        scenario = self.scenario(path.stem if path.stem.isidentifier() else "twin")
        side = path.with_name(f"{path.stem}.identification.json")
        with atomic_paths([path, side]) as (toml, report):
            scenario.save(toml)
            report.write_text(json.dumps(self.report(), indent=1, allow_nan=True))

    def plot(self, ax=None):
        """The measured against the fitted trajectories, one row of panels per
        experiment (:func:`heli.identify.plots.plot_identification`).

        Parameters
        ----------
        ax : sequence of matplotlib.axes.Axes, optional
            Where to draw, one per panel in order; by default a new Figure.

        Returns
        -------
        matplotlib.figure.Figure or the given Axes
            What was drawn on.
        """
        from .plots import plot_identification

        return plot_identification(self.fits, ax=ax)

    def __repr__(self) -> str:
        scores = ", ".join(f"{k} {v:.1%}" for f in self.fits for k, v in f.nrmse.items())
        return f"<Identification of {len(self.fits)} experiment(s): NRMSE {scores}>"
