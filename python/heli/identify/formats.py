"""Reading experiments: heli's own run logs (``helilog``) and CSV files with
named columns (``aero2-csv``, the columns of a Quanser Aero 2 recording
such as ``step_8V_pitch.csv``, or any CSV through a mapping).

A mapping says, for each of heli's signals, which column holds it and how
to bring it into heli's frame and units: ``value = sign * column * scale +
offset``. The ``aero2-csv`` format is the mapping below, with two values
taken from the file's own header notes: the pitch travel (``stop-to-stop
travel is X rad``; the encoder's zero is the stop the body rests on, so
level is half the travel away) and whether the speed's unit is documented
(it is not in that file: the fit identifies it). Every choice the reader
makes about a file (a rotor that never ran, a locked yaw, the travel) is
written into the experiment's ``notes``."""

from __future__ import annotations

import csv
import dataclasses
import gzip
import io
import math
import os
import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ConfigError, FileError
from ..io.loading import reading, regular_file
from .experiment import Experiment

__all__ = ["FORMATS", "Column", "AERO2_CSV", "RECORDINGS", "read_experiment", "read_csv", "read_helilog"]

#: Recordings of a real Aero 2 shipped with heli (their headers give the
#: source and caveats): an 8 V step on the pitch rotor with the yaw locked,
#: 88.8 s at 500 Hz, which identifies ``PlantParams.aero2_identified``; a
#: 4 V step of the same machine, for its rotor only (a weight was on the body).
RECORDINGS = {name: str(Path(__file__).resolve().parents[1] / "data" / "aero2" / f"{name}.csv.gz")
              for name in ("step_8V_pitch", "step_4V_rotor")}
#: The formats :func:`read_experiment` reads.
FORMATS = ("aero2-csv", "helilog")
#: The largest experiment file read, bytes (88.8 s at 500 Hz is 4.5 MB).
MAX_BYTES = 512 * 1024**2
#: The travel between the Aero 2's pitch stops, rad, where a header does not
#: state it (IO.md: 1.717 rad in the public recordings).
DEFAULT_TRAVEL = 1.717
#: A rotor whose speed stays below this share of the fastest rotor's never ran
#: (its sensor reads noise).
STILL = 0.01


@dataclass(frozen=True)
class Column:
    """Where one of heli's signals is in a CSV file, and how it maps:
    ``value = sign * column * scale + offset``."""

    name: str
    scale: float = 1.0
    sign: float = 1.0
    offset: float = 0.0

    def apply(self, values: np.ndarray) -> np.ndarray:
        return self.sign * values * self.scale + self.offset


#: The columns of an Aero 2 recording (``step_8V_pitch.csv``'s header): the
#: voltages are commanded set-points, the currents in A, the angles in rad
#: from where the run started, the speeds in an undocumented unit.
AERO2_CSV: dict[str, Column] = {
    "t": Column("time"), "u0": Column("m0_voltage"), "u1": Column("m1_voltage"),
    "current0": Column("m0_current"), "current1": Column("m1_current"),
    "pitch": Column("pitch", sign=-1.0), "yaw": Column("yaw"),
    "speed0": Column("m0_speed"), "speed1": Column("m1_speed"),
}
_TRAVEL = re.compile(r"travel is (\d+(?:\.\d+)?) rad")


def _header_and_rows(path: str | os.PathLike) -> tuple[str, list[str], np.ndarray]:
    """The file's ``#`` comment lines, its column names and its numbers."""
    regular_file(path, "experiment CSV", MAX_BYTES)
    with reading(path, "experiment CSV"):
        if os.fspath(path).endswith(".gz"):
            with gzip.open(path, "rb") as g:
                raw = g.read(MAX_BYTES + 1)  # a small file may unpack to a huge one
            if len(raw) > MAX_BYTES:
                raise FileError(path, f"{os.fspath(path)!r} unpacks to more than {MAX_BYTES} bytes")
            text = raw.decode()
        else:
            with open(path, newline="") as f:
                text = f.read()
    lines = text.splitlines()
    notes = "\n".join(line[1:].strip() for line in lines if line.startswith("#"))
    body = [line for line in lines if line.strip() and not line.startswith("#")]
    if len(body) < 4:
        raise FileError(path, f"{os.fspath(path)!r}: not an experiment CSV: a header row and at least 3 "
                        "rows of numbers are needed")
    names = [n.strip() for n in next(csv.reader([body[0]]))]
    try:
        data = np.loadtxt(io.StringIO("\n".join(body[1:])), delimiter=",", ndmin=2)
    except ValueError as e:
        raise FileError(path, f"{os.fspath(path)!r}: not an experiment CSV: {e}") from None
    if data.shape[1] != len(names):
        raise FileError(path, f"{os.fspath(path)!r}: {data.shape[1]} numbers per row under {len(names)} "
                        "column names")
    return notes, names, data


