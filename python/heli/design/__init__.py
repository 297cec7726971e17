"""Design and analysis from a scenario's model: the baselines' LQR and PID
gains (:mod:`.baseline_gains`), the plant as a python-control system
(:mod:`.control_system`) and the rotor model's fit to the measured step
(:mod:`.rotor_step`). The designs need python-control (``heli[control]``);
a run of a designed scenario does not."""

from .baseline_gains import LqrDesign, PidDesign, design_lqr, design_pid, with_lqr, with_pid
from .control_system import hover, linearise, to_control

__all__ = ["design_lqr", "design_pid", "with_lqr", "with_pid", "LqrDesign", "PidDesign", "to_control",
           "linearise", "hover"]
