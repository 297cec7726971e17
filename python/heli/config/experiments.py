"""The identification experiments a user runs on the machine
(docs/identification.md): ``heli run ident_step_rotor0 --backend quanser``
drives the voltages of ``[excitation]`` open loop under the loop's usual
safety, and ``heli identify`` fits a twin to the logs. Here they run on the
identified twin of a real Aero 2 in its recorded 1-DOF configuration (yaw
locked, at rest on its lower stop), sampled at 500 Hz with the Aero 2's
encoders and 0.1 mrad of noise: the round trip of tests/test_identify.py
runs them on the virtual Aero 2 and recovers its parameters."""

from __future__ import annotations

import math
from typing import Any

from .plant import PlantParams

__all__ = ["IDENT", "EXPERIMENTS"]

_PLANT = PlantParams.aero2_identified_twin()

#: The base of the experiments, applied on Section IV.
IDENT: dict[str, Any] = {
    "plant": _PLANT.to_dict() | {"yaw_lock": True},
    "controller.kind": "excitation", "dead_zone.enabled": False, "saturation.enabled": True,
    "simulation.mode": "sampled", "simulation.sample_rate": 500.0, "simulation.record_dt": 2e-3,
    "simulation.t_end": 60.0, "simulation.x0": (_PLANT.stops.lower, 0.0, 0.0, 0.0),
    "sensor.resolution": (2 * math.pi / 2880, 2 * math.pi / 4096), "sensor.noise": 1e-4, "sensor.seed": 7,
    # a healthy sensor: an experiment identifies the machine, not the fault
    "fault.lam": 1.0,
    # the envelope beyond the stops, which a falling body presses into
    "simulation.envelope.pitch": 0.9,
}

#: The default excitation is the 8 V step on the pitch rotor (rotor 0).
_ROTOR0: dict[str, Any] = {}
#: name -> (description, overrides of IDENT)
EXPERIMENTS: dict[str, tuple[str, dict[str, Any]]] = {
    "ident_step_rotor0": ("8 V step on the pitch rotor from rest on the lower stop, held 60 s: the "
                          "rotor's step, the lift-off, the swing and the final level.", _ROTOR0),
    "ident_step_rotor1": ("8 V step on the yaw rotor, held 30 s (yaw locked: on a free yaw keep it "
                          "short, the yaw accelerates).",
                          {"excitation.amplitude": (0.0, 8.0), "simulation.t_end": 30.0}),
    "ident_free_decay": ("No voltage: the body released at level falls and swings onto its stop "
                         "(gravity, bias, damping, the stop).",
                         {"excitation.signal": "none", "simulation.x0": (0.0, 0.0, 0.0, 0.0),
                          "simulation.t_end": 30.0}),
    "ident_prbs_rotor0": ("Pseudo-random binary voltage 8 +- 2 V on the pitch rotor, 1 s per level, "
                          "60 s: the thrust at several voltages.",
                          {"excitation.signal": "prbs", "excitation.offset": (8.0, 0.0),
                           "excitation.amplitude": (2.0, 0.0), "excitation.hold": 1.0}),
    "ident_chirp_rotor0": ("Chirp 8 +- 2 V on the pitch rotor, 0.05 to 1 Hz over 60 s: the frequency "
                           "response through the rotor lag.",
                           {"excitation.signal": "chirp", "excitation.offset": (8.0, 0.0),
                            "excitation.amplitude": (2.0, 0.0)}),  # the default chirp: 0.05-1 Hz, 60 s
}
