"""Every default of a scenario is declared once, in the Rust core's
``Default`` implementations; the Python sections read theirs from
``heli._core.default_scenario()`` when this package is imported.

A section is declared with :func:`section` and fields whose default is
:data:`CORE`::

    @section("observer")
    class Observer(Section):
        P11: float = CORE

``section`` makes the class a frozen dataclass whose ``P11`` defaults to the
core's ``observer.P11``, records the field's meaning (the doc comment of the
Rust field, from ``keys.json``, which ``tools/scenario_keys.py`` generates)
in its metadata, and lists every field with its unit, meaning and default in
the class docstring, which ``help()`` shows. A field that is itself a
section takes the core's table at its own path (``rbf.controller`` is not
``rbf.observer``)."""

from __future__ import annotations

import dataclasses
import json
import textwrap
from functools import cache
from importlib.resources import files
from typing import Any, Callable, TypeVar, dataclass_transform, get_type_hints

from .. import _core
from .coerce import Section, describe, hints

__all__ = ["CORE", "section", "default", "meaning"]


class _Core:
    """The marker of a default that the core declares (its repr says so)."""

    def __repr__(self) -> str:
        return "<the core's default>"


#: A field default that is the core's (:func:`section` replaces it).
CORE: Any = _Core()

T = TypeVar("T")


@cache
def _defaults() -> dict[str, Any]:
    return json.loads(_core.default_scenario())


@cache
def _meanings() -> dict[str, str]:
    return json.loads(files("heli.config").joinpath("keys.json").read_text())


def default(path: str) -> Any:
    """The core's default at a dotted path (``"observer.P11"``; a section's
    path gives its table); lists as tuples, as the sections hold them."""
    value: Any = _defaults()
    for key in path.split(".") if path else ():
        value = value[key]
    return _frozen(value)


def meaning(path: str) -> str:
    """The doc comment of the core's field at ``path``."""
    return _meanings()[path]


def _frozen(value: Any) -> Any:
    if isinstance(value, list):
        return tuple(_frozen(v) for v in value)
    if isinstance(value, dict):
        return {k: _frozen(v) for k, v in value.items()}
    return value


def _constant(value: Any) -> Callable[[], Any]:
    """A default factory that gives the one (frozen) ``value``."""
    return lambda: value


def _docstring(cls: type, path: str) -> str:
    """The class docstring with an Attributes section (numpydoc): each
    field's type, default and meaning."""
    lines = [textwrap.dedent(cls.__doc__ or "").strip(), "", "Attributes", "----------"]
    kinds = hints(cls)
    for f in dataclasses.fields(cls):
        nested = dataclasses.is_dataclass(kinds[f.name])
        shown = f"the section [{path + '.' if path else ''}{f.name}]" if nested else repr(f.default)
        kind = kinds[f.name].__name__ if nested else describe(kinds[f.name])
        lines.append(f"{f.name} : {kind}; default {shown}")
        lines.extend(textwrap.wrap(f.metadata.get("meaning", ""), 76, initial_indent="    ",
                                   subsequent_indent="    "))
    return "\n".join(lines)


@dataclass_transform(frozen_default=True)
def section(path: str) -> Callable[[type[T]], type[T]]:
    """Make ``cls`` the frozen dataclass of the scenario's section at
    ``path`` (``""``: the whole scenario), its :data:`CORE` defaults the
    core's (module docstring)."""

    def make(cls: type[T]) -> type[T]:
        hints: dict[str, Any] = get_type_hints(cls)
        for name in cls.__annotations__:
            if getattr(cls, name, None) is not CORE:
                continue
            at = f"{path}.{name}" if path else name
            value, kind = default(at), hints[name]
            if isinstance(kind, type) and issubclass(kind, Section):
                spec = dataclasses.field(default_factory=_constant(kind.from_dict(value)),
                                         metadata={"meaning": meaning(at)})
            else:
                spec = dataclasses.field(default=value, metadata={"meaning": meaning(at)})
            setattr(cls, name, spec)
        made = dataclasses.dataclass(frozen=True)(cls)
        made.__doc__ = _docstring(made, path)
        return made

    return make
