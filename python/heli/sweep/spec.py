"""Sweep spec files (TOML), as read by ``heli sweep spec.toml``; the format is
documented in ``docs/sweeps.md``::

    base = "case_b_proposed"      # a preset name, or a scenario .toml (relative to this file)
    n = 64                        # draws per grid point (needed with distributions)
    seed = 0
    keep = "metrics"              # or "trajectories"
    chunk_size = 8

    [set]                         # fixed overrides of the base, dotted paths
    "simulation.t_end" = 14.0

    [vary]                        # dotted path -> list (grid axis) or distribution
    "observer.r1" = [0.08, 0.8, 1.8]
    "fault.lam" = { uniform = [0.3, 0.95] }
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..config import Scenario
from ..errors import ConfigError
from ..io.loading import read_toml, reading
from ..config.suggestions import did_you_mean
from .plan import flatten_paths, configure, normalise
from .runner import DEFAULT_CHUNK_SIZE

__all__ = ["Spec", "load_spec", "parse_spec"]

_KEYS = ("description", "base", "n", "seed", "keep", "chunk_size", "set", "vary")


@dataclass(frozen=True)
class Spec:
    """A parsed spec: the base with ``set`` applied, and the sweep's arguments."""

    base: Scenario
    vary: dict[str, Any]
    n: int | None = None
    seed: int = 0
    keep: str = "metrics"
    chunk_size: int = DEFAULT_CHUNK_SIZE
    description: str = ""

    def kwargs(self) -> dict[str, Any]:
        """The sweep the spec describes.

        Returns
        -------
        dict of str to object
            Keyword arguments of :func:`heli.sweep.sweep`.
        """
        return {"base": self.base, "vary": self.vary, "n": self.n, "seed": self.seed,
                "keep": self.keep, "chunk_size": self.chunk_size}


def _base(value: Any, root: Path) -> Scenario:
    """A preset name or a scenario file (relative paths from the spec's folder):
    :func:`heli.config.presets.scenario_of`, whose errors name the field base."""
    from ..config.presets import scenario_of

    if not isinstance(value, str):
        raise ConfigError("base", value, f"base must be a preset name or a scenario file, got {value!r}")
    try:
        return scenario_of(value, root)
    except ConfigError as e:
        if e.field != "scenario":
            raise
        raise ConfigError("base", value, f"base {e.message}") from None


def parse_spec(data: Mapping[str, Any], root: str | os.PathLike = ".") -> Spec:
    """A :class:`Spec` from a spec's plain data; relative paths from ``root``."""
    for key in data:
        if key not in _KEYS:
            hint = did_you_mean(key, _KEYS)
            raise ConfigError(str(key), data[key], f"unknown key '{key}' in the sweep spec{hint}; "
                              f"expected {', '.join(_KEYS)}")
    if "vary" not in data:
        raise ConfigError("vary", None, "the sweep spec needs a [vary] table")
    base = _base(data.get("base", "case_b_proposed"), Path(root))
    overrides = data.get("set", {})
    if not isinstance(overrides, Mapping):
        raise ConfigError("set", overrides, f"set must be a table of dotted paths, got {overrides!r}")
    if overrides:
        flat = flatten_paths(overrides)
        normalise(base, {p: [v] for p, v in flat.items()})  # names an unknown path as vary does
        base = configure(base, flat)
    vary = data["vary"]
    normalise(base, vary)  # fail on a bad spec now, before anything runs
    description = data.get("description", "")
    if not isinstance(description, str):
        raise ConfigError("description", description, f"description must be a string, got {description!r}")
    return Spec(base=base, vary=dict(vary), n=data.get("n"), seed=data.get("seed", 0),
                keep=data.get("keep", "metrics"), chunk_size=data.get("chunk_size", DEFAULT_CHUNK_SIZE),
                description=description)


def load_spec(path: str | os.PathLike) -> Spec:
    """Read a sweep spec file (docs/sweeps.md).

    Parameters
    ----------
    path : str or os.PathLike
        A TOML spec; its base scenario's relative path is from its folder.

    Returns
    -------
    Spec
        The spec; :meth:`Spec.kwargs` are :func:`heli.sweep.sweep`'s.

    Raises
    ------
    FileError
        The file is missing, unreadable or not TOML.
    ConfigError
        A field the rules refuse; every error names the file
        (:mod:`heli.io.loading`).
    """
    path = Path(path)
    data = read_toml(path, "sweep spec")
    with reading(path, "sweep spec"):
        return parse_spec(data, path.parent)
