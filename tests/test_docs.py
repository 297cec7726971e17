"""The documentation site builds with ``mkdocs build --strict`` (every page
of docs/, the README as its home page, the API reference generated from the
docstrings): a broken link, a missing page or a docstring mkdocstrings cannot
render fails it."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def test_the_site_builds_strictly(tmp_path) -> None:
    site = tmp_path / "site"
    out = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(site)],
                         cwd=ROOT, capture_output=True, text=True,
                         env={**os.environ, "NO_MKDOCS_2_WARNING": "1"})
    assert out.returncode == 0, out.stdout + out.stderr
    api = (site / "api" / "index.html").read_text()
    for name in ("heli.run.simulate.simulate", "Result.to_pandas", "export_log", "MissingDependencyError",
                 "SuspiciousSettingWarning"):
        assert name.rsplit(".", 1)[-1] in api, name
    pages = {p.stem for p in (ROOT / "docs").glob("*.md")} - {"index"}
    assert all((site / page / "index.html").exists() for page in pages)
    assert "Install and reproduce the paper" in (site / "index.html").read_text()  # the README


def test_the_readme_says_how_to_serve_the_docs() -> None:
    readme = (ROOT / "README.md").read_text()
    assert readme.index("<!-- main-command -->") < readme.index("<!-- test-command -->") \
        < readme.index("## Documentation")
    assert "pip install '.[docs]' && mkdocs serve" in readme
