"""Compare two ``heli reproduce`` output directories to their printed digits:
REPORT.md line by line without its timing (the section "Runs and time" and
the wall / CPU seconds), and metrics.md cell by cell without its ``wall_s``
column, row by row for the runs both have.

    python tools/report_diff.py BEFORE_DIR AFTER_DIR
    python tools/report_diff.py --snapshot DIR > tests/data/quick-report.txt

Prints every differing line and cell and ends with "N lines differ, M cells
differ"; exit status 1 when anything differs. A run set moved to another
integrator (python/heli/reproduce/planning/integrators.py) must leave both at 0.
``--snapshot`` prints what the comparison reads, as one text: the quick
reproduction's, kept in tests/data/quick-report.txt, is what
tests/test_reproduce.py holds each new quick report to.
"""

from __future__ import annotations

import difflib
import re
import sys
from pathlib import Path

#: The sections of REPORT.md that state this run's time, not a result.
TIMING_SECTIONS = ("## Runs and time",)
#: A number of seconds of wall or CPU time inside a line that is kept.
_SECONDS = re.compile(r"\b\d+(\.\d+)? s (wall|CPU|of run time)|\((CPU|wall) \d+(\.\d+)? s\)")


def report_lines(path: Path) -> list[str]:
    """REPORT.md's lines less its timing sections (to the next ``## ``), the
    output directory's name replaced by ``<out>``."""
    out, skipping = [], False
    for line in path.read_text().replace(str(path.parent), "<out>").splitlines():
        if line.startswith("## "):
            skipping = line.startswith(TIMING_SECTIONS)
        if not skipping:
            out.append(_SECONDS.sub("<time>", line))
    return out


def metrics_rows(path: Path) -> tuple[list[str], dict[str, list[str]]]:
    """metrics.md's table: (header less wall_s, run -> its cells less wall_s)."""
    rows = [[c.strip() for c in line.strip().strip("|").split("|")]
            for line in path.read_text().splitlines() if line.startswith("| ")]
    header, body = rows[0], rows[1:]
    keep = [k for k, name in enumerate(header) if name != "wall_s"]
    return [header[k] for k in keep], {r[0]: [r[k] for k in keep] for r in body}


def snapshot(out: Path) -> str:
    """What the comparison reads of an output directory, as one text:
    REPORT.md's lines less its timing, then metrics.md's rows less wall_s."""
    header, rows = metrics_rows(out / "metrics.md")
    table = [" | ".join(header)] + [" | ".join(rows[run]) for run in sorted(rows)]
    return "\n".join(report_lines(out / "REPORT.md") + ["", "## metrics.md less wall_s"] + table) + "\n"


def main(argv: list[str]) -> int:
    if len(argv) == 2 and argv[0] == "--snapshot":
        sys.stdout.write(snapshot(Path(argv[1])))
        return 0
    before, after = Path(argv[0]), Path(argv[1])
    lines = [d for d in difflib.unified_diff(report_lines(before / "REPORT.md"),
                                             report_lines(after / "REPORT.md"), "before", "after",
                                             lineterm="", n=0)
             if d.startswith(("+", "-")) and not d.startswith(("+++", "---"))]
    print("\n".join(lines))
    head_b, rows_b = metrics_rows(before / "metrics.md")
    head_a, rows_a = metrics_rows(after / "metrics.md")
    cells = 0
    if head_b != head_a:
        print("metrics.md: the columns differ")
        cells += 1
    for run in sorted(set(rows_b) & set(rows_a)):
        for name, b, a in zip(head_b, rows_b[run], rows_a[run]):
            if b != a:
                print(f"metrics.md {run} {name}: {b} -> {a}")
                cells += 1
    only = sorted(set(rows_b) ^ set(rows_a))
    if only:
        print(f"metrics.md: runs in one only: {', '.join(only)}")
    changed = sum(d.startswith("-") for d in lines)
    print(f"{changed} lines differ, {cells} cells differ")
    return int(bool(changed or cells))


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
