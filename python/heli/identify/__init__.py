"""Identify your own Aero 2: fit a twin's ``[plant]`` to logged experiments
and check it on experiments it was not fitted to (docs/identification.md).

>>> import heli.identify as hi                                  # doctest: +SKIP
>>> e = hi.read_experiment("step_8V_pitch.csv")                 # format aero2-csv
>>> ident = hi.fit([e])                                         # an Identification
>>> ident.plant, ident.parameters, ident.fits[0].nrmse
>>> ident.save("twin.toml"); heli.load_scenario("twin.toml").plant
>>> hi.validate(ident.plant, hi.read_experiment("held_out.csv"), ident.sensors)

Needs scipy (``pip install 'heli[identify]'``)."""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence

import numpy as np

from ..config import PlantParams
from ..errors import ConfigError
from .experiment import CHANNELS, Experiment
from .stages import COLLINEAR, INSENSITIVE, StageFit, fit_stages
from .formats import FORMATS, read_experiment
from .identification import ExperimentFit, Identification, assess, nrmse
from .metrics import step_metrics
from .model import Prediction, Sensors, predict
from .start import start_plant
from .parameters import BODY_DEFAULT, ROTOR_DEFAULT, SENSOR_PARAMETERS, check_names, with_values

__all__ = ["fit", "validate", "start_plant", "read_experiment", "Experiment", "Identification",
           "ExperimentFit", "StageFit", "Sensors", "Prediction", "predict", "assess", "nrmse", "step_metrics",
           "FORMATS", "CHANNELS", "ROTOR_DEFAULT", "BODY_DEFAULT", "SENSOR_PARAMETERS", "COLLINEAR",
           "INSENSITIVE"]

def _informative(e: Experiment) -> bool:
    """Whether anything was measured to move (else there is nothing to identify)."""
    return any(np.nanmax(v) > np.nanmin(v) for v in e.measured.values() if not np.isnan(v).all())


def fit(experiments: Sequence[Experiment], plant: PlantParams | None = None, *,
        free: Sequence[str] | None = None, fixed: Mapping[str, float] | None = None,
        sensors: Sensors | None = None, liftoff_weight: float = 1.0) -> Identification:
    """Identify a plant from ``experiments`` (module docstring). ``plant``:
    the start (default :func:`start_plant`), whose values the fit keeps for
    every parameter it does not free; ``free``: the parameters to fit (plant
    keys such as ``"pivot.KG"``, ``"rotor.Rm"``, and ``"speed_unit"``,
    ``"current_lag"``; default :data:`ROTOR_DEFAULT` then
    :data:`BODY_DEFAULT`); ``fixed``: values to set before fitting;
    ``liftoff_weight``: the lift-off datum's weight (0: none;
    :mod:`heli.identify.stages`). Without ``plant``, what the experiments'
    files say of the machine (their stops) is set first.

    Parameters
    ----------
    experiments : sequence of Experiment
        The logged experiments (:func:`read_experiment`), at least one that moves.
    plant : PlantParams, optional
        The start; by default :func:`start_plant`.
    free : sequence of str, optional
        The parameters to fit; by default :data:`ROTOR_DEFAULT` then
        :data:`BODY_DEFAULT`.
    fixed : Mapping of str to float, optional
        Values to set before fitting.
    sensors : Sensors, optional
        The measurement model to start from.
    liftoff_weight : float, optional
        The lift-off datum's weight, >= 0.

    Returns
    -------
    Identification
        The identified plant and sensors, the stages' fits with their
        standard errors and what the data cannot identify, and one
        :class:`ExperimentFit` per experiment.

    Raises
    ------
    ConfigError
        No experiments, one where nothing moves, an unknown parameter name
        or a negative ``liftoff_weight``.
    MissingDependencyError
        scipy is not installed (the ``[identify]`` extra).
    """
    experiments = list(experiments)
    if not experiments or not all(isinstance(e, Experiment) for e in experiments):
        raise ConfigError("experiments", experiments, "fit needs a list of heli.identify.Experiment")
    for e in experiments:
        if not _informative(e):
            raise ConfigError("experiments", e.name, f"experiment {e.name!r}: nothing measured moves (a constant "
                              "input from rest): there is nothing to identify")
    if not (isinstance(liftoff_weight, (int, float)) and liftoff_weight >= 0):
        raise ConfigError("liftoff_weight", liftoff_weight, f"liftoff_weight must be >= 0, got {liftoff_weight!r}")
    start = plant if plant is not None else start_plant()
    sensors = sensors or Sensors()
    check_names([*(free or ()), *(fixed or {})], start)
    begun = time.perf_counter()
    hints = {k: v for e in experiments for k, v in e.plant.items()} if plant is None else {}
    start, sensors = with_values(start, sensors, {**hints, **dict(fixed or {})})
    fitted, sensors, stages = fit_stages(start, sensors, experiments, free, liftoff_weight)
    fits = [assess(fitted, sensors, e) for e in experiments]
    notes = [f"{e.name}: {n}" for e in experiments for n in e.notes]
    return Identification(fitted, sensors, stages, fits, start, time.perf_counter() - begun, notes)


def validate(plant: PlantParams, experiment: Experiment, sensors: Sensors | None = None) -> ExperimentFit:
    """Predict a held-out ``experiment`` with ``plant`` (and the identified
    ``sensors``).

    Parameters
    ----------
    plant : PlantParams
        The plant to check, typically :attr:`Identification.plant`.
    experiment : Experiment
        An experiment it was not fitted to.
    sensors : Sensors, optional
        The measurement model, typically :attr:`Identification.sensors`.

    Returns
    -------
    ExperimentFit
        The NRMSE per channel and the step metrics, measured and predicted.
    """
    return assess(plant, sensors or Sensors(), experiment)