def _travel(notes: str, found: list[str]) -> float:
    """The pitch travel the header states (or the Aero 2's), noted."""
    m = _TRAVEL.search(notes)
    travel = float(m.group(1)) if m else DEFAULT_TRAVEL
    found.append(f"pitch: the encoder's zero is the stop the body starts on; travel {travel:g} rad "
                 f"({'from the header' if m else 'not in the header: the Aero 2 default'}), so level is "
                 f"at {travel / 2:g} rad from it and the stops at +-{travel / 2:g} rad; positive is where "
                 "rotor 0 lifts the body")
    return travel


def read_csv(path: str | os.PathLike, fmt: str = "aero2-csv",
             mapping: Mapping[str, Any] | None = None, speed_unit: float | None = None) -> Experiment:
    """An experiment from a CSV file with named columns (module docstring).
    ``mapping`` overrides entries of the format's: each of ``t``, ``u0``,
    ``u1``, ``pitch``, ``yaw``, ``speed0``, ``speed1``, ``current0``,
    ``current1`` maps to a column name or to a table ``{name, scale, sign,
    offset}``; a signal mapped to None is absent. ``speed_unit``: rad/s per
    unit of the speed columns, when known (else the fit identifies it)."""
    notes_text, names, data = _header_and_rows(path)
    notes: list[str] = []
    travel = _travel(notes_text, notes)
    chosen: dict[str, Column | None] = {**AERO2_CSV, "pitch": Column("pitch", sign=-1.0, offset=-travel / 2)}
    for key, spec in (mapping or {}).items():
        if key not in AERO2_CSV:
            raise ConfigError(f"mapping.{key}", spec, f"mapping key {key!r} must be one of {list(AERO2_CSV)}")
        chosen[key] = _column(key, spec)
    columns = {k: c for k, c in chosen.items() if c is not None}
    for key in ("t", "u0"):
        if key not in columns:
            raise ConfigError(f"mapping.{key}", None, f"{os.fspath(path)!r}: no column for {key!r}")
    missing = [c.name for c in columns.values() if c.name not in names]
    if missing:
        raise FileError(path, f"{os.fspath(path)!r}: missing columns {missing}; the file has {names}")
    col = {k: c.apply(data[:, names.index(c.name)]) for k, c in columns.items()}
    bad = [k for k, v in col.items() if not np.isfinite(v).all()]
    if bad:
        row = int(np.argwhere(~np.isfinite(col[bad[0]]))[0][0])
        raise FileError(path, f"{os.fspath(path)!r}: column {columns[bad[0]].name!r} is not a number at data "
                        f"row {row}")
    stops = {"stops.lower": -travel / 2, "stops.upper": travel / 2} if "pitch" in columns else {}
    return _experiment(os.path.basename(os.fspath(path)), col, notes, speed_unit, stops)


def _column(key: str, spec: Any) -> Column | None:
    if spec is None or isinstance(spec, Column):
        return spec
    if isinstance(spec, str):
        return Column(spec)
    if isinstance(spec, Mapping) and isinstance(spec.get("name"), str):
        extra = set(spec) - {"name", "scale", "sign", "offset"}
        values = {k: spec[k] for k in ("scale", "sign", "offset") if k in spec}
        if extra or not all(isinstance(v, (int, float)) and math.isfinite(v) for v in values.values()):
            raise ConfigError(f"mapping.{key}", spec, f"mapping.{key} must be a column name or a table of "
                              "name (a string) and finite scale, sign, offset")
        return Column(spec["name"], **{k: float(v) for k, v in values.items()})
    raise ConfigError(f"mapping.{key}", spec, f"mapping.{key} must be a column name or a table, got {spec!r}")


def _experiment(name: str, col: dict[str, np.ndarray], notes: list[str],
                speed_unit: float | None, plant: dict[str, float] | None = None) -> Experiment:
    """The experiment of mapped columns: rotors that never ran get 0 V, a
    yaw that never moved marks the 1-DOF configuration."""
    n = len(col["t"])
    u = np.column_stack([col.get("u0", np.zeros(n)), col.get("u1", np.zeros(n))])
    fastest = max((float(np.abs(col[k]).max()) for k in ("speed0", "speed1") if k in col), default=0.0)
    for j in (0, 1):
        speed = col.get(f"speed{j}")
        if speed is not None and np.all(np.abs(speed) <= STILL * fastest) and np.any(u[:, j] != 0):
            notes.append(f"rotor {j}: its speed never left 0 while its set-point was {u[0, j]:g} V: it "
                         "never ran, so its voltage is taken as 0")
            u[:, j] = 0.0
    measured: dict[str, np.ndarray] = {}
    for key in ("pitch", "yaw"):
        if key in col:
            measured[key] = col[key]
    for key in ("speed", "current"):
        pair = [col.get(f"{key}{j}") for j in (0, 1)]
        if any(p is not None for p in pair):
            measured[key] = np.column_stack([p if p is not None else np.full(n, np.nan) for p in pair])
    yaw_locked = "yaw" in col and bool(np.all(col["yaw"] == col["yaw"][0]))
    if yaw_locked:
        notes.append("yaw: it never moved: the 1-DOF configuration (yaw locked)")
    if speed_unit is None and "speed" in measured:
        notes.append("speed: the file does not document its unit: the fit identifies it (rad/s per unit)")
    return Experiment(name, col["t"], u, measured, yaw_locked, speed_unit, tuple(notes), dict(plant or {}))


