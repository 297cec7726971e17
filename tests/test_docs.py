"""The documentation site builds with ``mkdocs build --strict`` (every page
of docs/, the README as its home page, the API reference generated from the
docstrings): a broken link, a missing page or a docstring mkdocstrings cannot
render fails it. The notebooks of examples/ are pages of it (mkdocs-jupyter)."""

from __future__ import annotations

import importlib
import os
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
#: A Sphinx role as it would show if a docstring's were printed literally.
SPHINX_ROLE = re.compile(r":(?:class|func|meth|mod|data|attr|exc|obj|const):`?[A-Za-z_.~]")


#: The public packages: every name of their ``__all__`` has an entry in the
#: reference (docs/api.md, docs/reference/).
PUBLIC = ["heli.config", "heli.config.presets", "heli.config.measured_form", "heli.run.simulate",
          "heli.run.result", "heli.run.plotting", "heli.run.units", "heli.run.diagnostics", "heli.run.networks",
          "heli.design", "heli.sweep", "heli.realtime", "heli.hardware", "heli.identify", "heli.reproduce",
          "heli.errors", "heli.io.extras"]


def test_the_site_builds_strictly(tmp_path) -> None:
    site = tmp_path / "site"
    out = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(site)],
                         cwd=ROOT, capture_output=True, text=True,
                         # the notebooks are executed by tests/test_notebooks.py
                         env={**os.environ, "NO_MKDOCS_2_WARNING": "1", "HELI_DOCS_EXECUTE": "false"})
    assert out.returncode == 0, out.stdout + out.stderr
    ids = {m.group(1) for p in [site / "api" / "index.html", *(site / "reference").rglob("*.html")]
           for m in re.finditer(r'id="(heli[A-Za-z0-9_.]*)"', p.read_text())}
    missing = [f"{module}.{name}" for module in PUBLIC for name in importlib.import_module(module).__all__
               if f"{module}.{name}" not in ids and not name.startswith("__")]
    assert missing == [], f"public names without a reference entry (docstring or #: comment): {missing}"
    for name in ("heli._core.Simulator.rollout", "heli._core.Controller.step", "heli.config.PlantParams",
                 "heli.hardware.VirtualAero2", "heli.sweep.uniform", "heli.controller"):
        assert name in ids, name
    literal = [(p.relative_to(site), m.group(0)) for p in site.rglob("*.html")
               for m in SPHINX_ROLE.finditer(p.read_text())]
    assert literal == [], literal  # every :role:`x` of a docstring became a link or code
    simulate = (site / "reference" / "run" / "index.html").read_text()
    assert 'href="../errors/#heli.errors.DivergedError"' in simulate  # a role became a link across pages
    pages = {p.stem for p in (ROOT / "docs").glob("*.md")} - {"index"}
    assert all((site / page / "index.html").exists() for page in pages)
    assert "Install and reproduce the paper" in (site / "index.html").read_text()  # the README
    for notebook in (ROOT / "examples").glob("*.ipynb"):  # every notebook is a page of the site
        page = (site / "examples" / notebook.stem / "index.html").read_text()
        assert "jupyter-wrapper" in page and "import heli" in page, notebook.name


def test_the_readme_says_how_to_serve_the_docs() -> None:
    readme = (ROOT / "README.md").read_text()
    assert readme.index("<!-- main-command -->") < readme.index("<!-- test-command -->") \
        < readme.index("## Documentation")
    assert "pip install '.[docs]' && mkdocs serve" in readme


def test_the_main_command_installs_what_heli_reproduce_needs() -> None:
    """CI runs the test command, whose [test] extra holds every extra; the
    main command must name those `heli reproduce` needs itself (NEEDS)."""
    import re

    from heli.reproduce.pipeline import NEEDS

    readme = (ROOT / "README.md").read_text()
    block = readme[readme.index("<!-- main-command -->"):readme.index("<!-- test-command -->")]
    extras = set(re.search(r"pip install '\.\[([a-z,]+)\]'", block).group(1).split(","))
    assert set(NEEDS) <= extras, (NEEDS, extras)


def test_the_generated_reference_pages_are_current() -> None:
    out = subprocess.run([sys.executable, str(ROOT / "tools" / "reference_pages.py"), "--check"],
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr
