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

:func:`plan` counts the runs before it makes any (a product of the axes'
lengths and ``n``) and refuses more than ``max_runs`` (:data:`MAX_RUNS` by
default) with a ConfigError naming the count; the :class:`Plan` it returns
makes each run, its draws included, only when it is asked for, chunk by chunk.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..config import Scenario
from ..errors import ConfigError
from ..config.coerce import seed_of
from ..config.suggestions import did_you_mean
from .distributions import LAWS, Distribution, Grid, is_law_table, parse

__all__ = ["Run", "Plan", "MAX_RUNS", "flatten_paths", "normalise", "plan", "run_seed", "configure",
           "column_value"]

#: The most runs a sweep plans unless told more (``max_runs=``, ``heli sweep
#: --max-runs``): about 0.5 GB of metrics table, and days of a 2-core machine.
MAX_RUNS = 10**6
#: For the refusal's estimate of the table: bytes per cell (float64), and the
#: columns beside the varied ones (run, seed, 37 metrics, status, field, message).
_CELL = 8
_FIXED_COLUMNS = 42

_PATH = re.compile(r"^(?P<path>[A-Za-z_]\w*(?:\.[A-Za-z_]\w*)*)(?:\[(?P<index>\d+)\])?$")


@dataclass(frozen=True)
class Run:
    """One run: its index, its seed and the value of every varied path."""

    index: int
    seed: int
    values: dict[str, Any]


def run_seed(seed: int, index: int) -> int:
    """The seed of run ``index`` of a sweep.

    Parameters
    ----------
    seed : int
        The sweep's seed.
    index : int
        The run's index.

    Returns
    -------
    int
        63 bits of ``SeedSequence(seed, spawn_key=(index,))`` (so it fits a
        signed 64-bit column): the ``seed`` column of the run's row.
    """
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


class Plan(Sequence):
    """The runs of a sweep in run order (module docstring), each made when it
    is asked for: ``plan[i]`` is run ``i``, ``len(plan)`` the count."""

    def __init__(self, vary: dict[str, Distribution | Grid], reps: int, seed: int, count: int) -> None:
        self.vary, self.reps, self.seed, self.runs = vary, reps, seed, count
        self.axes = [(path, spec) for path, spec in vary.items() if isinstance(spec, Grid)]

    def __len__(self) -> int:
        return self.runs

    def __getitem__(self, index):
        if isinstance(index, slice):
            return [self[i] for i in range(*index.indices(self.runs))]
        if not 0 <= index < self.runs:
            raise IndexError(index)
        point = np.unravel_index(index // self.reps, [len(spec) for _, spec in self.axes]) if self.axes else ()
        cell = {path: spec.values[int(k)] for (path, spec), k in zip(self.axes, point)}
        s = run_seed(self.seed, index)
        rng = np.random.default_rng(s)
        values = {path: cell[path] if isinstance(spec, Grid) else spec.draw(rng)
                  for path, spec in self.vary.items()}
        return Run(index, s, values)


def _positive_int(name: str, value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise ConfigError(name, value, f"{name} must be an integer >= 1, got {value!r}")
    return value


def plan(vary: dict[str, Distribution | Grid], n: int | None, seed: int,
         max_runs: int = MAX_RUNS) -> Plan:
    """Every run of the sweep, in run order (see the module docstring), once
    counted: more than ``max_runs`` is a ConfigError naming the count."""
    seed = seed_of("seed", seed)
    max_runs = _positive_int("max_runs", max_runs)
    reps = _count(n, any(isinstance(spec, Distribution) for spec in vary.values()))
    lengths = [len(spec) for spec in vary.values() if isinstance(spec, Grid)]
    count = math.prod(lengths) * reps
    if count > max_runs:
        grid = " x ".join(map(str, lengths)) or "1"
        table = count * (len(vary) + _FIXED_COLUMNS) * _CELL
        raise ConfigError("max_runs", count, f"the sweep has {count:,} runs (grid {grid}, {reps:,} "
                          f"draws each; a table of about {table / 1e9:.3g} GB), more than max_runs = "
                          f"{max_runs:,}: narrow it, or raise max_runs (heli sweep --max-runs) to run it")
    return Plan(vary, reps, seed, count)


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
