"""The metrics table: one row per run, every metric of ``heli.Result``
(per-channel and per-state metrics one column each), as CSV (full precision)
and Markdown (3 significant digits)."""

from __future__ import annotations

import csv
import os
from collections.abc import Iterable
from typing import Any

from ...io.atomic import atomic_open
from ...run.result import METRIC_TABLE, describe_divergence

__all__ = ["COLUMNS", "row_of", "write_csv", "write_markdown", "markdown_table"]

#: metric -> suffixes of its columns ("" for a scalar): the component's index
#: in the core's order (its metric table, metrics.rs), the same columns as a
#: sweep's table (``tracking_rms_post_0`` is pitch); heli.run.units names them.
COLUMNS: dict[str, tuple[str, ...]] = {
    e["name"]: tuple(str(k) for k in range(len(e["components"]))) or ("",) for e in METRIC_TABLE
}
_LEAD = ("run", "set", "cases", "status", "t_end", "wall_s")


def row_of(run_id: str, members: list[tuple[str, str]], metrics: dict, t_end: float,
           seconds: float) -> dict:
    sets = sorted({s for s, _ in members})
    row: dict[str, Any] = {"run": run_id, "set": " ".join(sets),
           "cases": " ".join(sorted({c for _, c in members})),
           "status": "diverged" if metrics.get("diverged") else "ok",
           "t_end": t_end, "wall_s": round(seconds, 2)}
    for name in list(COLUMNS) + [k for k in metrics if k not in COLUMNS]:
        value = metrics.get(name)
        parts = COLUMNS.get(name) or (tuple(str(k) for k in range(len(value)))
                                      if isinstance(value, (list, tuple)) else ("",))
        values = list(value) if isinstance(value, (list, tuple)) else [value] * len(parts)
        if len(values) != len(parts):
            values = [None] * len(parts)
        for p, v in zip(parts, values):
            row[f"{name}_{p}" if p else name] = v
    return row


def _columns(rows: list[dict]) -> list[str]:
    cols = list(_LEAD)
    for r in rows:
        cols += [k for k in r if k not in cols]
    return cols


def write_csv(path: str | os.PathLike, rows: Iterable[dict]) -> None:
    rows = list(rows)
    with atomic_open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=_columns(rows), restval="")
        w.writeheader()
        for r in rows:
            w.writerow({k: ("" if v is None else v) for k, v in r.items()})


def _cell(v) -> str:
    if v is None:
        return "n/a"
    if isinstance(v, bool):
        return str(v).lower()
    if isinstance(v, float):
        return f"{v:.3g}"
    return str(v)


def markdown_table(headers, rows) -> list[str]:
    """The lines of a Markdown table, ``|`` in a cell escaped."""
    esc = lambda s: str(s).replace("|", "\\|")  # noqa: E731
    return ["| " + " | ".join(esc(h) for h in headers) + " |", "|" + "---|" * len(headers),
            *("| " + " | ".join(esc(c) for c in r) + " |" for r in rows)]


def _cells(r: dict, cols: list[str]) -> list[str]:
    """A row's cells; a diverged run shows its divergence, never its numbers."""
    if r.get("status") != "diverged":
        return [_cell(r.get(c)) for c in cols]
    what = describe_divergence({**r, "diverged": True}) or "diverged"
    return [what if c == "status" else _cell(r.get(c)) if c in _LEAD else "-" for c in cols]


def write_markdown(path: str | os.PathLike, rows: Iterable[dict], title: str) -> None:
    rows = list(rows)
    cols = _columns(rows)
    lines = [f"# {title}", "",
             "One row per distinct run (`cases`: every case it stands for in its set). Units: "
             "rad (tracking, e1, e2), rad/s (e3, e4), s (times), V (peaks); lambda is "
             "dimensionless; network shares are fractions (`heli.run.networks`). `n/a`: not defined "
             "(e.g. not settled). A diverged run shows where and why it diverged in `status`, and "
             "no numbers. Full precision in metrics.csv.", "",
             *markdown_table(cols, (_cells(r, cols) for r in rows))]
    with atomic_open(path, "w") as f:
        f.write("\n".join(lines) + "\n")
