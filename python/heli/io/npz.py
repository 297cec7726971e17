"""Reading an ``.npz`` archive without trusting it (heli's result files).

``numpy.load`` allocates whatever shape a member's header declares: 64 bytes
claiming shape (2**40,) are a MemoryError, and a member of zeros compressed
a thousandfold fills the memory before anything is checked. Here every
member's header is read first and checked against the archive: a plain
numeric dtype (no objects, so nothing is unpickled), a declared size that is
exactly the member's length in the archive's directory (which the
decompressor then enforces, with the CRC), and at most ``max_bytes`` for all
members together; only then is anything read.
"""

from __future__ import annotations

import math
import os
import zipfile
from collections.abc import Iterable

import numpy as np

from .loading import reading, regular_file

__all__ = ["read_npz", "NPY_MAGIC"]

NPY_MAGIC = b"\x93NUMPY"
#: The longest .npy header read (numpy's own default limit).
_MAX_HEADER = 10_000


def _header(member, name: str) -> tuple[tuple[int, ...], np.dtype, int]:
    """(shape, dtype, header length) of an .npy member, read from its start."""
    version = np.lib.format.read_magic(member)
    read = {(1, 0): np.lib.format.read_array_header_1_0,
            (2, 0): np.lib.format.read_array_header_2_0}.get(version)
    if read is None:
        raise ValueError(f"{name} is an .npy of version {version}, which heli does not write")
    shape, _, dtype = read(member, max_header_size=_MAX_HEADER)
    return shape, dtype, member.tell()


def _members(zf: zipfile.ZipFile, names: Iterable[str], max_bytes: int) -> tuple[dict, str | None]:
    """The checked members wanted (name -> ZipInfo), or a problem."""
    infos = {info.filename[:-4]: info for info in zf.infolist() if info.filename.endswith(".npy")}
    wanted = {n: infos[n] for n in names if n in infos}
    total = sum(info.file_size for info in wanted.values())
    if total > max_bytes:
        return {}, f"its arrays claim {total} bytes, more than a heli result may ({max_bytes} bytes)"
    for name, info in wanted.items():
        with zf.open(info) as member:
            shape, dtype, offset = _header(member, name)
        if dtype.hasobject or dtype.kind not in "biufcU":
            return {}, f"{name} has dtype {dtype}, not numbers or text"
        declared = math.prod(shape) * dtype.itemsize
        if declared != info.file_size - offset:
            return {}, (f"{name} declares shape {shape} of {dtype} ({declared} bytes) but holds "
                        f"{info.file_size - offset} bytes")
    return wanted, None


def read_npz(path: str | os.PathLike, what: str, names: Iterable[str], max_bytes: int
             ) -> tuple[dict[str, np.ndarray], str | None]:
    """(arrays, problem) of the members ``names`` of the archive ``path``
    (a regular file), each checked before it is read (module docstring);
    ``problem`` says what is wrong, or is None. A file that cannot be read
    at all is a FileError naming it."""
    name = os.fspath(path)
    regular_file(name, what, max_bytes)
    with reading(name, what), open(name, "rb") as f:
        if f.read(len(NPY_MAGIC)) == NPY_MAGIC:
            return {}, "it is one .npy array, not an .npz archive"
        f.seek(0)
        with zipfile.ZipFile(f) as zf:
            wanted, problem = _members(zf, names, max_bytes)
            if problem is not None:
                return {}, problem
            arrays = {}
            for key, info in wanted.items():
                with zf.open(info) as member:
                    arrays[key] = np.lib.format.read_array(member, allow_pickle=False)
    return arrays, None
