"""An experiment to identify a machine from: the voltages it was given and
what was measured, on one uniform time grid, in heli's frame and units
(angles in rad with 0 = level and positive = where a positive voltage on
rotor 0 pushes; rotor speeds in the file's unit, which the fit scales;
currents in A), read from heli's own logs or from CSV files
(:mod:`heli.identify.formats`)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import ConfigError

__all__ = ["Experiment", "CHANNELS"]

#: The measured channels an experiment may carry, with their widths.
CHANNELS = {"pitch": 1, "yaw": 1, "speed": 2, "current": 2}
#: A time grid is uniform when every step is within this share of the mean.
GRID_TOLERANCE = 1e-6


@dataclass(frozen=True, eq=False)
class Experiment:
    """One recording. ``t`` (n,) in s on a uniform grid from 0; ``u`` (n, 2)
    the rotor voltages in V held over each sample; ``measured`` maps the
    names of :data:`CHANNELS` to arrays ((n,) for angles, (n, 2) for the
    rotors' speeds and currents; NaN where a rotor has no such sensor).
    ``yaw_locked``: the 1-DOF configuration (the yaw never moved).
    ``speed_unit``: rad/s per unit of the speed channel when known (heli's
    logs: 1); None when the file does not document it (then the fit
    identifies it). ``notes``: what the reader decided about the file.
    ``plant``: what the file says of the machine (plant keys such as
    ``"stops.lower"``), which a fit starts from unless told otherwise.
    ``resolution``: the pitch reading's resolution (rad; an encoder count),
    when known; else it is read off the readings (their smallest step)."""

    name: str
    t: np.ndarray
    u: np.ndarray
    measured: dict[str, np.ndarray]
    yaw_locked: bool = False
    speed_unit: float | None = 1.0
    notes: tuple[str, ...] = field(default=())
    plant: dict[str, float] = field(default_factory=dict)
    resolution: float | None = None

    def __post_init__(self) -> None:
        t, u = np.asarray(self.t, dtype=float), np.asarray(self.u, dtype=float)
        n = len(t)
        if t.ndim != 1 or n < 3:
            raise ConfigError("t", t.shape, f"experiment {self.name!r}: t must hold at least 3 samples, "
                              f"got shape {t.shape}")
        if u.shape != (n, 2):
            raise ConfigError("u", u.shape, f"experiment {self.name!r}: u must have shape ({n}, 2), got {u.shape}")
        for name, values in (("t", t), ("u", u)):
            if not np.isfinite(values).all():
                row = int(np.argwhere(~np.isfinite(values.reshape(n, -1)))[0][0])
                raise ConfigError(name, float(values.reshape(n, -1)[row][0]),
                                  f"experiment {self.name!r}: {name} is not finite at row {row}")
        steps = np.diff(t)
        dt = float(steps.mean())
        if not (dt > 0 and np.all(np.abs(steps - dt) <= GRID_TOLERANCE * dt + 1e-12)):
            worst = int(np.argmax(np.abs(steps - dt)))
            raise ConfigError("t", float(steps[worst]), f"experiment {self.name!r}: the time grid must be "
                              f"uniform and increasing; step {worst} is {steps[worst]:g} s, the mean {dt:g} s")
        unknown = set(self.measured) - set(CHANNELS)
        if unknown:
            raise ConfigError("measured", sorted(unknown), f"experiment {self.name!r}: unknown channels "
                              f"{sorted(unknown)}; expected some of {list(CHANNELS)}")
        if not self.measured:
            raise ConfigError("measured", [], f"experiment {self.name!r}: no measured channel")
        for name, values in self.measured.items():
            shape = (n,) if CHANNELS[name] == 1 else (n, 2)
            if np.asarray(values).shape != shape:
                raise ConfigError(name, np.asarray(values).shape, f"experiment {self.name!r}: {name} must "
                                  f"have shape {shape}, got {np.asarray(values).shape}")
        if self.speed_unit is not None and not (math.isfinite(self.speed_unit) and self.speed_unit > 0):
            raise ConfigError("speed_unit", self.speed_unit, f"speed_unit must be > 0, got {self.speed_unit!r}")
        object.__setattr__(self, "t", t - t[0])
        object.__setattr__(self, "u", u)
        object.__setattr__(self, "measured", {k: np.asarray(v, dtype=float) for k, v in self.measured.items()})

    @property
    def dt(self) -> float:
        """The sample interval, s."""
        return float(self.t[1] - self.t[0])

    @property
    def duration(self) -> float:
        return float(self.t[-1])

    def window(self, t_end: float) -> Experiment:
        """The experiment's first ``t_end`` seconds (a hold-out split).

        Parameters
        ----------
        t_end : float
            The window's end, s.

        Returns
        -------
        Experiment
            A new experiment, named ``<name>[0:<t_end> s]``.

        Raises
        ------
        ConfigError
            The window holds fewer than 3 samples.
        """
        keep = self.t <= t_end + 1e-12
        if keep.sum() < 3:
            raise ConfigError("t_end", t_end, f"experiment {self.name!r}: a window of {t_end} s holds "
                              "fewer than 3 samples")
        return Experiment(f"{self.name}[0:{t_end:g} s]", self.t[keep], self.u[keep],
                          {k: v[keep] for k, v in self.measured.items()}, self.yaw_locked,
                          self.speed_unit, self.notes, self.plant, self.resolution)

    @property
    def pitch_resolution(self) -> float:
        """The pitch reading's resolution (rad): ``resolution``, or its smallest step."""
        from .metrics import quantum

        return self.resolution if self.resolution is not None else quantum(self.measured["pitch"])

    def excited(self) -> bool:
        """Whether the input moves at all (a constant input identifies nothing
        of the dynamics, unless it steps from rest: every run starts at 0 V).

        Returns
        -------
        bool
            True when some input is not 0 V.
        """
        return bool(np.any(self.u != 0.0))
