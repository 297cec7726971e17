"""The run log's writer: rows streamed to disk while the loop runs
(:mod:`heli.realtime.frames` says the bytes; :mod:`heli.realtime.log` reads them).

Each frame goes to the file in one ``os.write``: once written it is in the
kernel's page cache and survives the death of the process. Rows are buffered
for at most ``flush_interval`` (0.1 s) of samples, so a kill loses at most
that.

A write that fails is a :class:`~heli.errors.FileError` naming the log and
the cause, never a raw OSError, and never leaves a torn frame: the file is cut
back to the end of the last whole frame. The writer then writes nothing more
but the end record, in :meth:`LogWriter.close`, which never raises (the
loop's safe stop calls it; the failure is :attr:`LogWriter.failure`). When
the write failed for lack of room (a full disk or quota, a file-size limit)
the last whole data frame is dropped to make room for the end record, which
says that the log was cut, why, and how many rows were lost: such a log
reads as a run that ended in an error, not as one that was killed. A log is
never overwritten unless asked (``overwrite``, ``heli run --force``):
:func:`check_log_path` says why a path cannot take a new log.
"""

from __future__ import annotations

import contextlib
import errno
import json
import math
import os
import stat
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import FileError
from ..io.atomic import file_kind
from .frames import COLUMNS, DATA, END, FLUSH_INTERVAL, HEADER, MAGIC, frame

__all__ = ["LogWriter", "check_log_path", "NO_ROOM"]

#: The errors that say the file has no room for more (the last data frame is
#: given up for the end record).
NO_ROOM = frozenset({errno.ENOSPC, errno.EFBIG, errno.EDQUOT})


def check_log_path(path: str | os.PathLike, overwrite: bool = False) -> None:
    """FileError unless ``path`` can take a new log: its directory exists,
    it is not a directory, and it is not a file already (unless ``overwrite``)."""
    p = Path(path)
    try:
        mode: int | None = os.stat(p).st_mode
    except OSError:
        mode = None
    if mode is not None and not stat.S_ISREG(mode):
        problem = f"is {file_kind(mode)}, not a regular file: a log is a file heli reads back"
    elif mode is not None and not overwrite:
        problem = ("already exists: refusing to overwrite it (heli run --force, or "
                   "overwrite_log=True, replaces it)")
    elif not p.parent.is_dir():
        problem = f"cannot be created: its directory {str(p.parent)!r} does not exist"
    else:
        return
    raise FileError(p, f"log {str(p)!r} {problem}")


def _cause(e: OSError) -> str:
    return e.strerror or str(e) or type(e).__name__


