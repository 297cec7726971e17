"""The Figure heli's plots are drawn on: a ``matplotlib.figure.Figure`` that
no pyplot state holds (nothing keeps it alive, no window opens, the backend
is left as it is) and that shows itself once as a cell's value in a notebook
(:meth:`RunFigure._repr_png_`; a kernel whose matplotlib backend registers
its own way of showing a Figure uses that instead, once as well). In a
script, ``fig.savefig(path)``; to draw into pyplot's figures, pass the Axes
of ``plt.subplots()`` as ``ax``. Imports matplotlib: import it only to draw."""

from __future__ import annotations

import io

from matplotlib.figure import Figure

__all__ = ["RunFigure", "NOTEBOOK_DPI"]

#: The resolution of the image a notebook shows (matplotlib's inline default).
NOTEBOOK_DPI = 100


class RunFigure(Figure):
    """A Figure that a notebook shows as PNG though no pyplot manages it."""

    def _repr_png_(self) -> bytes:
        buffer = io.BytesIO()
        self.savefig(buffer, format="png", dpi=NOTEBOOK_DPI, bbox_inches="tight")
        return buffer.getvalue()
