"""What a swept parameter takes: a distribution drawn afresh for every run, or
a list of values, one axis of a full grid.

In Python a distribution is built by :func:`uniform`, :func:`normal`,
:func:`log_uniform` or :func:`choice`; in a spec file (and wherever a mapping
is accepted) it is a one-key table naming the law, ``{uniform = [low, high]}``,
``{normal = [mean, std]}``, ``{log_uniform = [low, high]}`` or
``{choice = [a, b, ...]}``. A list of values is a grid axis.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import ConfigError

__all__ = [
    "Distribution", "Uniform", "Normal", "LogUniform", "Choice", "Grid",
    "uniform", "normal", "log_uniform", "choice", "parse", "is_law_table", "LAWS",
]


def _real(law: str, name: str, value: Any) -> float:
    """``value`` as a finite float, or ConfigError naming the law's argument."""
    if hasattr(value, "item") and not isinstance(value, (str, bytes)):
        value = value.item()  # numpy scalars
    if not isinstance(value, numbers.Real) or isinstance(value, bool) or not math.isfinite(value):
        raise ConfigError(name, value, f"{law}: {name} must be a finite number, got {value!r}")
    return float(value)


def _plain(value: Any) -> Any:
    """numpy scalars and arrays as Python values, so rows and JSON stay plain."""
    if hasattr(value, "tolist") and not isinstance(value, (str, bytes)):
        return value.tolist()
    return list(value) if isinstance(value, tuple) else value


class Distribution:
    """A law drawn once per run from that run's generator (``draw(rng)``)."""

    def draw(self, rng: np.random.Generator) -> Any:  # pragma: no cover - abstract
        """One value.

        Parameters
        ----------
        rng : numpy.random.Generator
            The run's generator (:func:`heli.sweep.plan.run_seed`).

        Returns
        -------
        object
            The drawn value.
        """
        raise NotImplementedError

    def spec(self) -> dict[str, list]:
        """The spec-file form; :func:`parse` inverts it.

        Returns
        -------
        dict of str to list
            ``{law: [arguments]}`` (``{"uniform": [0.3, 0.95]}``).
        """
        raise NotImplementedError  # pragma: no cover - abstract


@dataclass(frozen=True)
class Uniform(Distribution):
    """Uniform on [low, high)."""

    low: float
    high: float

    def __post_init__(self) -> None:
        low, high = _real("uniform", "low", self.low), _real("uniform", "high", self.high)
        if not low < high:
            raise ConfigError("high", high, f"uniform needs low < high, got low={low:g}, high={high:g}")
        object.__setattr__(self, "low", low)
        object.__setattr__(self, "high", high)

    def draw(self, rng: np.random.Generator) -> float:
        return float(rng.uniform(self.low, self.high))

    def spec(self) -> dict[str, list]:
        return {"uniform": [self.low, self.high]}


@dataclass(frozen=True)
class Normal(Distribution):
    """Gaussian with mean ``mean`` and standard deviation ``std`` (not truncated:
    a draw outside the legal range becomes an "invalid" row)."""

    mean: float
    std: float

    def __post_init__(self) -> None:
        mean, std = _real("normal", "mean", self.mean), _real("normal", "std", self.std)
        if std <= 0:
            raise ConfigError("std", std, f"normal needs std > 0, got {std:g}")
        object.__setattr__(self, "mean", mean)
        object.__setattr__(self, "std", std)

    def draw(self, rng: np.random.Generator) -> float:
        return float(rng.normal(self.mean, self.std))

    def spec(self) -> dict[str, list]:
        return {"normal": [self.mean, self.std]}


@dataclass(frozen=True)
class LogUniform(Distribution):
    """log(value) uniform on [log low, log high): every decade equally likely."""

    low: float
    high: float

    def __post_init__(self) -> None:
        low, high = _real("log_uniform", "low", self.low), _real("log_uniform", "high", self.high)
        if not 0 < low < high:
            raise ConfigError("low", low,
                              f"log_uniform needs 0 < low < high, got low={low:g}, high={high:g}")
        object.__setattr__(self, "low", low)
        object.__setattr__(self, "high", high)

    def draw(self, rng: np.random.Generator) -> float:
        return float(math.exp(rng.uniform(math.log(self.low), math.log(self.high))))

    def spec(self) -> dict[str, list]:
        return {"log_uniform": [self.low, self.high]}


@dataclass(frozen=True)
class Choice(Distribution):
    """One of ``values``, each equally likely."""

    values: tuple

    def __post_init__(self) -> None:
        if isinstance(self.values, (str, bytes, Mapping)) or not isinstance(self.values, Sequence | np.ndarray):
            raise ConfigError("values", self.values, f"choice needs a list of values, got {self.values!r}")
        if len(self.values) == 0:
            raise ConfigError("values", [], "choice needs at least one value, got []")
        object.__setattr__(self, "values", tuple(_plain(v) for v in self.values))

    def draw(self, rng: np.random.Generator) -> Any:
        return self.values[int(rng.integers(len(self.values)))]

    def spec(self) -> dict[str, list]:
        return {"choice": list(self.values)}


@dataclass(frozen=True)
class Grid:
    """A list of values: one axis of the full grid (every combination of every
    list in ``vary`` is run)."""

    values: tuple

    def __post_init__(self) -> None:
        if len(self.values) == 0:
            raise ConfigError("values", [], "a grid axis needs at least one value, got []")
        object.__setattr__(self, "values", tuple(_plain(v) for v in self.values))

    def __len__(self) -> int:
        return len(self.values)


def uniform(low: float, high: float) -> Uniform:
    """Uniform on [low, high).

    Parameters
    ----------
    low, high : float
        The interval, ``low < high``.

    Returns
    -------
    Uniform
        A value of ``vary`` in :func:`heli.sweep.sweep`, drawn ``n`` times per grid point.
    """
    return Uniform(low, high)


def normal(mean: float, std: float) -> Normal:
    """Gaussian N(mean, std^2).

    Parameters
    ----------
    mean : float
        The mean.
    std : float
        The standard deviation, > 0 (not truncated).

    Returns
    -------
    Normal
        A value of ``vary`` in :func:`heli.sweep.sweep`, drawn ``n`` times per grid point.
    """
    return Normal(mean, std)


def log_uniform(low: float, high: float) -> LogUniform:
    """Log-uniform on [low, high), 0 < low < high.

    Parameters
    ----------
    low, high : float
        The interval, ``0 < low < high``.

    Returns
    -------
    LogUniform
        A value of ``vary`` in :func:`heli.sweep.sweep`, drawn ``n`` times per grid point.
    """
    return LogUniform(low, high)


def choice(values: Sequence) -> Choice:
    """One of ``values``, uniformly.

    Parameters
    ----------
    values : sequence
        The values, at least one.

    Returns
    -------
    Choice
        A value of ``vary`` in :func:`heli.sweep.sweep`, drawn ``n`` times per grid point.
    """
    return Choice(tuple(values))


LAWS = {"uniform": (Uniform, 2), "normal": (Normal, 2), "log_uniform": (LogUniform, 2), "choice": (Choice, None)}


def is_law_table(spec: Any) -> bool:
    """Whether a mapping is a distribution's one-key table (else a nested table)."""
    return isinstance(spec, Mapping) and len(spec) == 1 and next(iter(spec)) in LAWS


def parse(path: str, spec: Any) -> Distribution | Grid:
    """The distribution or grid axis that ``vary[path]`` describes; a bad spec
    is a ConfigError whose field is ``path`` and whose message names both."""
    where = f"vary[{path!r}]"
    if isinstance(spec, (Distribution, Grid)):
        return spec
    try:
        if isinstance(spec, (list, tuple, np.ndarray)):
            return Grid(tuple(spec))
        if is_law_table(spec):
            law, args = next(iter(spec.items()))
            cls, arity = LAWS[law]
            if arity is None:
                return cls(args)
            if not isinstance(args, (list, tuple)) or len(args) != arity:
                raise ConfigError(law, args, f"{law} takes a list of {arity} numbers, got {args!r}")
            return cls(*args)
    except ConfigError as e:
        raise ConfigError(path, spec, f"{where}: {e.message}") from None
    raise ConfigError(path, spec, f"{where} must be a list of values or a distribution "
                      f"({', '.join(LAWS)}), got {spec!r}")
