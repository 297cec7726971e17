"""The probe's report: one Markdown table of outcomes per family (tries,
then each outcome class), the date, the machine and the time taken, the kinds
of clean outcome, and every try that was not clean with its input."""

from __future__ import annotations

import os
import platform
import time
from collections import Counter

from .common import CATEGORIES

__all__ = ["render"]


def render(table, times, total, args) -> str:
    import heli

    order = list(table)
    lines = ["| probe | tries | clean errors | wrong-silent | crashes | hangs | data lost |",
             "|---|---:|---:|---:|---:|---:|---:|"]
    sums = Counter()
    for name in order:
        res = table.get(name, [])
        c = Counter(cat for cat, _ in res)
        sums.update(c)
        sums["tries"] += len(res)
        lines.append(f"| {name} | {len(res)} | " + " | ".join(str(c[k]) for k in CATEGORIES) + " |")
    lines.append(f"| **all** | **{sums['tries']}** | " + " | ".join(f"**{sums[k]}**" for k in CATEGORIES) + " |")
    head = [f"# heli probes ({'quick' if args.quick else 'full'}, seed {args.seed})", "",
            f"`python -m tools.probe{' --quick' if args.quick else ''} --seed {args.seed}`; heli "
            f"{heli.__version__}, Python {platform.python_version()}, {platform.machine()}, "
            f"{os.cpu_count()} cores; {time.strftime('%Y-%m-%d %H:%M')}; {total:.0f} s "
            f"(setup {times.get('setup', 0):.0f} s).", ""]
    notes = ["", "## Clean outcomes, by kind", ""]
    for name in order:
        c = Counter(note.split(":")[0][:60] for cat, note in table.get(name, []) if cat == "clean")
        if c:
            notes.append(f"- {name} ({times.get(name, 0):.0f} s): "
                         + ", ".join(f"{k} {v}" for k, v in c.most_common(8)))
    found = ["", "## Everything not clean", ""]
    any_found = False
    for name in order:
        bad = [(cat, note) for cat, note in table.get(name, []) if cat != "clean"]
        if not bad:
            continue
        any_found = True
        found.append(f"### {name}: {len(bad)}")
        found.append("")
        for cat, note in bad[:12]:
            found.append(f"- **{cat}**: " + note.strip().replace("\n", "\n  "))
        if len(bad) > 12:
            found.append(f"- ... and {len(bad) - 12} more")
        found.append("")
    if not any_found:
        found.append("Nothing: every try was clean.")
    return "\n".join(head + lines + notes + found) + "\n"
