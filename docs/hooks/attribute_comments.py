"""A Griffe extension for the API reference (mkdocs.yml): heli documents its
constants by the Sphinx convention, ``#:`` comment lines just above the
assignment, which Griffe does not read. This makes those lines the
attribute's docstring (an attribute with a docstring string keeps it); the
comment above a group of one-line constants documents each of them."""

from __future__ import annotations

import re
from typing import Any

import griffe


#: An assignment of a constant, as in a group under one comment.
CONSTANT = re.compile(r"^[A-Z_][A-Z0-9_]*(: [^=]+)? = ")


def _one_line(line: str) -> bool:
    """A constant's whole assignment on one line (its brackets close)."""
    return bool(CONSTANT.match(line)) and all(line.count(a) == line.count(b) for a, b in ("()", "[]", "{}"))


def comment_above(lines: list[str], lineno: int) -> str | None:
    """The ``#:`` lines right above line ``lineno`` (1-based), joined; for a
    constant in a group of one-line assignments under one comment (the
    encoder resolutions, the LED colours), the group's comment."""
    found: list[str] = []
    k = lineno - 2
    while k >= 0 and _one_line(lines[k]) and _one_line(lines[lineno - 1]):
        k -= 1
    while k >= 0 and lines[k].lstrip().startswith("#:"):
        found.append(lines[k].lstrip()[2:].strip())
        k -= 1
    return "\n".join(reversed(found)) or None


class AttributeComments(griffe.Extension):
    """Give every attribute documented by ``#:`` comments that docstring."""

    def on_attribute_instance(self, *, attr: griffe.Attribute, **kwargs: Any) -> None:
        if attr.docstring is not None or attr.lineno is None or attr.module.filepath is None:
            return
        path = attr.module.filepath
        if isinstance(path, list):  # a namespace package
            return
        text = comment_above(path.read_text(encoding="utf-8").splitlines(), attr.lineno)
        if text:
            attr.docstring = griffe.Docstring(text, parent=attr)
