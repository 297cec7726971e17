"""Family "special and huge input files": every public loader on a FIFO,
/dev/zero, a directory, a link to /dev/zero, a file over its size limit (a
hole), TOML or JSON nested deep or holding a long integer, an .npz member
whose header declares a shape it does not hold, an archive whose directory
claims more than a result may (a zip bomb as the reader sees it), a deflate
stream that inflates past its declared size, NetCDF and Zarr stores that
declare 6 GB. Clean: a HeliError naming the file within the budget (the
worker's address space is bounded at 8 GB, so a load that would fill the
memory fails fast as a MemoryError: a crash)."""

from __future__ import annotations

import contextlib
import io
import os
import random
import resource
import stat
import struct
import zipfile
from pathlib import Path

from .common import LOG_MAGIC, error_names, log_frame

#: The loaders, each with the suffix of its files and the documents it parses.
LOADERS = {"heli.load_scenario": (".toml", "toml"), "heli.load_result": (".npz", "npz"),
           "heli.load_log": (".helilog", "log"), "heli.sweep.load (.parquet)": (".parquet", ""),
           "heli.sweep.load (.nc)": (".nc", "store"), "heli.sweep.load (.zarr)": (".zarr", "store"),
           "heli.sweep.load_spec": (".toml", "toml"), "load_runfile": (".toml", "toml"),
           "heli identify --validate (report)": (".json", "json")}
KINDS = ("fifo", "zero", "directory", "link to /dev/zero", "over the size limit")
DOCUMENT_KINDS = {"toml": ("deep TOML", "long integer TOML"), "json": ("deep JSON", "long integer JSON"),
                  "npz": ("shape bomb", "size claim", "lying deflate", "deep JSON", "long integer JSON"),
                  "log": ("deep JSON", "long integer JSON"), "store": ("6 GB store",)}
#: The address space of a worker during a try, bytes.
ADDRESS_SPACE = 8 * 1024**3


def gen_special(rng: random.Random, n: int) -> list:
    out = []
    for _ in range(n):
        loader = rng.choice(sorted(LOADERS))
        kinds = KINDS + DOCUMENT_KINDS.get(LOADERS[loader][1], ())
        if loader.endswith("(.zarr)"):
            kinds = ("fifo", "zero", "link to /dev/zero", "6 GB store")
        out.append((loader, rng.choice(kinds), rng.randrange(2**32)))
    return out


#: The size limits of docs/scenario.md, "Loading a file", bytes.
TEXT_LIMIT, DATA_LIMIT = 16 * 1024**2, 4 * 1024**3


def _limit(loader: str) -> int:
    return TEXT_LIMIT if LOADERS[loader][0] in (".toml", ".json") else DATA_LIMIT


def _deep(rng: random.Random, json_: bool) -> str:
    depth = rng.choice([65, 100, 1000, 10_000, 100_000])
    if json_:
        return "[" * depth + "]" * depth if rng.random() < 0.5 else '{"a": ' * depth + "1" + "}" * depth
    if rng.random() < 0.5:
        return "a = " + "[" * depth + "]" * depth + "\n"
    return "a = " + "{b = " * depth + "1" + "}" * depth + "\n"


def _digits(rng: random.Random) -> str:
    return rng.choice("123456789") + "".join(rng.choice("0123456789")
                                             for _ in range(rng.choice([1000, 4300, 5000, 100_000])))


def _npz_members(original: str) -> dict[str, bytes]:
    with zipfile.ZipFile(original) as z:
        return {name: z.read(name) for name in z.namelist()}


def _npy(obj) -> bytes:
    import numpy as np

    f = io.BytesIO()
    np.save(f, obj)
    return f.getvalue()


def _header(shape: tuple[int, ...], descr: str = "<f8") -> bytes:
    import numpy as np

    f = io.BytesIO()
    np.lib.format.write_array_header_1_0(f, {"descr": descr, "fortran_order": False, "shape": shape})
    return f.getvalue()


def _zip(members: dict[str, bytes], method: int = zipfile.ZIP_DEFLATED) -> bytes:
    f = io.BytesIO()
    with zipfile.ZipFile(f, "w", method) as z:
        for name, data in members.items():
            z.writestr(name, data)
    return f.getvalue()


def _claim(data: bytes, size: int) -> bytes:
    """The archive with every member's uncompressed size, in its central
    directory, claimed to be ``size`` (what a reader trusts)."""
    b, at = bytearray(data), 0
    while (at := b.find(b"PK\x01\x02", at)) >= 0:
        struct.pack_into("<I", b, at + 24, size)
        at += 4
    return bytes(b)