class LogWriter:
    """Streams rows (tuples in :data:`COLUMNS` order) to ``path``; the rows of
    one frame span less than ``flush_interval`` s including the period that
    follows them. ``close(end)`` writes the end record (idempotent, never
    raises). An existing file is a FileError unless ``overwrite``; so is a
    failed write (module docstring), also kept as :attr:`failure`."""

    def __init__(self, path: str | os.PathLike, header: dict[str, Any], rate_hz: float,
                 flush_interval: float = FLUSH_INTERVAL, overwrite: bool = False) -> None:
        check_log_path(path, overwrite)
        self.path = os.fspath(path)
        self._period = 1.0 / rate_hz
        self._span = flush_interval - self._period  # buffered rows + the next period <= interval
        capacity = max(1, math.floor(flush_interval * rate_hz + 1e-9))
        self._rows = np.empty((capacity, len(COLUMNS)), dtype="<f8")
        self._n = 0
        self._t_first = 0.0
        #: The first failed write, as a FileError (None while every write succeeded).
        self.failure: FileError | None = None
        self._errno: int | None = None
        self._end = 0                           # bytes of whole frames in the file
        self._last_data: tuple[int, int] | None = None  # (offset, rows) of the last data frame
        self._lost = 0                          # rows not in the file
        # O_EXCL: a file created since the check is not overwritten either;
        # O_NONBLOCK: a FIFO put there since the check fails instead of blocking
        flags = os.O_WRONLY | os.O_CREAT | os.O_NONBLOCK | (os.O_TRUNC if overwrite else os.O_EXCL)
        try:
            self._fd: int | None = os.open(self.path, flags, 0o644)
        except OSError as e:
            raise FileError(self.path, f"log {self.path!r} cannot be created: {e.strerror}") from e
        mode = os.fstat(self._fd).st_mode
        if not stat.S_ISREG(mode):
            os.close(self._fd)
            self._fd = None
            raise FileError(self.path, f"log {self.path!r} is {file_kind(mode)}, not a regular file")
        os.set_blocking(self._fd, True)
        head = json.dumps({**header, "columns": list(COLUMNS), "flush_interval": flush_interval},
                          allow_nan=False).encode()
        try:
            self._write(MAGIC + frame(HEADER, head))
        except FileError:
            os.close(self._fd)
            self._fd = None
            with contextlib.suppress(OSError):
                os.unlink(self.path)  # a log without its header is no log: nothing of it is kept
            raise

    def _write(self, data: bytes) -> None:
        """Write whole frames at the end of the file, or cut it back to the
        last whole frame and raise the failure as a FileError."""
        assert self._fd is not None
        view = memoryview(data)
        try:
            while view:
                view = view[os.write(self._fd, view):]
        except OSError as e:
            self._errno = e.errno
            self.failure = FileError(self.path, f"log {self.path!r}: cannot write: {_cause(e)}")
            self._cut(self._end)
            raise self.failure from e
        self._end += len(data)

    def _cut(self, offset: int) -> None:
        """The file cut back to ``offset`` bytes (a torn frame, or a frame given up)."""
        assert self._fd is not None
        try:
            os.ftruncate(self._fd, offset)
            os.lseek(self._fd, offset, os.SEEK_SET)
            self._end = offset
        except OSError:  # the file stays as it is: the reader stops at the torn frame
            pass

    def append(self, row: tuple[float, ...]) -> None:
        if self.failure is not None:
            raise self.failure
        if self._n == 0:
            self._t_first = row[0]
        self._rows[self._n] = row
        self._n += 1
        if self._n == len(self._rows) or row[0] - self._t_first >= self._span - 1e-12:
            self.flush()

    def flush(self) -> None:
        if self._n and self._fd is not None and self.failure is None:
            n, self._n = self._n, 0
            start = self._end
            try:
                self._write(frame(DATA, self._rows[:n].tobytes()))
            except FileError:
                self._lost += n
                raise
            self._last_data = (start, n)

    def close(self, end: dict[str, Any]) -> None:
        """Write what is buffered, then the end record ``end``, and close the
        file. Never raises: a failure is kept in :attr:`failure`, and the end
        record tells it (module docstring)."""
        if self._fd is None:
            return
        try:
            try:
                self.flush()
            except FileError:
                pass
            if self.failure is not None:
                end = self._cut_end(end)
            try:
                self._write(frame(END, json.dumps(end, default=str).encode()))
                os.fsync(self._fd)
            except FileError:
                pass
            except OSError as e:
                self.failure = self.failure or FileError(self.path, f"log {self.path!r}: cannot write: "
                                                         f"{_cause(e)}")
        finally:
            self._lost += self._n
            os.close(self._fd)
            self._fd = None

    def _cut_end(self, end: dict[str, Any]) -> dict[str, Any]:
        """The end record of a log whose writes failed: room made for it if
        there was none (the last data frame given up), and the cut told."""
        if self._errno in NO_ROOM and self._last_data is not None:
            offset, rows = self._last_data
            self._cut(offset)
            self._lost += rows
            self._last_data = None
        assert self.failure is not None
        told: dict[str, Any] = {"log_cut": {"why": self.failure.message, "rows_lost": self._lost + self._n}}
        if end.get("error") is None:  # the log's failure is what ended the run
            told |= {"reason": "error", "error": f"FileError: {self.failure}"}
        return {**end, **told}
