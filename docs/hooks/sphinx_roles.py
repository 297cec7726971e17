"""A Griffe extension for the API reference (mkdocs.yml): heli's docstrings
write cross-references as Sphinx roles (``:class:`heli.Result```,
``:func:`~heli.simulate```, ``:mod:`.defaults```), which mkdocstrings would
print literally. This turns each into an autorefs link to the object it
names, resolved against the docstring's module when it is relative or bare,
and marked optional: a target the reference does not render becomes plain
code, never a broken link."""

from __future__ import annotations

import html
import re
from typing import Any

import griffe

ROLE = re.compile(r":(?:py:)?(?:class|func|meth|mod|data|attr|exc|obj|const|type):`(~?)([^`]+)`")


def _identifier(target: str, module: str) -> str:
    if target.startswith("."):
        parts = module.split(".")
        dots = len(target) - len(target.lstrip("."))
        return ".".join(parts[: len(parts) - dots + 1] + [target.lstrip(".")])
    if "." not in target or not target.startswith("heli"):
        return f"{module}.{target}"
    return target


def convert(text: str, module: str) -> str:
    """``text`` with every role an optional autoref (module docstring)."""

    def link(m: re.Match) -> str:
        short, target = m.group(1) == "~", m.group(2).strip()
        shown = target.rsplit(".", 1)[-1] if short else target.lstrip(".")
        ident = html.escape(_identifier(target, module), quote=True)
        return f'<autoref identifier="{ident}" optional><code>{html.escape(shown)}</code></autoref>'

    return ROLE.sub(link, text)


class SphinxRoles(griffe.Extension):
    """Rewrite the roles of every docstring as it is loaded."""

    def on_instance(self, *, obj: griffe.Object, **kwargs: Any) -> None:
        if obj.docstring is not None:
            module = obj.module.path if obj.kind is not griffe.Kind.MODULE else obj.path
            obj.docstring.value = convert(obj.docstring.value, module)
