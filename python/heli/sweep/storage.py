"""Saving and loading sweep results: a DataFrame as Parquet, a Dataset as
NetCDF (``.nc``) or Zarr (``.zarr``), chosen by the path's suffix.

NetCDF is NetCDF-4, written and read with h5netcdf; Zarr is written without
consolidated metadata, which the Zarr 3 format does not define. Every
module a format needs is in the ``[sweep]`` extra; a missing one is a
:class:`heli.errors.MissingDependencyError` naming it
(:func:`require_format`, which ``heli sweep`` calls before running). Every
file is written whole or not at all (:mod:`heli.io.atomic`).

A Parquet table's columns carry their units (``units`` in each field's
metadata, UDUNITS spelling, :func:`heli.sweep.table.column_units`), as an
exported run log's do.

Parquet has no checksum of its own by default, so a flipped bit could load
as a different number. heli writes page checksums (which the reader
verifies) and, in the file's metadata, a SHA-256 digest of the whole table
(column names, types, values and ``DataFrame.attrs``), checked on load: a
damaged table is a :class:`heli.FileError`, never different data.

What is loaded is checked against what heli writes (:mod:`heli.sweep.schema`)
before it is returned, and its size before it is read: a file over
:data:`MAX_SWEEP_BYTES` (or a NetCDF or Zarr store declaring more), a column
of an extension type, a Parquet without heli's digest or a store without the
sweep's description (a file heli did not write), a status or metrics that are
not heli's, all are FileErrors. ``load(path, foreign=True)`` reads a table
heli did not write (still bounded, still without extension types).
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path
from typing import TYPE_CHECKING, Final

import numpy as np

from ..io.atomic import atomic_path
from ..errors import ConfigError
from ..io.extras import require
from ..errors import FileError
from ..io.loading import reading, regular_file
from .schema import arrow_problem, frame_problem

if TYPE_CHECKING:  # the [sweep] extra's, imported only when used
    import pandas
    import xarray

__all__ = ["save", "load", "format_of", "require_format", "NETCDF_ENGINE"]

#: The engine of every NetCDF file (NetCDF-4, which has 64-bit integers).
NETCDF_ENGINE: Final = "h5netcdf"
#: The modules reading or writing each format needs (all in the [sweep] extra).
_MODULES = {"parquet": ("pandas", "pyarrow"), "netcdf": ("pandas", "xarray", NETCDF_ENGINE, "h5py"),
            "zarr": ("pandas", "xarray", "zarr")}
#: Parquet metadata keys: the table's digest, and where pandas keeps DataFrame.attrs.
_DIGEST = b"heli.sha256"
_ATTRS = b"PANDAS_ATTRS"
#: The most a results file may be, on disk and once read into memory, bytes.
MAX_SWEEP_BYTES = 4 * 1024**3
#: What a foreign file's refusal tells.
_FOREIGN = "heli.sweep.load(path, foreign=True) reads it anyway"


def _digest(frame) -> bytes:
    """SHA-256 of a DataFrame's column names, types, values and attrs."""
    h = hashlib.sha256(json.dumps(frame.attrs, sort_keys=True, default=str).encode())
    for name in frame.columns:
        column = frame[name]
        h.update(f"\0{name}\0{column.dtype}\0".encode())
        if column.dtype.kind in "biufcM":
            h.update(np.ascontiguousarray(column.to_numpy()).tobytes())
        else:
            h.update("\0".join(map(str, column.tolist())).encode())
    return h.hexdigest().encode()


def _save_parquet(frame, tmp) -> None:
    import pyarrow as pa
    import pyarrow.parquet as pq

    from .table import column_units

    table = pa.Table.from_pandas(frame, preserve_index=False)
    meta = {**(table.schema.metadata or {}), _DIGEST: _digest(frame)}
    if frame.attrs:
        meta[_ATTRS] = json.dumps(frame.attrs).encode()
    units = column_units(frame)  # per column, as the log export writes them (heli.realtime.export)
    fields = [f.with_metadata({**(f.metadata or {}), b"units": units[f.name].encode()}) for f in table.schema]
    table = pa.Table.from_arrays(table.columns, schema=pa.schema(fields, metadata=meta))
    pq.write_table(table, tmp, write_page_checksum=True)


def _load_parquet(path: Path, foreign: bool):
    import pyarrow.parquet as pq

    regular_file(path, "results file", MAX_SWEEP_BYTES)
    schema = pq.read_schema(path)
    meta = schema.metadata or {}
    problem = arrow_problem(schema)
    if problem is None and _DIGEST not in meta and not foreign:
        problem = f"it has no digest, so heli did not write it ({_FOREIGN})"
    if problem is not None:
        raise FileError(path, f"{str(path)!r} is not a sweep table: {problem}")
    table = pq.read_table(path, page_checksum_verification=True)
    frame = table.to_pandas()
    if _ATTRS in meta:
        frame.attrs = json.loads(meta[_ATTRS])
    if _DIGEST in meta and meta[_DIGEST] != _digest(frame):
        raise ValueError("its contents do not match the digest written with them (the file is damaged)")
    return frame