def read_helilog(path: str | os.PathLike) -> Experiment:
    """An experiment from a log of ``heli run``: the voltages written to the
    rotors (``u_applied``), the healthy measured angles, the tachometers'
    speeds (rad/s) and the currents."""
    from ..realtime.log import load_log

    log = load_log(path)
    s = log.signals
    if len(s["t"]) < 3:
        raise FileError(path, f"{os.fspath(path)!r}: the log holds {len(s['t'])} samples, too few to identify from")
    col = {"t": s["t"], "u0": s["u_applied_pitch"], "u1": s["u_applied_yaw"], "pitch": s["theta"],
           "yaw": s["psi"], "current0": s["current_0"], "current1": s["current_1"],
           "speed0": s["rotor_speed_0"], "speed1": s["rotor_speed_1"]}
    col = {k: v for k, v in col.items() if not (k.startswith(("speed", "current")) and np.isnan(v).all())}
    notes = [f"heli log of {log.scenario.name or 'a scenario'} on {log.meta['backend']['name']}"]
    counts = log.meta.get("backend", {}).get("encoder_counts_per_rev")
    resolution = 2 * math.pi / counts[0] if isinstance(counts, list) and counts and counts[0] > 0 else None
    if resolution is None:
        from .metrics import quantum

        resolution = quantum(col["pitch"])  # before the resampling blurs the counts
    col = _resampled(col, float(log.meta["rate_hz"]), notes)
    if not log.intact:
        notes.append("the log is torn (no end record, or frames skipped): what it holds is used")
    return dataclasses.replace(_experiment(os.path.basename(os.fspath(path)), col, notes, 1.0),
                               resolution=resolution)


def _resampled(col: dict[str, np.ndarray], rate: float, notes: list[str]) -> dict[str, np.ndarray]:
    """A log's rows on the uniform grid of its rate (a real-time loop samples
    with jitter, and a late period is late): the readings interpolated
    linearly in time, the voltage the rotors held (the last write before
    each instant)."""
    t = col["t"] - col["t"][0]
    grid = np.arange(0.0, t[-1] + 0.5 / rate, 1.0 / rate)
    grid = grid[grid <= t[-1]]
    jitter = float(np.max(np.abs(np.diff(t) - 1.0 / rate))) if len(t) > 1 else 0.0
    notes.append(f"resampled from the loop's sample times (largest jitter {jitter * 1e6:.0f} us) onto a "
                 f"uniform grid at {rate:g} Hz: the readings linearly, the voltage held")
    held = np.clip(np.searchsorted(t, grid, side="right") - 1, 0, len(t) - 1)
    return {"t": grid, **{k: v[held] if k.startswith("u") else np.interp(grid, t, v)
                          for k, v in col.items() if k != "t"}}


def read_experiment(path: str | os.PathLike, fmt: str | None = None, **options: Any) -> Experiment:
    """An experiment from ``path`` (or the name of one of the shipped
    :data:`RECORDINGS`) in format ``fmt`` (:data:`FORMATS`; by default from
    the suffix: ``.helilog`` or ``aero2-csv``; a CSV may be gzipped).

    Parameters
    ----------
    path : str or os.PathLike
        The file, or a name of :data:`RECORDINGS`.
    fmt : str, optional
        One of :data:`FORMATS`; by default from the suffix.
    **options
        The CSV reader's options (a helilog takes none).

    Returns
    -------
    Experiment
        The inputs, what was measured and what the file says of the machine.

    Raises
    ------
    ConfigError
        An unknown format, or options for a helilog.
    FileError
        The file cannot be read as that format.
    """
    path = RECORDINGS.get(os.fspath(path), path)
    fmt = fmt or ("helilog" if os.fspath(path).endswith(".helilog") else "aero2-csv")
    if fmt not in FORMATS:
        raise ConfigError("format", fmt, f"format must be one of {', '.join(FORMATS)}, got {fmt!r}")
    if fmt == "helilog":
        if options:
            raise ConfigError("format", fmt, f"a helilog takes no options, got {sorted(options)}")
        return read_helilog(path)
    return read_csv(path, fmt, **options)
