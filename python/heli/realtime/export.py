"""A run log as a table in a common format: ``heli log export run.helilog
--to parquet|csv|mat`` (:func:`export_log`).

Every format holds the log's rows as :func:`heli.realtime.read_log` reads
them, one column per logged signal (:data:`heli.realtime.log.COLUMNS`),
float64, bit for bit:

- **Parquet** (pyarrow, ``[data]`` extra): the columns, each with its
  ``units`` in the field metadata; the schema metadata holds the log's
  header (``heli.header``) and end record (``heli.end``, ``null`` for a
  run that was killed) as JSON text and ``heli.intact``.
- **CSV**: a header line of column names, then one line per period, each
  number in 17 significant digits (so it reads back exactly); no metadata.
- **MAT** (MATLAB 5 format through ``scipy.io.savemat``, ``[mat]``
  extra): one variable per column (an n x 1 double), ``units`` (a struct
  of the columns' units), ``header`` and ``end`` (JSON text), ``intact``.

A log that ends in an incomplete frame (a killed run) exports the rows
before it, with a warning on the ``heli`` logger. Every file is written whole or not at all (:mod:`heli.io.atomic`).
"""

from __future__ import annotations

import json
import logging
import os
from pathlib import Path

import numpy as np

from ..io.atomic import atomic_open, atomic_path, check_target
from ..errors import ConfigError, FileError
from ..io.extras import require
from ..run.units import column_unit
from .log import MAGIC, read_log

__all__ = ["FORMATS", "export_log"]

logger = logging.getLogger(__name__)

#: format -> (file suffix, extra, the modules it needs).
FORMATS: dict[str, tuple[str, str, tuple[str, ...]]] = {
    "parquet": (".parquet", "data", ("pyarrow", "pyarrow.parquet")),
    "csv": (".csv", "", ()),
    "mat": (".mat", "mat", ("scipy.io",)),
}


def _parquet(out: Path, columns: list[str], rows: np.ndarray, meta: dict[str, str]) -> None:
    import pyarrow as pa
    import pyarrow.parquet as pq

    fields = [pa.field(c, pa.float64(), metadata={"units": column_unit(c)}) for c in columns]
    table = pa.Table.from_arrays([pa.array(rows[:, k]) for k in range(len(columns))],
                                 schema=pa.schema(fields, metadata=meta))
    with atomic_path(out) as tmp:
        pq.write_table(table, tmp)


def _csv(out: Path, columns: list[str], rows: np.ndarray) -> None:
    with atomic_open(out, "w", newline="") as f:
        f.write(",".join(columns) + "\n")
        np.savetxt(f, rows, fmt="%.17g", delimiter=",")


def _mat(out: Path, columns: list[str], rows: np.ndarray, meta: dict[str, str]) -> None:
    import scipy.io

    variables: dict[str, object] = {c: rows[:, [k]] for k, c in enumerate(columns)}
    variables["units"] = {c: column_unit(c) for c in columns}
    variables.update({"header": meta["heli.header"], "end": meta["heli.end"],
                      "intact": meta["heli.intact"] == "true"})
    with atomic_open(out, "wb") as f:
        scipy.io.savemat(f, variables, do_compression=True, oned_as="column")


def _is_log(path: Path) -> bool:
    """Whether ``path`` is a file that starts as a run log does."""
    try:
        with open(path, "rb") as f:
            return f.read(len(MAGIC)) == MAGIC
    except OSError:
        return False


def export_log(path: str | os.PathLike, to: str, out: str | os.PathLike | None = None,
               force: bool = False) -> Path:
    """Write the rows of the log ``path`` as ``to`` ("parquet", "csv" or
    "mat") to ``out`` (default: the log's path with the format's suffix) and
    return that path. A missing module is a MissingDependencyError naming
    the extra, before the log is read; an unreadable log a FileError; so is
    an ``out`` that is a run log already, unless ``force`` (``heli log export
    --force``), as ``heli run`` never overwrites a log unasked.

    Parameters
    ----------
    path : str or os.PathLike
        The run log.
    to : {"parquet", "csv", "mat"}
        The format.
    out : str or os.PathLike, optional
        The output; by default the log's path with the format's suffix.
    force : bool, optional
        Replace an ``out`` that is a run log.

    Returns
    -------
    pathlib.Path
        The file written.

    Raises
    ------
    ConfigError
        An unknown format.
    MissingDependencyError
        pyarrow (``[data]``) or scipy (``[mat]``) is not installed.
    FileError
        The log cannot be read, or ``out`` is the log or another log.
    """
    if to not in FORMATS:
        raise ConfigError("to", to, f"--to must be one of {', '.join(FORMATS)}, got {to!r}")
    suffix, extra, modules = FORMATS[to]
    if modules:
        require(f"heli log export --to {to}", extra, *modules)
    source = Path(path)
    target = source.with_suffix(suffix) if out is None else Path(out)
    check_target(target)  # a path that cannot take the output: a FileError, before the log is read
    if target.resolve() == source.resolve():
        raise FileError(target, f"{str(target)!r} is the log itself: refusing to overwrite it")
    if not force and target.is_file() and _is_log(target):
        raise FileError(target, f"{str(target)!r} is a run log: refusing to overwrite it "
                        "(heli log export --force, or force=True, replaces it)")
    header, rows, end, intact = read_log(source)
    columns = list(header["columns"])
    if to == "mat":
        bad = [c for c in columns if not c.isidentifier() or len(c) > 63]
        if bad:
            raise FileError(source, f"{str(source)!r}: columns {', '.join(bad)} are not MATLAB names")
    meta = {"heli.header": json.dumps(header), "heli.end": json.dumps(end),
            "heli.intact": "true" if intact else "false"}
    if to == "parquet":
        _parquet(target, columns, rows, meta)
    elif to == "csv":
        _csv(target, columns, rows)
    else:
        _mat(target, columns, rows, meta)
    logger.info("exported %d rows of %s to %s", len(rows), source, target)
    if not intact:
        logger.warning("%s ends in an incomplete or skipped frame (a killed run?): exported the %d rows "
                       "read before it", source, len(rows))
    return target
