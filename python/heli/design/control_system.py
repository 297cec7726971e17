"""The plant (1)-(2) as a python-control system (``pip install 'heli[control]'``):
:func:`to_control` returns a ``control.NonlinearIOSystem`` whose right-hand
side is the core's own plant evaluation (``heli._core.PlantSim.derivative``),
so python-control's linearisation, frequency plots and simulations see the
same model that heli runs. :func:`hover` is the level-hover equilibrium and
:func:`linearise` the linear model there (docs/baselines.md)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from .. import _core
from ..config import Scenario
from ..errors import ConfigError
from ..io.extras import require

if TYPE_CHECKING:  # python-control is imported only when used
    import control

__all__ = ["to_control", "hover", "linearise", "STATES", "INPUTS", "OUTPUTS"]

#: The names of the plant's states, inputs and outputs in the system.
STATES = ("theta", "psi", "theta_dot", "psi_dot")
INPUTS = ("V_p", "V_y")
OUTPUTS = ("theta", "psi")

Params = Literal["plant", "model"]


def _plant_sim(scenario: Scenario, params: Params) -> _core.PlantSim:
    """The core's plant of ``scenario.plant`` (the true plant) or of
    ``scenario.model`` (the parameters the controllers are designed with)."""
    if params not in ("plant", "model"):
        raise ConfigError("params", params, f"params must be 'plant' or 'model', got {params!r}")
    chosen = scenario if params == "plant" else scenario.with_({"plant": scenario.model})
    return _core.PlantSim(chosen.to_json())


def to_control(scenario: Scenario, *, params: Params = "plant", actuator: bool = False,
               name: str | None = None) -> control.NonlinearIOSystem:
    """The helicopter (1)-(2) of ``scenario`` as a ``control.NonlinearIOSystem``.

    States ``theta, psi, theta_dot, psi_dot`` (rad, rad/s); inputs the pitch
    and yaw rotor voltages ``V_p, V_y`` (V); outputs the true angles
    ``theta, psi`` (the sensor fault (18) is not part of the plant).
    ``params="model"`` takes ``scenario.model`` instead of ``scenario.plant``.
    With ``actuator=True`` the inputs are the commands u, passed through the
    scenario's saturation and dead zone (8) first (not differentiable at the
    corners: leave it off to linearise).

    Parameters
    ----------
    scenario : Scenario
        Its plant (or model) and, with ``actuator``, its saturation and dead zone.
    params : {"plant", "model"}, optional
        ``scenario.plant`` (the true plant) or ``scenario.model``.
    actuator : bool, optional
        Pass the inputs through the saturation and dead zone.
    name : str, optional
        The system's name; by default ``<scenario name>_<params>``.

    Returns
    -------
    control.NonlinearIOSystem
        The plant, evaluated by the Rust core.

    Raises
    ------
    MissingDependencyError
        python-control is not installed (the ``[control]`` extra).
    ConfigError
        ``params`` is neither value.
    """
    (control,) = require("heli.to_control", "control", "control")
    sim = _plant_sim(scenario, params)

    def rhs(t: float, x: np.ndarray, u: np.ndarray, p: Any) -> np.ndarray:
        o = sim.actuate((float(u[0]), float(u[1]))) if actuator else (float(u[0]), float(u[1]))
        return np.array(sim.derivative((float(x[0]), float(x[1]), float(x[2]), float(x[3])), o))

    def out(t: float, x: np.ndarray, u: np.ndarray, p: Any) -> np.ndarray:
        return np.asarray(x[:2], dtype=float)

    return control.nlsys(rhs, out, states=list(STATES), inputs=list(INPUTS), outputs=list(OUTPUTS),
                         name=name or (scenario.name or "heli") + f"_{params}")


def hover(scenario: Scenario, *, params: Params = "model") -> tuple[np.ndarray, np.ndarray]:
    """The level-hover equilibrium ``(x_eq, u_eq)``: x = 0 and the voltages
    with ``A(0) + B(0) u_eq = 0`` (they hold the gravity term of (1)). The
    acceleration is affine in the voltages, so A(0) and B(0) are read off
    the core's derivative at u = 0 and at the unit voltages.

    Parameters
    ----------
    scenario : Scenario
        The scenario whose plant or model hovers.
    params : {"model", "plant"}, optional
        ``scenario.model`` (what the controllers are designed with) or
        ``scenario.plant``.

    Returns
    -------
    x_eq : numpy.ndarray, shape (4,)
        The state, zero.
    u_eq : numpy.ndarray, shape (2,)
        The voltages (pitch, yaw) that hold it, V.
    """
    sim = _plant_sim(scenario, params)
    zero = (0.0, 0.0, 0.0, 0.0)
    a0 = np.array(sim.derivative(zero, (0.0, 0.0))[2:])
    b0 = np.column_stack([np.array(sim.derivative(zero, e)[2:]) - a0 for e in ((1.0, 0.0), (0.0, 1.0))])
    return np.zeros(4), np.linalg.solve(b0, -a0)


def linearise(scenario: Scenario, *, params: Params = "model") -> control.StateSpace:
    """The linearisation at level hover (:func:`hover`) of :func:`to_control`
    (python-control's ``linearize``).

    Parameters
    ----------
    scenario : Scenario
        The scenario whose plant or model is linearised.
    params : {"model", "plant"}, optional
        As for :func:`hover`.

    Returns
    -------
    control.StateSpace
        States theta, psi, theta_dot, psi_dot; inputs V_p, V_y; outputs theta, psi.

    Raises
    ------
    MissingDependencyError
        python-control is not installed (the ``[control]`` extra).
    """
    x_eq, u_eq = hover(scenario, params=params)
    return to_control(scenario, params=params).linearize(x_eq, u_eq)
