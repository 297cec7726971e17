"""The sweep subcommands of ``heli``:

- ``heli sweep spec.toml --out results.parquet [--workers N] [--scheduler ADDRESS] [--resume]
  [--max-runs N]``
- ``heli plot-sweep results.parquet [--x PATH --y PATH --metric NAME] [--hist NAME] [--out fig.png]``

Registered through ``heli.cli._SUBCOMMANDS`` as ``heli.sweep.cli:register``.
"""

from __future__ import annotations

import argparse
import re
from pathlib import Path

from ..errors import ConfigError, HeliError
from ..io.extras import require

__all__ = ["register", "SCHEDULER_TIMEOUT_S"]

#: How long ``--scheduler`` waits for the scheduler to answer, s.
SCHEDULER_TIMEOUT_S = 10.0
#: A scheduler's address: [protocol://]host:port, the host a name, IPv4 or [IPv6].
_ADDRESS = re.compile(r"^(?:(?:tcp|tls|ws|wss|ucx)://)?(?:[A-Za-z0-9.-]+|\[[0-9A-Fa-f:.]+\]):\d{1,5}$")


def _client(address: str):
    """A Dask client of the scheduler at ``address``, or a HeliError saying why not."""
    if not _ADDRESS.match(address) or not 0 < int(address.rsplit(":", 1)[1]) < 65536:
        raise ConfigError("--scheduler", address, f"--scheduler {address!r} is not a scheduler's "
                          "address: [tcp://]HOST:PORT, e.g. tcp://10.0.0.5:8786")
    from dask.distributed import Client

    try:
        return Client(address, timeout=SCHEDULER_TIMEOUT_S)
    except (OSError, ValueError, TimeoutError) as e:
        raise HeliError(f"--scheduler {address}: cannot reach the scheduler ({e})") from None


def _summary(frame) -> str:
    counts = frame["status"].value_counts().to_dict()
    return ", ".join(f"{counts.get(s, 0)} {s}" for s in ("ok", "diverged", "invalid"))


def _cmd_sweep(args: argparse.Namespace) -> int:
    from ..io.atomic import check_target
    from ..io.paths import output_directory
    from .checkpoint import checkpoint_dir, discard
    from .runner import sweep
    from .spec import load_spec
    from .storage import require_format, save
    from .table import frame_of

    spec = load_spec(args.spec)
    out = Path(args.out)
    wanted = "parquet" if spec.keep == "metrics" else "netcdf or zarr"
    if (require_format(out) == "parquet") != (spec.keep == "metrics"):  # its modules, before running
        raise HeliError(f"keep = {spec.keep!r} writes {wanted}; --out {out} does not")
    if args.scheduler is not None:
        require("heli sweep --scheduler", "sweep", "dask.distributed")
    output_directory(out.parent)
    check_target(out, directory=require_format(out) == "zarr")  # before the first run
    parts = checkpoint_dir(out)
    resumed = parts.exists()
    options = {"workers": args.workers, "checkpoint": parts, "resume": args.resume,
               "max_runs": args.max_runs, "progress": args.verbose >= 1}
    if args.scheduler is None:
        result = sweep(**spec.kwargs(), **options)
    else:
        with _client(args.scheduler) as client:
            result = sweep(**spec.kwargs(), executor=client.get_executor(), **options)
    save(result, out)
    discard(parts)  # the results are written: the checkpoint has done its work
    frame = frame_of(result)
    note = f", resumed from {parts}" if resumed else ""
    print(f"{args.spec}: {len(frame)} runs ({_summary(frame)}){note}; wrote {out}")
    return 0


def _cmd_plot(args: argparse.Namespace) -> int:
    from ..cli import headless_matplotlib

    headless_matplotlib()  # before plots imports pyplot
    from ..io.paths import inside
    from .plots import plot_sweep
    from .storage import load
    from .table import frame_of

    results = load(args.results)
    frame = frame_of(results)
    what = args.metric or args.hist
    source = Path(args.results)
    out = Path(args.out) if args.out else inside(source.parent, f"{source.stem}.{what}.png")
    plot_sweep(frame, out, x=args.x, y=args.y, metric=args.metric, hist=args.hist)
    print(f"wrote {out}")
    return 0


def register(sub) -> None:
    """Add ``sweep`` and ``plot-sweep`` to the ``heli`` subparsers."""
    from .plan import MAX_RUNS

    s = sub.add_parser("sweep", help="run a parameter sweep from a spec file (docs/sweeps.md)")
    s.add_argument("spec", help="sweep spec .toml")
    s.add_argument("--out", required=True, help="results file: .parquet (keep = 'metrics'), "
                   ".nc or .zarr (keep = 'trajectories')")
    s.add_argument("--workers", type=int, default=None,
                   help="threads per batch (default: every core here; 1 per chunk on a scheduler)")
    s.add_argument("--scheduler", metavar="ADDRESS", default=None,
                   help="run on a Dask cluster, e.g. tcp://10.0.0.5:8786")
    s.add_argument("--resume", action="store_true",
                   help="continue an interrupted sweep from its checkpoint (OUT.parts/): "
                   "run only the missing runs")
    s.add_argument("--max-runs", type=int, default=MAX_RUNS, metavar="N",
                   help=f"refuse a sweep of more runs than this (default {MAX_RUNS:,})")
    s.set_defaults(func=_cmd_sweep)

    p = sub.add_parser("plot-sweep", help="heat map / histogram of sweep results")
    p.add_argument("results", help="results file written by `heli sweep` (.parquet, .nc, .zarr)")
    p.add_argument("--x", metavar="PATH", help="swept parameter on the horizontal axis")
    p.add_argument("--y", metavar="PATH", help="swept parameter on the vertical axis")
    p.add_argument("--metric", metavar="NAME", help="metric of the heat map, e.g. tracking_rms_post_0")
    p.add_argument("--hist", metavar="NAME", help="metric to histogram")
    p.add_argument("--out", help="figure file (default: beside the results, named after the metric)")
    p.set_defaults(func=_cmd_plot)