def _npz(rng: random.Random, kind: str, original: str) -> bytes:
    members = _npz_members(original)
    if kind == "shape bomb":
        shape = tuple(2 ** rng.randint(20, 62) for _ in range(rng.randint(1, 3)))
        members["x.npy"] = _header(shape) + bytes(rng.randint(0, 256))
        return _zip(members)
    if kind == "size claim":
        return _claim(_zip(members, zipfile.ZIP_STORED), 0xFFFFFFF0)
    if kind == "lying deflate":  # 64 MB of zeros whose directory says they are small
        members["x.npy"] = _header((8 * 1024**2,)) + bytes(64 * 1024**2)
        return _claim(_zip(members), rng.choice([1024, 65536]))
    meta = _deep(rng, True) if kind == "deep JSON" else '{"scenario": {}, "metrics": {"t_last": ' + _digits(rng) + "}}"
    members["meta.npy"] = _npy(meta)
    return _zip(members)


def _log(rng: random.Random, kind: str) -> bytes:
    payload = _deep(rng, True) if kind == "deep JSON" else '{"columns": ' + _digits(rng) + "}"
    return LOG_MAGIC + log_frame(b"H", payload.encode())


def _store(path: Path) -> None:
    """A NetCDF or Zarr store declaring 6 GB (chunked, never written: small)."""
    n = 6 * 10**9 // 8
    if path.suffix == ".nc":
        import h5netcdf

        with h5netcdf.File(path, "w") as f:
            f.dimensions = {"run": n}
            f.create_variable("x", ("run",), "f8", chunks=(1024,))
        return
    import zarr

    zarr.open_group(path, mode="w", zarr_format=3).create_array(
        "x", shape=(n,), chunks=(1 << 20,), dtype="f8", dimension_names=["run"])


def _make(loader: str, kind: str, seed: int, where: Path, originals: dict) -> Path:
    """The input of one try, made in ``where``."""
    rng = random.Random(seed)
    suffix, _ = LOADERS[loader]
    path = where / ("twin.identification.json" if suffix == ".json" else f"input{suffix}")
    if kind == "fifo":
        os.mkfifo(path)
    elif kind == "zero":
        if os.geteuid() == 0:
            os.mknod(path, 0o666 | stat.S_IFCHR, os.stat("/dev/zero").st_rdev)
        else:
            path.symlink_to("/dev/zero")
    elif kind == "directory":
        path.mkdir()
    elif kind == "link to /dev/zero":
        path.symlink_to("/dev/zero")
    elif kind == "over the size limit":
        with open(path, "wb") as f:
            f.truncate(_limit(loader) + 1 + rng.randrange(1 << 20))
    elif kind.endswith("TOML"):
        path.write_text(_deep(rng, False) if kind == "deep TOML" else "n = " + _digits(rng) + "\n")
    elif suffix == ".json":
        path.write_text(_deep(rng, True) if kind == "deep JSON" else
                        '{"sensors": {"speed_unit": ' + _digits(rng) + ', "current_lag": 0}}')
    elif suffix == ".npz":
        path.write_bytes(_npz(rng, kind, originals["npz"]))
    elif suffix == ".helilog":
        path.write_bytes(_log(rng, kind))
    else:
        _store(path)
    return path


def _load(loader: str, path: Path):
    import heli
    import heli.sweep as hs
    from heli.reproduce.writing.runfile import load_runfile

    if loader.startswith("heli identify"):
        from heli.cli import main

        params = path.with_name("twin.toml")
        heli.preset("exp_b_proposed").save(params)
        err = io.StringIO()
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
            code = main(["identify", "--validate", str(path.with_name("absent.csv")), "--params", str(params)])
        if code == 2 and path.name in err.getvalue() and "Traceback" not in err.getvalue():
            raise heli.FileError(path, err.getvalue())
        return f"exit {code}: {err.getvalue()[-300:]}"
    calls = {"heli.load_scenario": heli.load_scenario, "heli.load_result": heli.load_result,
             "heli.load_log": heli.load_log, "heli.sweep.load_spec": hs.load_spec,
             "load_runfile": load_runfile}
    return calls.get(loader, hs.load)(path)


def task_special(payload, tmp: Path):
    import shutil

    import heli

    loader, kind, seed, originals = payload
    where = tmp / "special"
    shutil.rmtree(where, ignore_errors=True)
    where.mkdir()
    path = _make(loader, kind, seed, where, originals)
    soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    resource.setrlimit(resource.RLIMIT_AS, (ADDRESS_SPACE, hard))
    try:
        loaded = _load(loader, path)
    except heli.HeliError as e:
        if error_names(e, path):
            return "clean", f"{type(e).__name__}"
        return "crash", f"{loader}, {kind}: {type(e).__name__} not naming the file: {str(e)[:200]}"
    finally:
        resource.setrlimit(resource.RLIMIT_AS, (soft, hard))
        shutil.rmtree(where, ignore_errors=True)
    return "wrong-silent", f"{loader}, {kind}: loaded as valid: {str(loaded)[:200]}"
