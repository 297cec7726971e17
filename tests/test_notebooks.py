"""The example notebooks of examples/ run from top to bottom without an error
(nbclient, a fresh kernel each, in a temporary directory), together in well
under a minute, and show each figure once: a cell that draws shows one
image, every other cell none (a figure shown both as the cell's value and by
pyplot at the cell's end would be two). The documentation site renders them
(mkdocs-jupyter, tests/test_docs.py)."""

from __future__ import annotations

import re
import time
from pathlib import Path

import nbclient  # the [test] extra
import nbformat
import pytest

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
NOTEBOOKS = sorted(EXAMPLES.glob("*.ipynb"))
#: Seconds a notebook's cell may take (the rehearsal runs 2 s in real time).
CELL_TIMEOUT = 60


#: What a cell calls to draw one figure.
DRAWS = re.compile(r"\.plot\(|\bheatmap\(|\bhistogram\(|\bplt\.subplots\(")


def test_there_are_the_notebooks() -> None:
    assert [p.name for p in NOTEBOOKS] == [
        "01_first_simulation.ipynb", "02_sweep.ipynb", "03_virtual_rehearsal.ipynb",
        "04_python_control.ipynb", "05_identify_and_design.ipynb"]


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_notebook_runs(path: Path, tmp_path) -> None:
    nb = nbformat.read(path, as_version=4)
    assert all(not c.get("outputs") for c in nb.cells if c.cell_type == "code"), \
        f"{path.name} is stored with outputs: clear them"
    start = time.perf_counter()
    client = nbclient.NotebookClient(nb, timeout=CELL_TIMEOUT, kernel_name="python3",
                                     resources={"metadata": {"path": str(tmp_path)}})
    client.execute()  # raises CellExecutionError, with the cell and its traceback
    print(f"\n{path.name}: {time.perf_counter() - start:.1f} s")
    shown = [(c.source, sum("image/png" in o.get("data", {}) for o in c.outputs))
             for c in nb.cells if c.cell_type == "code"]
    assert any(n for _, n in shown), f"{path.name} shows no figure"
    for source, n in shown:
        assert n == (1 if DRAWS.search(source) else 0), f"{path.name}: {n} images from\n{source}"
