"""The measured-signal form of a scenario (docs/measured-signals.md).

The paper's scheme reads signals no sensor gives (its errors e1..e5, the true
state in the controller network's input, the dead zone's true output). The
measured form replaces each by what y_f, the command and the model give, and
h_hat's law (33) by the filtered-regressor estimator (``[estimator]``):

====================================  ==========================================
option                                measured form
====================================  ==========================================
``estimator.law``                     ``"regressor"`` (§3)
``observer.e_pos``                    ``"innovation"`` (unused by the regressor law)
``observer.e_vel``                    ``"innovation"`` in the weight laws (34)-(35)
``observer.dead_zone_signal``         ``"nominal"``: O_nom(sat(u)), ``[model_dead_zone]``
``controller.z1``                     ``"hhat_yf"``
``controller.e5``                     ``"zero"``
``controller.network_input``          ``"estimate"``
``observer.P11, P12 / P21, P22``      ``2 omega_o`` / ``omega_o**2`` (a damped pair)
====================================  ==========================================

``[model_dead_zone]`` is set to the plant's dead zone: the designer is taken to
know its nominal parameters, as the model knows Kpp..Kyy. The result's
``Scenario.signals`` is ``"measured"``; the core decides that, not this table.
"""

from __future__ import annotations

from typing import Any

from .config import Scenario

__all__ = ["MEASURED_OPTIONS", "OMEGA_O", "measured"]

#: The signal choices of the measured form (without the observer gains).
MEASURED_OPTIONS: dict[str, Any] = {
    "estimator.law": "regressor",
    "observer.e_pos": "innovation",
    "observer.e_vel": "innovation",
    "observer.dead_zone_signal": "nominal",
    "controller.z1": "hhat_yf",
    "controller.e5": "zero",
    "controller.network_input": "estimate",
}

#: Default observer bandwidth (rad/s) of the measured form: the paper's
#: P11 = 500, P21 = 1 put a pole at -0.002 rad/s, so that x_hat2 is in effect
#: an open-loop integration of the model once e3, e4 are gone (§2.4).
OMEGA_O = 30.0


def measured(scenario: Scenario, omega_o: float | None = OMEGA_O) -> Scenario:
    """``scenario`` in measured form. ``omega_o`` sets the observer gains to
    ``P1 = 2 omega_o``, ``P2 = omega_o**2``; ``None`` keeps the scenario's."""
    overrides: dict[str, Any] = {**MEASURED_OPTIONS, "model_dead_zone": scenario.dead_zone}
    if omega_o is not None:
        p1, p2 = 2.0 * omega_o, omega_o * omega_o
        overrides.update({"observer.P11": p1, "observer.P12": p1,
                          "observer.P21": p2, "observer.P22": p2})
    name = f"{scenario.name}_measured" if scenario.name else ""
    return scenario.with_({**overrides, "name": name,
                           "description": f"{scenario.description} Measured-signal form "
                           "(docs/measured-signals.md).".strip()})
