"""Every public function and method has numpydoc sections: ``Parameters``
when it takes any, ``Returns`` (or ``Yields``) when it returns something
(a return annotation other than None). Public: the names of ``heli.__all__``
and of the ``__all__`` of every module a page of docs/reference/ renders,
and the methods their classes define. The Rust core's (``heli._core``) are
exempt: their text is the Rust doc comments (docs/hooks/native_docs.py).

``PENDING`` lists what has no sections yet; it may only shrink: a name on it
that has its sections fails the test until it is taken off."""

from __future__ import annotations

import importlib
import inspect
import re
from pathlib import Path

import heli

ROOT = Path(__file__).resolve().parent.parent

#: Public functions still without their sections (and which they lack).
PENDING: dict[str, str] = {}


def _rendered() -> list[str]:
    return [line[4:].strip() for page in sorted((ROOT / "docs" / "reference").glob("*.md"))
            for line in page.read_text().splitlines() if line.startswith("::: ")]


PACKAGE = Path(heli.__file__).parent


def _own(obj: object) -> bool:
    """Written in heli's Python (not the Rust core, not made by another
    library: matplotlib gives each Artist subclass a generated ``set``)."""
    module = getattr(obj, "__module__", "") or ""
    code = getattr(obj, "__code__", None)
    return module.startswith("heli") and not module.startswith("heli._core") \
        and (code is None or Path(code.co_filename).is_relative_to(PACKAGE))


def public() -> dict[str, object]:
    """Qualified name -> every public function and method, once each."""
    found: dict[int, tuple[str, object]] = {}

    def visit(name: str, obj: object) -> None:
        if inspect.isfunction(obj) and _own(obj):
            found.setdefault(id(obj), (name, obj))
        elif inspect.isclass(obj) and _own(obj) and not issubclass(obj, BaseException):
            for member, f in vars(obj).items():
                f = f.__func__ if isinstance(f, (staticmethod, classmethod)) else f
                if not member.startswith("_") and inspect.isfunction(f) and _own(f):
                    found.setdefault(id(f), (f"{name}.{member}", f))

    for n in heli.__all__:
        visit(f"heli.{n}", getattr(heli, n))
    for module in _rendered():
        mod = importlib.import_module(module)
        for n in getattr(mod, "__all__", ()):
            visit(f"{module}.{n}", getattr(mod, n))
    return dict(found.values())


def _has(doc: str, header: str) -> bool:
    return re.search(rf"^{header}\n-{{{len(header)}}}$", doc, re.M) is not None


def missing(f: object) -> str:
    """The sections ``f``'s docstring lacks: "P" (Parameters), "R" (Returns)."""
    sig = inspect.signature(f)  # type: ignore[arg-type]
    doc = inspect.getdoc(f) or ""
    out = ""
    if [p for p in sig.parameters if p not in ("self", "cls")] and not _has(doc, "Parameters"):
        out += "P"
    returns = sig.return_annotation not in ("None", None) and sig.return_annotation is not inspect.Signature.empty
    if returns and not (_has(doc, "Returns") or _has(doc, "Yields")):
        out += "R"
    return out


def test_every_public_function_has_its_numpydoc_sections() -> None:
    lacking = {name: m for name, f in public().items() if (m := missing(f))}
    new = {name: m for name, m in lacking.items() if PENDING.get(name) != m}
    assert not new, f"public functions without their numpydoc sections: {new}"


def test_the_pending_list_only_shrinks() -> None:
    names = public()
    done = [name for name in PENDING if name not in names or not missing(names[name])]
    assert not done, f"take these off PENDING, they are documented (or gone): {done}"


def test_the_check_finds_a_function_without_sections() -> None:
    def bare(x: int) -> int:
        """Twice x."""
        return 2 * x

    def full(x: int) -> int:
        """Twice x.

        Parameters
        ----------
        x : int
            A number.

        Returns
        -------
        int
            Twice it.
        """
        return 2 * x

    assert missing(bare) == "PR" and missing(full) == ""
    assert missing(heli.simulate) == ""  # the first function a user calls
