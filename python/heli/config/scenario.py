"""The whole scenario: every section (:mod:`.plant`, :mod:`.signals`,
:mod:`.control`, :mod:`.simulation`), validated by the core on
construction, with its TOML form (``docs/scenario.md``)."""

from __future__ import annotations

import os
from collections.abc import Mapping
from functools import cache
from typing import Any

import tomli_w

from .. import _core
from ..errors import ConfigError
from ..io.atomic import atomic_open
from ..io.loading import read_toml, reading
from ..io.paths import NAME_RULE, is_safe_name
from .coerce import Section, plain
from .control import Baseline, ControllerConfig, Estimator, Excitation, Observer, Rbf
from .defaults import CORE, section
from .lag_aware import Ftc, Ftlqr
from .plant import DeadZone, PlantParams, Saturation
from .signals import Disturbance, Fault, Reference, Sensor
from .simulation import Simulation
from .suggestions import did_you_mean

__all__ = ["Scenario", "load_scenario"]


@section("")
class Scenario(Section):
    """A complete, validated run description (one TOML file)."""

    name: str = CORE
    description: str = CORE
    plant: PlantParams = CORE
    model: PlantParams = CORE
    dead_zone: DeadZone = CORE
    model_dead_zone: DeadZone = CORE
    saturation: Saturation = CORE
    fault: Fault = CORE
    rbf: Rbf = CORE
    observer: Observer = CORE
    controller: ControllerConfig = CORE
    estimator: Estimator = CORE
    baseline: Baseline = CORE
    excitation: Excitation = CORE
    ftc: Ftc = CORE
    ftlqr: Ftlqr = CORE
    sensor: Sensor = CORE
    disturbance: Disturbance = CORE
    reference: Reference = CORE
    simulation: Simulation = CORE

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.name and not is_safe_name(self.name):  # it names output files
            raise ConfigError("name", self.name, f"name must be a safe file name ({NAME_RULE}), "
                              f"got {self.name!r}")
        _validate(self)

    def differences(self) -> dict[str, Any]:
        """The keys whose values differ from the defaults (name and
        description left out).

        Returns
        -------
        dict of str to object
            Dotted path (``"observer.r1"``) -> this scenario's value there.
        """
        out: dict[str, Any] = {}

        def walk(mine: Any, default: Any, path: str) -> None:
            if isinstance(mine, dict):
                for k in mine:
                    walk(mine[k], default.get(k) if isinstance(default, dict) else None,
                         f"{path}.{k}" if path else k)
            elif mine != default:
                out[path] = mine
        walk({k: v for k, v in self.to_dict().items() if k not in ("name", "description")}, _defaults(), "")
        return out

    def __repr__(self) -> str:
        changed = self.differences()
        listed = ", ".join(list(changed)[:4]) + (", ..." if len(changed) > 4 else "")
        return (f"<heli.Scenario {self.name or '(unnamed)'}: controller {self.controller.kind}, "
                f"{self.simulation.mode} to {self.simulation.t_end:g} s; {len(changed)} keys differ from "
                f"the defaults{': ' + listed if changed else ''}>")

    def _repr_html_(self) -> str:
        """A notebook's view: the keys that differ from the defaults."""
        import html

        rows = "".join(f"<tr><td><code>{html.escape(k)}</code></td><td>{html.escape(repr(v))}</td></tr>"
                       for k, v in self.differences().items())
        return (f"<p><b>heli.Scenario</b> {html.escape(self.name or '(unnamed)')}: "
                f"{html.escape(self.description[:200])}</p><table><tr><th>key</th><th>value (not the default)"
                f"</th></tr>{rows}</table>")

    @property
    def oracle_signals(self) -> list[str]:
        """The options that select a signal no sensor gives, as the core
        decides (options the run does not use are left out)."""
        return [name for name, _ in _core.oracle_signals(self.to_json())]

    @property
    def signals(self) -> str:
        """"measured" when no option selects an oracle signal, else "oracle"."""
        return "oracle" if self.oracle_signals else "measured"

    def with_(self, overrides: Mapping[str, Any]) -> Scenario:
        """A new validated scenario with some keys set.

        Parameters
        ----------
        overrides : Mapping of str to object
            ``{"dotted.path": value}`` (``{"observer.r1": 0.8}``); a section
            path (``"plant"``) takes a section or a table, which replaces it
            whole.

        Returns
        -------
        Scenario
            A copy of this scenario with the overrides; this one is unchanged.

        Raises
        ------
        ConfigError
            A key that is not a scenario's (with the nearest names), or a
            value the rules refuse.
        TypeError
            ``overrides`` is not a mapping.
        """
        if not isinstance(overrides, Mapping):
            raise TypeError(f"Scenario.with_ needs a mapping of dotted keys to values "
                            f"({{'observer.r1': 0.8}}), got {type(overrides).__name__}")
        data = self.to_dict()
        for path, value in overrides.items():
            if not isinstance(path, str):
                raise ConfigError(str(path), value, f"Scenario.with_: a key must be a dotted path (a str), "
                                  f"got {path!r}")
            *parents, leaf = path.split(".")
            node: Any = data
            for key in parents:
                node = node.get(key) if isinstance(node, dict) else None
            if not isinstance(node, dict) or leaf not in node:
                hint = did_you_mean(leaf, node, path[: -len(leaf)]) if isinstance(node, dict) else ""
                raise ConfigError(path, value, f"unknown key '{path}'{hint}")
            node[leaf] = plain(value)
        return type(self).from_dict(data)

    def save(self, path: str | os.PathLike) -> None:
        """Write as TOML, every key present; :func:`load_scenario` gives it back equal.

        Parameters
        ----------
        path : str or os.PathLike
            The file, replaced whole or not at all (:mod:`heli.io.atomic`).

        Raises
        ------
        FileError
            ``path`` cannot be written.
        """
        with atomic_open(path, "wb") as f:
            tomli_w.dump(self.to_dict(), f)


@cache
def _defaults() -> dict[str, Any]:
    """The default scenario as plain data (what :meth:`Scenario.differences` compares with)."""
    return Scenario().to_dict()


def _validate(scenario: Scenario) -> None:
    """Range and cross-field rules, in the Rust core (raises ConfigError)."""
    _core.validate_scenario(scenario.to_json())


def load_scenario(path: str | os.PathLike) -> Scenario:
    """Read a scenario TOML file (missing keys default, unknown keys are errors).

    Parameters
    ----------
    path : str or os.PathLike
        A TOML file as :meth:`Scenario.save` writes it, or written by hand
        (docs/scenario.md).

    Returns
    -------
    Scenario
        The validated scenario.

    Raises
    ------
    FileError
        The file is missing, unreadable or not TOML.
    ConfigError
        A key or value the rules refuse; every error names the file
        (:mod:`heli.io.loading`).
    """
    data = read_toml(path, "scenario file")
    with reading(path, "scenario file"):
        return Scenario.from_dict(data)
