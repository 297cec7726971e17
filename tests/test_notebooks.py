"""The example notebooks of examples/ run from top to bottom without an error
(nbclient, a fresh kernel each, in a temporary directory), together in well
under a minute."""

from __future__ import annotations

import time
from pathlib import Path

import nbclient  # the [test] extra
import nbformat
import pytest

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
NOTEBOOKS = sorted(EXAMPLES.glob("*.ipynb"))
#: Seconds a notebook's cell may take (the rehearsal runs 2 s in real time).
CELL_TIMEOUT = 60


def test_there_are_the_three_notebooks() -> None:
    assert [p.name for p in NOTEBOOKS] == [
        "01_first_simulation.ipynb", "02_sweep.ipynb", "03_virtual_rehearsal.ipynb"]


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
    images = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs
              if "image/png" in o.get("data", {})]
    assert images, f"{path.name} shows no figure"