def _open_store(path: Path, kind: str):
    """A NetCDF or Zarr store opened lazily, once checked to be what it should be."""
    import xarray as xr

    if kind == "zarr":
        if not path.is_dir():
            raise FileError(path, f"{str(path)!r} is not a Zarr store (a directory)")
        return xr.open_zarr(path, consolidated=False)
    regular_file(path, "results file", MAX_SWEEP_BYTES)
    return xr.open_dataset(path, engine=NETCDF_ENGINE)


def format_of(path: Path) -> str:
    suffix = path.suffix.lower()
    kinds = {".parquet": "parquet", ".pq": "parquet", ".nc": "netcdf", ".netcdf": "netcdf", ".zarr": "zarr"}
    if suffix not in kinds:
        raise ConfigError("path", str(path), f"sweep results go to .parquet, .nc or .zarr, got {str(path)!r}")
    return kinds[suffix]


def require_format(path: str | os.PathLike) -> str:
    """The format of ``path`` (:func:`format_of`), once the modules that read
    and write it are imported; a missing one is a MissingDependencyError
    naming it and the ``[sweep]`` extra."""
    kind = format_of(Path(path))
    require(f"sweep results as {kind}", "sweep", *_MODULES[kind])
    return kind


def save(result: pandas.DataFrame | xarray.Dataset, path: str | os.PathLike) -> None:
    """Write sweep results: a DataFrame to ``.parquet``, a Dataset to ``.nc``
    or ``.zarr`` (replaced if it exists); :func:`load` gives them back equal.

    Parameters
    ----------
    result : pandas.DataFrame or xarray.Dataset
        What :func:`heli.sweep.sweep` returned (or its rows, a subset in order).
    path : str or os.PathLike
        ``.parquet`` for a DataFrame (each column's unit in its field
        metadata), ``.nc`` or ``.zarr`` for a Dataset.

    Raises
    ------
    ConfigError
        The suffix does not fit ``result``, or ``result`` is not a table of
        sweep results (load would refuse it).
    MissingDependencyError
        A module the format needs is not installed (the ``[sweep]`` extra).
    FileError
        ``path`` cannot be written.
    """
    path = Path(path)
    kind = require_format(path)
    import pandas as pd

    if isinstance(result, pd.DataFrame):
        if kind != "parquet":
            raise ConfigError("path", str(path), f"a DataFrame of results is saved as .parquet, got {str(path)!r}")
        problem = frame_problem(result)  # what load checks, so that it loads what is saved
        if problem is not None:
            raise ConfigError("result", type(result).__name__, f"not a table of sweep results: {problem}")
        with atomic_path(path) as tmp:
            _save_parquet(result, tmp)
        return
    if kind == "parquet":
        raise ConfigError("path", str(path), "a Dataset of trajectories is saved as .nc or .zarr, "
                          f"got {str(path)!r}")
    if kind == "zarr":
        with atomic_path(path, directory=True) as tmp:
            result.to_zarr(tmp, mode="w", consolidated=False)
        return
    with atomic_path(path) as tmp:
        _save_netcdf(result, tmp)


def _save_netcdf(result, tmp) -> None:
    """Through memory, then one plain write: HDF5 left by a failed write of
    its own (a full disk, a file-size limit) crashes the interpreter as it
    exits; Python's write raises an OSError that the caller reports."""
    data = result.to_netcdf(engine=NETCDF_ENGINE)
    with open(tmp, "wb") as f:
        f.write(data)


def load(path: str | os.PathLike, *, foreign: bool = False) -> pandas.DataFrame | xarray.Dataset:
    """Read results written by :func:`save`: a DataFrame from Parquet, a Dataset
    (fully loaded into memory) from NetCDF or Zarr; a missing, damaged,
    oversized or foreign file, or one whose contents are not what heli writes,
    is a :class:`heli.FileError` naming it (module docstring).

    Parameters
    ----------
    path : str or os.PathLike
        A ``.parquet``, ``.nc`` or ``.zarr`` written by :func:`save`.
    foreign : bool, optional
        Read a table heli did not write, unchecked but for its size and types.

    Returns
    -------
    pandas.DataFrame or xarray.Dataset
        A DataFrame from Parquet, a Dataset (in memory) from NetCDF or Zarr.

    Raises
    ------
    FileError
        The file is missing, damaged, oversized or foreign.
    ConfigError
        An unknown suffix.
    MissingDependencyError
        A module the format needs is not installed (the ``[sweep]`` extra).
    """
    path = Path(path)
    kind = require_format(path)
    with reading(path, "results file"):
        if not path.exists():
            raise FileNotFoundError(path)
        result = _load(path, kind, foreign)
        if not foreign:
            from .table import frame_of

            problem = frame_problem(frame_of(result))
            if problem is not None:
                raise FileError(path, f"{str(path)!r} is not a sweep table: {problem}")
        return result


def _load(path: Path, kind: str, foreign: bool):
    if kind == "parquet":
        return _load_parquet(path, foreign)
    from .table import ATTR

    with _open_store(path, kind) as ds:
        if ds.nbytes > MAX_SWEEP_BYTES:
            raise FileError(path, f"{str(path)!r} declares {ds.nbytes} bytes of data, more than a "
                            f"results file may ({MAX_SWEEP_BYTES} bytes)")
        if ATTR not in ds.attrs and not foreign:
            raise FileError(path, f"{str(path)!r} is not a sweep table: it has no description "
                            f"({ATTR!r}), so heli did not write it ({_FOREIGN})")
        return ds.load()
