"""The run log: streamed to disk while the loop runs, readable after any
ending, ``kill -9`` included; :func:`load_log` turns it into a
:class:`heli.Result`-compatible :class:`RealtimeResult`.

Format (``docs/realtime.md``, "The log")::

    b"HELILOG\\x01"                          8 bytes: magic and format version 1
    frame*                                  until the end of the file
    frame = kind (1 byte) | length (uint32 LE) | crc32 of payload (uint32 LE) | payload
      kind b"H": JSON header (columns, scenario, rate, backend, truth source, ...), first
      kind b"D": float64 LE rows, len(columns) values each, row-major
      kind b"E": JSON end record (reason, error, periods, ...), last; absent if killed

The writer (:mod:`heli.realtime.writer`) sends each frame in one
``os.write``, rows buffered for at most ``flush_interval`` (0.1 s), so a kill
loses at most that; a failed write is a FileError and the end record says
how the log was cut. A reader stops at the first incomplete or corrupt frame (length or
CRC); a whole frame whose contents make no sense (a CRC-valid frame of bad
JSON, rows of the wrong width, or a value that is not finite where the loop's
guards make every value finite) is skipped and counted. The header's column
names are names (letters, digits, '_'), so every export keeps them as they are.
A log larger than :data:`MAX_LOG_BYTES` or not a regular file is a
FileError before anything is read.

A log is never overwritten unless asked (``overwrite``, ``heli run
--force``): :func:`check_log_path` says why a path cannot take a new log."""

from __future__ import annotations

import math
import os
import re
import zlib
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..config import Scenario
from ..errors import FileError
from ..io.loading import parse_json, reading, regular_file
from ..run.result import Result
from .frames import COLUMNS, DATA, END, FLUSH_INTERVAL, FRAME as _FRAME, HEADER, MAGIC
from .metrics import null_if_diverged, run_metrics, timing_stats
from .writer import LogWriter, check_log_path

__all__ = ["COLUMNS", "MAGIC", "FLUSH_INTERVAL", "LogWriter", "check_log_path", "read_log", "load_log",
           "RealtimeResult"]

#: The columns :func:`load_log` reads, which a header must list.
_NEEDED = frozenset(COLUMNS) - {"rotor_speed_0", "rotor_speed_1"}  # logs before them lack them


#: The largest log :func:`read_log` reads, bytes (an hour at 500 Hz is 0.4 GB).
MAX_LOG_BYTES = 4 * 1024**3
#: A column name: an ASCII identifier that CSV, Parquet and MATLAB all keep
#: as it is (no comma, quote or line break; a letter first; at most 63).
_COLUMN = re.compile(r"[A-Za-z][A-Za-z0-9_]{0,62}")
#: Columns a backend may lack (NaN throughout, :class:`heli.hardware.Reading`);
#: every other logged value is finite, as the loop's guards make it.
_MAY_BE_NAN = ("rotor_speed_0", "rotor_speed_1")


def _header(path: str, payload: bytes) -> dict:
    """The header frame's JSON, checked for what reading the rows needs."""
    header = parse_json(payload, path, "the header frame")
    columns = header.get("columns") if isinstance(header, dict) else None
    if not (isinstance(columns, list) and columns and all(isinstance(c, str) for c in columns)
            and len(set(columns)) == len(columns)):
        raise FileError(path, f"{path!r}: the header has no list of distinct column names")
    bad = [c for c in columns if not _COLUMN.fullmatch(c)]
    if bad:
        raise FileError(path, f"{path!r}: the header's column names {', '.join(map(repr, bad[:5]))} are "
                        "not names (ASCII letters, digits and '_', a letter first, at most 63)")
    missing = sorted(_NEEDED - set(columns))
    if missing:
        raise FileError(path, f"{path!r}: the header lacks the columns {', '.join(missing)}")
    return header


def _rows_make_sense(payload: bytes, columns: list[str]) -> bool:
    """Whether a data frame's rows are all finite (NaN allowed where a backend
    may lack the signal)."""
    rows = np.frombuffer(payload, dtype="<f8").reshape(-1, len(columns))
    finite = np.isfinite(rows)
    if finite.all():
        return True
    lacking = [k for k, c in enumerate(columns) if c in _MAY_BE_NAN]
    finite[:, lacking] |= np.isnan(rows[:, lacking])
    return bool(finite.all())


def _end(payload: bytes) -> dict | None:
    """The end record, or None if it makes no sense (the frame is skipped)."""
    try:
        end = parse_json(payload, "", "the end record")
    except FileError:
        return None
    if not (isinstance(end, dict) and isinstance(end.get("reason"), str)):
        return None
    t = end.get("t_diverged")
    ok = t is None or (isinstance(t, (int, float)) and not isinstance(t, bool) and math.isfinite(t))
    return end if ok else None


