"""A Griffe extension for the API reference (mkdocs.yml): the classes and
functions of the Rust extension ``heli._core`` are read from its stub
(``python/heli/_core.pyi``), which holds their signatures only; their
documentation is the Rust doc comments of ``crates/heli_py``, which PyO3
makes their ``__doc__``. This fills each stub object's missing docstring
from the compiled module, so the reference shows what ``help()`` shows and
the text lives in one place. Without a built extension it leaves them bare."""

from __future__ import annotations

import importlib
import inspect
from typing import Any

import griffe

NATIVE = "heli._core"


def _runtime(path: str) -> Any:
    try:
        obj: Any = importlib.import_module(NATIVE)
    except ImportError:
        return None
    for part in path[len(NATIVE) + 1:].split(".") if path != NATIVE else ():
        obj = getattr(obj, part, None)
        if obj is None:
            return None
    return obj


class NativeDocstrings(griffe.Extension):
    """Give every undocumented object of ``heli._core`` its runtime docstring."""

    def on_instance(self, *, obj: griffe.Object, **kwargs: Any) -> None:
        if obj.docstring is not None or not (obj.path == NATIVE or obj.path.startswith(NATIVE + ".")):
            return
        doc = inspect.getdoc(_runtime(obj.path)) if _runtime(obj.path) is not None else None
        if doc and not doc.startswith(("Built-in", "Initialize self")):
            obj.docstring = griffe.Docstring(doc, parent=obj)
