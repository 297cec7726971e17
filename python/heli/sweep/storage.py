"""Saving and loading sweep results: a DataFrame as Parquet, a Dataset as
NetCDF (``.nc``) or Zarr (``.zarr``), chosen by the path's suffix.

NetCDF is written with the first engine installed of h5netcdf, netCDF4
(NetCDF-4) and scipy (NetCDF-3, which has no 64-bit integers: the ``seed``
variable is stored there as decimal text and restored on load). Zarr is
written without consolidated metadata, which the Zarr 3 format does not
define. Every file is written whole or not at all (:mod:`heli.atomic`).

Parquet has no checksum of its own by default, so a flipped bit could load
as a different number. heli writes page checksums (which the reader
verifies) and, in the file's metadata, a SHA-256 digest of the whole table
(column names, types, values and ``DataFrame.attrs``), checked on load: a
damaged table is a :class:`heli.FileError`, never different data.
"""

from __future__ import annotations

import hashlib
import json
import os
from importlib.util import find_spec
from pathlib import Path

import numpy as np

from ..atomic import atomic_path
from ..errors import ConfigError
from ..loading import reading

__all__ = ["save", "load", "format_of"]

_AS_TEXT = "heli_int64_as_text"  # attribute marking an int64 variable stored as text
#: Parquet metadata keys: the table's digest, and where pandas keeps DataFrame.attrs.
_DIGEST = b"heli.sha256"
_ATTRS = b"PANDAS_ATTRS"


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

    table = pa.Table.from_pandas(frame, preserve_index=False)
    meta = {**(table.schema.metadata or {}), _DIGEST: _digest(frame)}
    if frame.attrs:
        meta[_ATTRS] = json.dumps(frame.attrs).encode()
    pq.write_table(table.replace_schema_metadata(meta), tmp, write_page_checksum=True)


def _load_parquet(path: Path):
    import pyarrow.parquet as pq

    table = pq.read_table(path, page_checksum_verification=True)
    frame = table.to_pandas()
    meta = table.schema.metadata or {}
    if _ATTRS in meta:
        frame.attrs = json.loads(meta[_ATTRS])
    if _DIGEST in meta and meta[_DIGEST] != _digest(frame):
        raise ValueError("its contents do not match the digest written with them (the file is damaged)")
    return frame


def format_of(path: Path) -> str:
    suffix = path.suffix.lower()
    kinds = {".parquet": "parquet", ".pq": "parquet", ".nc": "netcdf", ".netcdf": "netcdf", ".zarr": "zarr"}
    if suffix not in kinds:
        raise ConfigError("path", str(path), f"sweep results go to .parquet, .nc or .zarr, got {str(path)!r}")
    return kinds[suffix]


def _netcdf_engine() -> str:
    for engine in ("h5netcdf", "netCDF4", "scipy"):
        if find_spec(engine) is not None:
            return engine
    raise ImportError("writing NetCDF needs h5netcdf, netCDF4 or scipy; or save to .zarr")


def save(result, path: str | os.PathLike) -> None:
    """Write sweep results: a DataFrame to ``.parquet``, a Dataset to ``.nc``
    or ``.zarr`` (replaced if it exists); :func:`load` gives them back equal."""
    import pandas as pd

    path = Path(path)
    kind = format_of(path)
    if isinstance(result, pd.DataFrame):
        if kind != "parquet":
            raise ConfigError("path", str(path), f"a DataFrame of results is saved as .parquet, got {str(path)!r}")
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
    engine = _netcdf_engine()
    if engine == "scipy":
        result = result.copy()
        for name, var in result.data_vars.items():
            if var.dtype == np.int64:
                result[name] = var.astype(str).assign_attrs({**var.attrs, _AS_TEXT: 1})
        result = result.assign_coords(run=result["run"].astype(np.int32))
    with atomic_path(path) as tmp:
        result.to_netcdf(tmp, engine=engine)


def load(path: str | os.PathLike):
    """Read results written by :func:`save`: a DataFrame from Parquet, a Dataset
    (fully loaded into memory) from NetCDF or Zarr; a missing, damaged or
    foreign file is a :class:`heli.FileError` naming it."""
    path = Path(path)
    kind = format_of(path)
    with reading(path, "results file"):
        if not path.exists():
            raise FileNotFoundError(path)
        return _load(path, kind)


def _load(path: Path, kind: str):
    if kind == "parquet":
        return _load_parquet(path)
    import xarray as xr

    if kind == "zarr":
        with xr.open_zarr(path, consolidated=False) as ds:
            return ds.load()
    with xr.open_dataset(path, engine=_netcdf_engine()) as ds:
        ds = ds.load()
    for name in list(ds.data_vars):
        if ds[name].attrs.get(_AS_TEXT):
            restored = ds[name].astype(np.int64)
            restored.attrs = {k: v for k, v in ds[name].attrs.items() if k != _AS_TEXT}
            ds[name] = restored
    return ds.assign_coords(run=ds["run"].astype(np.int64))
