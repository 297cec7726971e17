"""The optional dependencies of heli, by the extra that installs them
(``pip install 'heli[sweep]'``), and :func:`require`, which a feature calls
before it does any work: a missing module is a
:class:`~heli.errors.MissingDependencyError` naming the module and the extra,
not a bare ModuleNotFoundError after the simulations have run."""

from __future__ import annotations

from importlib import import_module
from types import ModuleType

from ..errors import MissingDependencyError

__all__ = ["EXTRAS", "require"]

#: extra -> the modules it provides (the import names, which the
#: ``[project.optional-dependencies]`` of pyproject.toml install).
EXTRAS: dict[str, tuple[str, ...]] = {
    "data": ("xarray", "pandas"),
    "sweep": ("pandas", "pyarrow", "xarray", "zarr", "h5netcdf", "h5py", "dask"),
    "mat": ("scipy",),
    "control": ("control", "scipy"),
    "identify": ("scipy",),
}


def require(feature: str, extra: str, *modules: str) -> list[ModuleType]:
    """Import ``modules`` (default: every module of ``extra``) for ``feature``
    ("heli.sweep", "Result.to_pandas", ...) and return them; the first that
    cannot be imported is a MissingDependencyError that names it and says
    ``pip install 'heli[extra]'``.

    Parameters
    ----------
    feature : str
        What needs them, as the message names it.
    extra : str
        The heli extra that installs them (a key of :data:`EXTRAS`).
    *modules : str
        The modules; by default every module of ``extra``.

    Returns
    -------
    list of module
        The imported modules, in order.

    Raises
    ------
    MissingDependencyError
        A module cannot be imported.
    """
    if extra not in EXTRAS:
        raise ValueError(f"unknown extra {extra!r}; heli's extras are {', '.join(EXTRAS)}")
    out = []
    for name in modules or EXTRAS[extra]:
        try:
            out.append(import_module(name))
        except ImportError as e:
            raise MissingDependencyError(
                name, extra, f"{feature} needs {name}, which is not installed: "
                f"pip install 'heli[{extra}]'") from e
    return out
