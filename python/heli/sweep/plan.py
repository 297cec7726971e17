"""The runs of a sweep: which values each run sets, and the seed it draws from.

Run ``i`` of a sweep with grid axes G1..Gk (the lists in ``vary``, in their
order, the first varying slowest) and ``n`` draws per grid point takes grid
point ``i // n`` and draw ``i % n``. Its seed is
``run_seed(seed, i)``: a 63-bit integer from ``numpy.random.SeedSequence(seed,
spawn_key=(i,))`` (the ``i``-th child of ``SeedSequence(seed)``), and its
distributions are drawn, in ``vary`` order, from
``numpy.random.default_rng(run_seed(seed, i))``. A run's values therefore
depend on nothing but ``(seed, i)``: not on the executor, the workers or the
chunks.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..config import Scenario
from ..errors import ConfigError
from ..config.suggestions import did_you_mean
from .distributions import LAWS, Distribution, Grid, is_law_table, parse

__all__ = ["Run", "flatten_paths", "normalise", "plan", "run_seed", "configure", "column_value"]

_PATH = re.compile(r"^(?P<path>[A-Za-z_]\w*(?:\.[A-Za-z_]\w*)*)(?:\[(?P<index>\d+)\])?$")


@dataclass(frozen=True)
class Run:
    """One run: its index, its seed and the value of every varied path."""

    index: int
    seed: int
    values: dict[str, Any]


def run_seed(seed: int, index: int) -> int:
    """The seed of run ``index``: 63 bits of ``SeedSequence(seed, spawn_key=(index,))``
    (so it fits a signed 64-bit column)."""
    state = np.random.SeedSequence(seed, spawn_key=(index,)).generate_state(1, np.uint64)
    return int(state[0]) >> 1


def flatten_paths(vary: Mapping, prefix: str = "") -> dict[str, Any]:
    """Nested tables (TOML's ``[vary.observer] r1 = ...``) as dotted paths."""
    out: dict[str, Any] = {}
    for key, spec in vary.items():
        path = f"{prefix}.{key}" if prefix else str(key)
        if isinstance(spec, Mapping) and not is_law_table(spec):
            out.update(flatten_paths(spec, path))
        else:
            out[path] = spec
    return out


def _locate(data: dict, path: str, value: Any) -> tuple[dict, str, int | None]:
    """The dict holding ``path``'s leaf, the leaf key and the channel index, in
    a scenario's plain data; ConfigError for a path the scenario lacks."""
    match = _PATH.match(path)
    if match is None:
        raise ConfigError(path, value, f"vary: {path!r} is not a dotted path like 'observer.r1' "
                          "or 'fault.lam[0]'")
    *parents, leaf = match["path"].split(".")
    node: Any = data
    for depth, key in enumerate(parents):
        if isinstance(node, dict) and key in node and not isinstance(node[key], dict):
            at, law = ".".join(parents[: depth + 1]), ([*parents, leaf])[depth + 1]
            raise ConfigError(at, value, f"vary[{at!r}]: {law!r} is not a distribution; expected "
                              f"a list of values or one of {', '.join(LAWS)}")
        node = node.get(key) if isinstance(node, dict) else None
    if not isinstance(node, dict) or leaf not in node:
        hint = did_you_mean(leaf, node, match["path"][: -len(leaf)]) if isinstance(node, dict) else ""
        raise ConfigError(path, value, f"vary: unknown key '{match['path']}'{hint}")
    index = None if match["index"] is None else int(match["index"])
    if index is not None:
        current = node[leaf]
        if not isinstance(current, list):
            raise ConfigError(path, value, f"vary: '{match['path']}' is not a list, so {path!r} "
                              "has no index")
        if index >= len(current):
            raise ConfigError(path, value, f"vary: index {index} is out of range for "
                              f"'{match['path']}' ({len(current)} entries)")
    return node, leaf, index


def normalise(base: Scenario, vary: Mapping[str, Any]) -> dict[str, Distribution | Grid]:
    """``vary`` with nested tables flattened and each spec parsed; every path is
    checked against ``base`` before anything runs."""
    if not isinstance(vary, Mapping) or not vary:
        raise ConfigError("vary", vary, f"vary must be a non-empty table of dotted paths, got {vary!r}")
    flat = flatten_paths(vary)
    data = base.to_dict()
    for path, spec in flat.items():
        _locate(data, path, spec)
    return {path: parse(path, spec) for path, spec in flat.items()}


def _count(n: Any, has_draws: bool) -> int:
    """Draws per grid point: ``n``, which distributions require."""
    if n is None:
        if has_draws:
            raise ConfigError("n", None, "n (the number of draws) is required when vary holds distributions")
        return 1
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ConfigError("n", n, f"n must be an integer >= 1, got {n!r}")
    return n


def plan(vary: dict[str, Distribution | Grid], n: int | None, seed: int) -> list[Run]:
    """Every run of the sweep, in run order (see the module docstring)."""
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ConfigError("seed", seed, f"seed must be an integer >= 0, got {seed!r}")
    axes = [(path, spec) for path, spec in vary.items() if isinstance(spec, Grid)]
    reps = _count(n, any(isinstance(spec, Distribution) for spec in vary.values()))
    points = math.prod(len(spec) for _, spec in axes)
    runs = []
    for index in range(points * reps):
        point = np.unravel_index(index // reps, [len(spec) for _, spec in axes]) if axes else ()
        cell = {path: spec.values[int(k)] for (path, spec), k in zip(axes, point)}
        s = run_seed(seed, index)
        rng = np.random.default_rng(s)
        values = {path: cell[path] if isinstance(spec, Grid) else spec.draw(rng)
                  for path, spec in vary.items()}
        runs.append(Run(index, s, values))
    return runs


def configure(base: Scenario, values: Mapping[str, Any]) -> Scenario:
    """``base`` with each varied path set (``path[i]`` sets one channel of a
    2-vector, a scalar on a 2-vector sets both); validated, so a drawn value
    out of range raises ConfigError naming the field and value."""
    data = base.to_dict()
    for path, value in values.items():
        node, leaf, index = _locate(data, path, value)
        if index is None:
            node[leaf] = value
        else:
            node[leaf] = list(node[leaf])
            node[leaf][index] = value
    return Scenario.from_dict(data)


def column_value(value: Any) -> Any:
    """A varied value as a table cell: numbers, booleans and strings as they
    are, anything else (a 2-vector, a table) as its JSON text."""
    if isinstance(value, (bool, int, float, str)):
        return value
    return json.dumps(value)
