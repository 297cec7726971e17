"""``heli identify``: fit a twin's ``[plant]`` to logged experiments and
write it as a scenario TOML (with the report beside it), or, with
``--validate``, predict a held-out experiment with a twin and print its
NRMSE and step metrics (docs/identification.md)."""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

from ..errors import ConfigError, FileError, HeliError

__all__ = ["register", "format_fit"]

#: The step metrics printed, with their units.
METRICS = (("liftoff", "s"), ("rise", "s"), ("period", "s"), ("overshoot", "%"), ("final", "rad"),
           ("rotor0_t63", "s"), ("rotor0_t90", "s"), ("rotor0_final_current", "A"),
           ("rotor1_t63", "s"), ("rotor1_t90", "s"), ("rotor1_final_current", "A"))


def _num(v: Any) -> str:
    return "n/a" if v is None or (isinstance(v, float) and not math.isfinite(v)) else f"{v:.4g}"


def format_fit(fit: Any) -> str:
    """An experiment's NRMSE per channel and its step metrics, measured
    against predicted, as lines of text."""
    lines = [f"{fit.experiment.name}: NRMSE " + ", ".join(f"{k} {v:.2%}" for k, v in fit.nrmse.items())]
    for name, unit in METRICS:
        m, p = fit.metrics.get(name), fit.predicted.get(name)
        if m is None and p is None:
            continue
        diff = "" if m is None or p is None else f" ({p - m:+.3g} {unit})"
        lines.append(f"  {name:22s} measured {_num(m):>9s}  predicted {_num(p):>9s} {unit}{diff}")
    return "\n".join(lines)


def _pairs(items: list[str] | None, what: str) -> dict[str, str]:
    out = {}
    for item in items or ():
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise ConfigError(what, item, f"--{what} takes KEY=VALUE, got {item!r}")
        out[key] = value
    return out


def _floats(pairs: dict[str, str], what: str) -> dict[str, float]:
    out = {}
    for key, value in pairs.items():
        try:
            out[key] = float(value)
        except ValueError:
            raise ConfigError(f"{what}.{key}", value, f"--{what} {key}={value!r}: the value must be a number") from None
    return out


def _experiments(args: argparse.Namespace) -> list:
    from .formats import read_experiment

    mapping = {k: (None if v in ("", "none") else v) for k, v in _pairs(args.map, "map").items()}
    options = {"mapping": mapping} if mapping else {}
    return [read_experiment(path, args.format, **options) for path in args.files]


def _cmd_identify(args: argparse.Namespace) -> int:
    from ..cli import headless_matplotlib
    from . import fit

    if args.validate:
        return _cmd_validate(args)
    if not args.files:
        raise HeliError("heli identify needs at least one experiment file (or --validate FILE --params TOML)")
    if not args.out:
        raise HeliError("heli identify needs --out TWIN.toml to write the identified scenario to")
    experiments = _experiments(args)
    free = args.free.split(",") if args.free else None
    ident = fit(experiments, free=free, fixed=_floats(_pairs(args.fixed, "fixed"), "fixed"),
                liftoff_weight=0.0 if args.no_liftoff else 1.0)
    for note in ident.notes:
        print(f"note: {note}")
    for name, p in ident.parameters.items():
        print(f"{name:16s} = {p['value']:.6g}  (stderr {p['stderr']:.2g}, effective {p['stderr_effective']:.2g})")
    for name, why in ident.not_identifiable.items():
        print(f"{name:16s}   not identifiable from these data: {why}")
    for a, b, r in ident.combinations:
        print(f"{a} and {b} are identified only in combination (correlation {r:+.4f})")
    for f in ident.fits:
        print(format_fit(f))
    ident.save(args.out)
    print(f"wrote {args.out} and {Path(args.out).with_name(Path(args.out).stem + '.identification.json')} "
          f"({ident.seconds:.1f} s)")
    if args.plot:
        headless_matplotlib()
        from ..io.atomic import save_figure

        save_figure(ident.plot(), args.plot, dpi=110)
        print(f"wrote {args.plot}")
    return 0


def _cmd_validate(args: argparse.Namespace) -> int:
    from ..config import load_scenario
    from ..io.loading import read_json, reading
    from . import validate
    from .model import Sensors

    if not args.params:
        raise HeliError("heli identify --validate needs --params TWIN.toml (what heli identify wrote)")
    plant = load_scenario(args.params).plant
    side = Path(args.params).with_name(Path(args.params).stem + ".identification.json")
    sensors = Sensors()
    if side.exists():
        report = read_json(side, "identification report")
        with reading(side, "identification report"):
            s = report["sensors"]
            values = (float(s["speed_unit"]), float(s["current_lag"]))
        if not all(math.isfinite(v) and v >= 0 for v in values):
            raise FileError(side, f"{str(side)!r}: the report's sensors must be finite numbers >= 0, "
                            f"got {s!r}")
        sensors = Sensors(*values)
    args.files = [args.validate]
    for experiment in _experiments(args):
        print(format_fit(validate(plant, experiment, sensors)))
    return 0


def register(sub) -> None:
    """Add ``heli identify`` to the ``heli`` command's subparsers."""
    from .formats import FORMATS, RECORDINGS

    s = sub.add_parser("identify", help="fit a twin's plant to logged experiments (docs/identification.md)",
                       description="Identify a machine from its logs: least squares on trajectories simulated "
                       "by heli's core, the rotors from speed and current, then the body from its angles. "
                       f"A FILE may be a shipped recording: {', '.join(RECORDINGS)}.")
    s.add_argument("files", nargs="*", metavar="FILE", help="experiments (.helilog, or CSV: aero2-csv)")
    s.add_argument("--format", choices=FORMATS, help="the files' format (default: from the suffix)")
    s.add_argument("--free", help="comma-separated parameters to fit (default: the rotor's and the body's, "
                   "docs/identification.md), e.g. Kpp,pivot.KG,rotor.Rm,speed_unit")
    s.add_argument("--fixed", action="append", metavar="KEY=VALUE", help="set a plant key before fitting")
    s.add_argument("--map", action="append", metavar="SIGNAL=COLUMN",
                   help="CSV: the column of a signal (t, u0, u1, pitch, yaw, speed0, speed1, current0, "
                   "current1); 'none' drops it")
    s.add_argument("--no-liftoff", action="store_true", help="do not fit the lift-off time")
    s.add_argument("--out", help="the scenario TOML to write (the report goes beside it)")
    s.add_argument("--plot", metavar="PNG", help="also draw the measured against the fitted trajectories")
    s.add_argument("--validate", metavar="FILE", help="predict this held-out experiment with --params")
    s.add_argument("--params", metavar="TOML", help="the twin to validate (what heli identify wrote)")
    s.set_defaults(func=_cmd_identify)
