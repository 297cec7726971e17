"""Print the values of ``PlantParams::aero2_identified`` and
``RotorConfig::aero2_identified`` (crates/heli_core/src/model/plant.rs,
rotor.rs) as ``heli identify`` gives them on the shipped recording, to five
significant digits. Run from the repository root after a change to the
identification: ``python tools/identified_set.py``; tests/test_identify.py
fails while the core's set differs from this."""

from __future__ import annotations

import heli.identify as hi
from heli.identify.parameters import get

ROUND = "{:.5g}"

if __name__ == "__main__":
    ident = hi.fit([hi.read_experiment("step_8V_pitch")])
    p = ident.plant
    print(f"l: {ROUND.format(p.pivot.KG / (p.m * p.G))}  (KG / (m G))")
    for name in ident.parameters:
        if name not in hi.SENSOR_PARAMETERS:
            print(f"{name}: {ROUND.format(get(name, p, ident.sensors))}")