def _scan(path: str | os.PathLike) -> tuple[dict, np.ndarray, dict | None, bool, int]:
    """(header, rows, end, intact, frames skipped): see :func:`read_log`."""
    name = os.fspath(path)
    regular_file(name, "heli log", MAX_LOG_BYTES)
    with reading(name, "heli log"), open(name, "rb") as f:
        data = f.read(MAX_LOG_BYTES + 1)
    if not data.startswith(MAGIC):
        raise FileError(name, f"{name!r} is not a heli log: it does not start with {MAGIC!r}")
    pos, header, end, chunks, intact, skipped = len(MAGIC), None, None, [], True, 0
    while pos < len(data):
        if pos + _FRAME.size > len(data):
            intact = False
            break
        kind, length, crc = _FRAME.unpack_from(data, pos)
        payload = data[pos + _FRAME.size: pos + _FRAME.size + length]
        if len(payload) < length or zlib.crc32(payload) != crc:
            intact = False
            break
        pos += _FRAME.size + length
        if header is None:
            if kind != HEADER:
                raise FileError(name, f"{name!r}: the first frame is {kind!r}, not the header")
            header = _header(name, payload)
            width = len(header["columns"])
        elif kind == DATA and length % (8 * width) == 0 and _rows_make_sense(payload, header["columns"]):
            chunks.append(payload)
        elif kind == END and end is None and (record := _end(payload)) is not None:
            end = record
        else:  # a second header or end record, rows of another width or not finite, an unknown kind
            skipped += 1
    if header is None:
        raise FileError(name, f"{name!r}: the log has no complete header")
    rows = np.frombuffer(b"".join(chunks), dtype="<f8").reshape(-1, width)
    return header, rows, end, intact and not skipped, skipped


def read_log(path: str | os.PathLike) -> tuple[dict, np.ndarray, dict | None, bool]:
    """The raw contents of a run log.

    Parameters
    ----------
    path : str or os.PathLike
        A log written by :func:`heli.realtime.run`, complete or not.

    Returns
    -------
    header : dict
        The log's header: the scenario, the columns, the rate, ...
    rows : numpy.ndarray, shape (n, len(columns))
        One row per period.
    end : dict or None
        The end record, or None (the process was killed).
    intact : bool
        False when the file ends in an incomplete or corrupt frame (the rows
        before it are returned) or when a whole frame was skipped for
        contents that make no sense (:attr:`RealtimeResult.skipped_frames`
        counts them).

    Raises
    ------
    FileError
        A file that is not a log, or whose header is unreadable.
    """
    return _scan(path)[:4]


@dataclass(frozen=True, eq=False)
class RealtimeResult(Result):
    """A :class:`heli.Result` from a real-time log (same arrays and metrics),
    plus ``timing`` (see :func:`heli.realtime.metrics.timing_stats`), the log's
    header ``meta``, its ``end`` record (None if the process was killed) and
    ``signals``: every logged column by name (currents, start_error, ...).

    ``x`` is the healthy measurement (quantised angles and measured rates),
    not the unknown true state: observer errors are against it."""

    timing: dict[str, Any] = field(default_factory=dict)
    meta: dict[str, Any] = field(default_factory=dict)
    end: dict[str, Any] | None = None
    signals: dict[str, np.ndarray] = field(default_factory=dict)
    intact: bool = True
    #: Whole frames skipped for contents that make no sense (see :func:`read_log`).
    skipped_frames: int = 0

    @property
    def reason(self) -> str:
        """How the run ended: "completed", "interrupted", "terminated", "error",
        "diverged", or "incomplete" (no end record: the process was killed)."""
        return self.end["reason"] if self.end else "incomplete"


def load_log(path: str | os.PathLike) -> RealtimeResult:
    """Read a log written by :func:`heli.realtime.run` (complete or not); every
    error is a HeliError naming the file.

    Parameters
    ----------
    path : str or os.PathLike
        The log (``.helilog``).

    Returns
    -------
    RealtimeResult
        A :class:`heli.Result` (the same arrays, metrics and plots) with the
        loop's timing, the header and the end record.

    Raises
    ------
    FileError
        The file is missing or not a run log.
    """
    header, rows, end, intact, skipped = _scan(path)
    col = {name: rows[:, i].copy() for i, name in enumerate(header["columns"])}

    def stack(*names: str) -> np.ndarray:
        return np.column_stack([col[n] for n in names]) if rows.size else np.empty((0, len(names)))

    rate = header.get("rate_hz")
    if not (isinstance(rate, (int, float)) and not isinstance(rate, bool) and math.isfinite(rate)
            and rate > 0):
        raise FileError(path, f"{os.fspath(path)!r}: the header's rate_hz must be a number > 0, "
                        f"got {rate!r}")
    with reading(path, "heli log"):
        scenario = Scenario.from_dict(header["scenario"])
    arrays = {
        "t": col["t"], "x": stack("theta", "psi", "theta_dot", "psi_dot"),
        "x_hat": stack("x_hat_theta", "x_hat_psi", "x_hat_theta_dot", "x_hat_psi_dot"),
        "x_d": stack("x_d_theta", "x_d_psi"), "u": stack("u_pitch", "u_yaw"),
        "u_applied": stack("u_applied_pitch", "u_applied_yaw"), "y_f": stack("y_f_theta", "y_f_psi"),
        "lambda_hat": col["lambda_hat"], "zeta_hat": col["zeta_hat"],
    }
    lam = scenario.fault.lambda_target()
    metrics = run_metrics(arrays["t"], arrays["x"], arrays["x_hat"], arrays["x_d"], arrays["u"],
                          arrays["u_applied"], arrays["lambda_hat"], tf=scenario.fault.Tf, lam=lam,
                          t_diverged=(end or {}).get("t_diverged"))
    timing = timing_stats(col["start_error"], col["compute_time"], col["work_time"], col["overrun"],
                          col["missed"], rate)
    return RealtimeResult(scenario=scenario, metrics=null_if_diverged(metrics), timing=timing,
                          meta=header, end=end, signals=col, intact=intact, skipped_frames=skipped,
                          **arrays)
