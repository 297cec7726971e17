"""``run.toml``: every run's complete scenario (every parameter and option),
the (set, case) pairs it stands for, the runs behind each figure, and the
package version, so that any figure can be regenerated exactly
(``heli reproduce --figure NAME --from run.toml``)."""

from __future__ import annotations

import os
from dataclasses import dataclass, field

import tomli_w

from ...io.atomic import atomic_open
from ...config import Scenario
from ...io.loading import read_toml, reading

__all__ = ["RunFile", "write_runfile", "load_runfile"]


@dataclass
class RunFile:
    version: str
    command: str
    quick: bool
    #: run id -> scenario
    runs: dict[str, Scenario] = field(default_factory=dict)
    #: run id -> [(set, case), ...]
    members: dict[str, list[tuple[str, str]]] = field(default_factory=dict)
    #: figure name -> {"runs": {key: run id}} where key is a case or a run set
    figures: dict[str, dict[str, str]] = field(default_factory=dict)


def write_runfile(path: str | os.PathLike, rf: RunFile) -> None:
    data = {
        "heli_version": rf.version,
        "command": rf.command,
        "quick": rf.quick,
        "figures": {name: {"runs": dict(keys)} for name, keys in rf.figures.items()},
        "runs": {
            run_id: {"members": [f"{s}:{c}" for s, c in rf.members.get(run_id, [])],
                     "scenario": scenario.to_dict()}
            for run_id, scenario in rf.runs.items()
        },
    }
    with atomic_open(path, "wb") as f:
        f.write(b"# Written by `heli reproduce`: every run's scenario, complete.\n"
                b"# Regenerate one figure: heli reproduce --figure NAME --from run.toml --out DIR\n"
                b"# Run one scenario: extract [runs.\"ID\".scenario] to a file; heli simulate FILE\n\n")
        tomli_w.dump(data, f)


def load_runfile(path: str | os.PathLike) -> RunFile:
    """Read run.toml back: the scenarios are validated :class:`heli.Scenario`;
    every error names the file (:mod:`heli.io.loading`).

    Parameters
    ----------
    path : str or os.PathLike
        A ``run.toml`` that :func:`heli.reproduce.reproduce` wrote.

    Returns
    -------
    RunFile
        The heli version and command that wrote it, and every run's scenario.

    Raises
    ------
    FileError
        The file is missing, unreadable or not a run file.
    """
    data = read_toml(path, "run file")
    with reading(path, "run file"):
        rf = RunFile(version=data["heli_version"], command=data.get("command", ""),
                     quick=bool(data.get("quick", False)))
        for run_id, entry in data["runs"].items():
            rf.runs[run_id] = Scenario.from_dict(entry["scenario"])
            rf.members[run_id] = [tuple(m.split(":", 1)) for m in entry.get("members", [])]
        rf.figures = {name: dict(spec["runs"]) for name, spec in data.get("figures", {}).items()}
        return rf
