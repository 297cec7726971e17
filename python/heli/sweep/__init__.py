"""Monte Carlo and grid sweeps of scenarios, run in chunks by the Rust batch
rollout, here or on any ``concurrent.futures.Executor`` (processes, Dask, Ray).

>>> import heli
>>> from heli.sweep import sweep, uniform, log_uniform
>>> base = heli.preset("case_b_proposed").with_({"simulation.t_end": 14.0})
>>> df = sweep(base, {"observer.r1": [0.08, 0.8, 1.8],
...                   "fault.lam": uniform(0.3, 0.95)}, n=4, seed=1)  # doctest: +SKIP

``docs/sweeps.md`` documents the API, the spec-file format, the seeding
guarantee and the outputs. pandas, xarray, tqdm, dask and matplotlib are
imported only when used.

The function is :func:`sweep` (``heli.sweep.sweep``), also ``heli.run_sweep``.
Calling the module itself, ``heli.sweep(...)``, still works but is deprecated
(a DeprecationWarning): a module is not a function to type checkers,
``inspect.signature`` or ``help()``.
"""

from __future__ import annotations

import sys
import types

from .distributions import Distribution, choice, log_uniform, normal, uniform
from .plan import run_seed
from .plots import heatmap, histogram, plot_sweep
from .runner import DEFAULT_CHUNK_SIZE, sweep
from .spec import Spec, load_spec
from .storage import load, save
from .table import description, frame_of

__all__ = [
    "sweep", "DEFAULT_CHUNK_SIZE",
    # what a swept path takes (a list of values is a grid axis)
    "Distribution", "uniform", "normal", "log_uniform", "choice",
    # results
    "save", "load", "description", "frame_of", "run_seed",
    # spec files and figures
    "Spec", "load_spec", "heatmap", "histogram", "plot_sweep",
]


class _CallableModule(types.ModuleType):
    """This module, callable as :func:`sweep` with a DeprecationWarning, as
    ``heli.sweep(...)`` was the documented spelling before ``heli.run_sweep``."""

    def __call__(self, *args, **kwargs):
        from .._deprecation import renamed

        renamed("calling the module, heli.sweep(...),", "heli.run_sweep(...) or heli.sweep.sweep(...)")
        return sweep(*args, **kwargs)


sys.modules[__name__].__class__ = _CallableModule
