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
know its nominal parameters, as the model knows Kpp..Kyy. The form is defined
once, in the core (``heli_core::measured_form``); the result's
``Scenario.signals`` is ``"measured"``, which the core decides too.
"""

from __future__ import annotations

import json

from .. import _core
from .scenario import Scenario

__all__ = ["OMEGA_O", "measured"]

#: Default observer bandwidth (rad/s) of the measured form (the core's
#: ``measured_form::OMEGA_O``): the paper's P11 = 500, P21 = 1 put a pole at
#: -0.002 rad/s, so that x_hat2 is in effect an open-loop integration of the
#: model once e3, e4 are gone (§2.4).
OMEGA_O: float = _core.MEASURED_OMEGA_O


def measured(scenario: Scenario, omega_o: float | None = OMEGA_O) -> Scenario:
    """``scenario`` in measured form (the core's ``Scenario::measured_form``).

    Parameters
    ----------
    scenario : Scenario
        Any scenario; its oracle signals are replaced by measured ones
        (docs/measured-signals.md).
    omega_o : float or None, optional
        Sets the observer gains to ``P1 = 2 omega_o``, ``P2 = omega_o**2``
        (rad/s); ``None`` keeps the scenario's.

    Returns
    -------
    Scenario
        A new scenario, named ``<name>_measured``.
    """
    data = json.loads(_core.measured_form(scenario.to_json(), omega_o))
    data["name"] = f"{scenario.name}_measured" if scenario.name else ""
    data["description"] = (f"{scenario.description} Measured-signal form "
                           "(docs/measured-signals.md).").strip()
    return Scenario.from_dict(data)
