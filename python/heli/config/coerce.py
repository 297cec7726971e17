"""How a section of a scenario is read from plain data (TOML, JSON, a
dict) and written back, driven by each field's annotation: ``float`` (ints
accepted, bools refused), ``int``, ``bool``, ``str``, ``Literal[...]`` (the
allowed string options, kept only here), fixed- or variable-length tuples,
nested sections, and :data:`PerChannel` for per-channel 2-vectors that accept
a scalar. Structural errors name the dotted path; range and cross-field rules
live in the Rust core (``heli._core.validate_scenario``)."""

from __future__ import annotations

import json
import math
import numbers
from collections.abc import Mapping
from dataclasses import fields, is_dataclass
from functools import cache
from typing import Annotated, Any, Literal, get_args, get_origin, get_type_hints

from ..errors import ConfigError
from .suggestions import did_you_mean

__all__ = ["Section", "PerChannel", "State", "plain", "describe", "hints", "seed_of"]

_BROADCAST = object()  # Annotated marker: a scalar is repeated to every entry
PerChannel = Annotated[tuple[float, float], _BROADCAST]  # (pitch, yaw)
State = tuple[float, float, float, float]  # [theta, psi, theta_dot, psi_dot]


def _is_real(v: object) -> bool:
    return isinstance(v, numbers.Real) and not isinstance(v, bool)


def seed_of(name: str, value: object) -> int:
    """A seed argument: an integer >= 0 (not a bool), else a ConfigError."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < 0:
        raise ConfigError(name, value, f"{name} must be an integer >= 0, got {value!r}")
    return int(value)


def describe(tp: Any, plural: bool = False) -> str:
    """Plain-English name of an annotation, for error messages."""
    if get_origin(tp) is Annotated:
        inner = describe(get_args(tp)[0], plural)
        return f"a number or {inner}" if _BROADCAST in tp.__metadata__ else inner
    if get_origin(tp) is Literal:
        return "one of " + ", ".join(repr(a) for a in get_args(tp))
    if get_origin(tp) is tuple:
        args = get_args(tp)
        count = "" if args[-1] is Ellipsis else f"{len(args)} "
        return ("lists of " if plural else "a list of ") + count + describe(args[0], True)
    names = {float: "number", int: "integer", bool: "boolean", str: "string"}
    name = names.get(tp, "table")
    return name + "s" if plural else ("an " if name[0] in "ai" else "a ") + name


class _NotFinite(ConfigError):
    """A NaN or infinite number: reported as such, whatever encloses it."""


def _finite(value: numbers.Real, path: str) -> float:
    """``value`` as a finite float, or _NotFinite naming ``path``."""
    try:
        number = float(value)
    except OverflowError:  # an integer (or fraction) beyond the float range
        size = f" (about 10^{math.log10(abs(value)):.0f})" if isinstance(value, numbers.Integral) else ""
        raise _NotFinite(path, value, f"{path} must be finite, got a number beyond the float "
                         f"range{size}") from None
    if not math.isfinite(number):
        raise _NotFinite(path, value, f"{path} must be finite, got {value!r}")
    return number


#: Plain Python values: neither a numpy value to unwrap nor a section.
_PLAIN = (float, int, bool, str, type(None), tuple, list, dict)


@cache
def _form(tp: Any) -> tuple[Any, tuple[Any, ...]]:
    """(origin, args) of an annotation, computed once per annotation."""
    return get_origin(tp), get_args(tp)


def _convert(tp: Any, value: Any, path: str) -> Any:
    """``value`` as the annotation ``tp`` demands, or ConfigError naming ``path``."""
    kind = type(value)
    # The common cases first, each returning what the general path below
    # returns for it: a finite float for a float, an exact bool, int or str.
    if kind is tp and kind in (bool, int, str) or tp is float and kind is float and math.isfinite(value):
        return value
    if kind not in _PLAIN and hasattr(value, "tolist") and not isinstance(value, (str, bytes)):
        value = value.tolist()  # numpy arrays and scalars
    origin, args = _form(tp)
    if origin is Annotated:
        base = args[0]
        broadcast = _BROADCAST in tp.__metadata__ and _is_real(value)
        try:
            return _convert(base, [value] * len(get_args(base)) if broadcast else value, path)
        except _NotFinite:
            raise
        except ConfigError:
            pass  # re-raised below, the message naming the scalar form too
    elif origin is Literal:
        if isinstance(value, str) and value in args:
            return value
    elif origin is tuple:
        if isinstance(value, (list, tuple)):
            n = len(value) if args[-1] is Ellipsis else len(args)
            if len(value) == n:
                try:
                    return tuple(_convert(args[0], v, path) for v in value)
                except _NotFinite:
                    raise
                except ConfigError:
                    pass
    elif isinstance(tp, type) and is_dataclass(tp):
        if isinstance(value, tp):
            return value
        if isinstance(value, Mapping):
            return _build(tp, value, path)
    elif tp is float:
        if _is_real(value):
            return _finite(value, path)
    elif tp is int:
        if isinstance(value, numbers.Integral) and not isinstance(value, bool):
            return int(value)
    elif isinstance(value, tp):  # bool, str
        return value
    raise ConfigError(path, value, f"{path} must be {describe(tp)}, got {value!r}")


@cache
def hints(cls: Any) -> dict[str, Any]:
    """Field name -> resolved annotation, in declaration order."""
    hints = get_type_hints(cls, include_extras=True)
    return {f.name: hints[f.name] for f in fields(cls)}


def _build(cls: type, data: Mapping, path: str) -> Any:
    """Instance of section ``cls`` from a mapping at ``path``; missing keys default."""
    known, kwargs = hints(cls), {}
    for key, value in data.items():
        at = f"{path}.{key}" if path else str(key)
        if key not in known:
            raise ConfigError(at, value, f"unknown key '{at}'" + did_you_mean(key, known, at[: -len(str(key))]))
        kwargs[key] = _convert(known[key], value, at)
    return cls(**kwargs)


@cache
def _field_names(cls: Any) -> tuple[str, ...]:
    """The field names of a section class, computed once per class."""
    return tuple(f.name for f in fields(cls))


def plain(value: Any) -> Any:
    """Nested dicts and lists (JSON/TOML-ready) from sections and tuples."""
    kind: Any = type(value)
    if kind in (float, int, bool, str, type(None)):
        return value
    if kind is tuple or kind is list:
        return [plain(v) for v in value]
    if is_dataclass(value) and not isinstance(value, type):
        return {name: plain(getattr(value, name)) for name in _field_names(kind)}
    if isinstance(value, (tuple, list)):
        return [plain(v) for v in value]
    return value


class Section:
    """Generic behaviour of every section: coercion on construction, dict I/O."""

    def __post_init__(self) -> None:
        cls: Any = type(self)
        for name, tp in hints(cls).items():
            object.__setattr__(self, name, _convert(tp, getattr(self, name), name))

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Any:
        """Strict construction from plain data (see the module docstring)."""
        if not isinstance(data, Mapping):
            raise ConfigError("", data, f"{cls.__name__} must be a table, got {data!r}")
        return _build(cls, data, "")

    def to_dict(self) -> dict[str, Any]:
        """Every key, arrays as lists; the inverse of :meth:`from_dict`."""
        return plain(self)

    def to_json(self) -> str:
        """:meth:`to_dict` as JSON, the form the core reads."""
        return json.dumps(self.to_dict())
