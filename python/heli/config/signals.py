"""The sections of the signals around the plant: the sensor fault (18),
the position sensors, the wind and the reference. Defaults: the core's
(:mod:`.defaults`)."""

from __future__ import annotations

from typing import Literal

from .. import _core
from .coerce import PerChannel, Section
from .defaults import CORE, section

__all__ = ["Fault", "Sensor", "Disturbance", "Reference"]


@section("fault")
class Fault(Section):
    """Sensor gain fault (18): y_f = lam x1 for t > Tf, healthy (1) before."""

    lam: PerChannel = CORE
    Tf: float = CORE

    def lambda_target(self) -> float:
        """The scalar lambda that lambda_hat estimates.

        Returns
        -------
        float
            The core's rule: the mean of the channels' gains.
        """
        return _core.lambda_target(self.to_json())


@section("sensor")
class Sensor(Section):
    """Encoder rounding and white noise: ``y_f = gain (Q(x1) + n)``, n drawn
    once per step (continuous) or per sample (sampled). Ideal by default."""

    noise: PerChannel = CORE
    resolution: PerChannel = CORE
    seed: int = CORE


@section("disturbance")
class Disturbance(Section):
    """The wind (docs/wind.md): a torque added to (1) (pitch) and (2) (yaw).
    ``"gusts"``: ``mean`` plus first-order filtered noise of standard
    deviation ``amplitude`` (N m) and corner frequency ``bandwidth`` (Hz),
    held over each ``sample_dt`` (s; a whole multiple of the simulator's
    step). None by default."""

    kind: Literal["none", "gusts"] = CORE
    amplitude: PerChannel = CORE
    bandwidth: float = CORE
    mean: PerChannel = CORE
    seed: int = CORE
    sample_dt: float = CORE


@section("reference")
class Reference(Section):
    """Desired trajectory x_d = offset + amplitude sin(omega t + phase)."""

    amplitude: PerChannel = CORE
    omega: PerChannel = CORE
    phase: PerChannel = CORE
    offset: PerChannel = CORE
