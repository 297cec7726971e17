"""Every number that README.md and docs/*.md quote from a simulation is checked
against a fresh run of the current code.

Syntax of a quote
=================

A quote is a value in the prose followed, on the same line, by an HTML comment
(invisible when the Markdown is rendered) that names the run and the metric::

    VALUE[ UNIT]<!-- = RUN: METRIC[ *SCALE] -->

    0.97 s<!-- = case_b_proposed_measured: lambda_settle_time -->
    16.3<!-- = case_b_proposed_measured: tracking_rms_post[0] *1000 -->
    20.0 s<!-- = case_b_proposed_measured {"sensor.noise": 0.001, "sensor.seed": 7}: lambda_settle_time -->
    0.50<!-- = meas_b: lambda_hat_min(Tf, end) -->

VALUE
    A decimal number as written, ``-`` allowed, an exponent allowed
    (``0.97``, ``3660``, ``2.8e4``), not preceded by a letter, digit or dot;
    or the word ``never``, which says the metric is None in a run that did not
    diverge (lambda_hat did not settle by the end of the run).
UNIT
    Optional: whatever letters, ``%`` and ``/`` stand between VALUE and the
    comment (``s``, ``mrad``, ``V``), with spaces; it is not checked.
RUN
    ``PRESET`` (a name of ``heli.presets()``), ``PRESET {JSON}`` (the preset
    with ``Scenario.with_(JSON)``: dotted paths, a section path takes a whole
    table), or ``NAME``, a run defined in the same file by a definition
    comment::

        <!-- run NAME = PRESET -->
        <!-- run NAME = PRESET {JSON} -->

    NAME is a Python identifier that is not a preset name, defined once per
    file; definitions are themselves invisible and may stand anywhere.
METRIC
    A key of ``heli.run.result.METRIC_WIDTHS`` (``Result.metrics``); a list metric
    (width 2 per channel, 4 per state) takes an index, ``tracking_rms_post[0]``
    (0 = pitch, 1 = yaw). Or a derived quantity of the lambda_hat trajectory
    (``DERIVED`` below), with arguments.
SCALE
    Optional: ``*1000`` (rad -> mrad), ``*100``, ``*1e3``: the metric is
    multiplied by it before the comparison.

Check: each distinct RUN (same scenario apart from its name) is simulated once,
in two ``heli._core.run_batch`` calls on every core (with trajectories only for
the runs a derived quantity needs); VALUE must equal the metric times
SCALE rounded to VALUE's last written digit (``0.97`` to 0.01, ``3660`` to 1,
``2.8e4`` to 1e3; half-even, as ``format`` rounds). A diverged run's metrics
are None (``heli.simulate``): quoting one fails with ``Result.divergence``,
except ``t_diverged``, ``diverged_value``, ``diverged_bound``, ``t_last`` and
the derived quantities, which are read up to its last sane sample.

Derived quantities
==================

Times ``a``, ``b`` are in seconds from t = 0, written as a number, ``Tf`` (the
scenario's ``fault.Tf``), ``Tf+x``, ``Tf-x`` or ``end`` (the last recorded
sample). Each is computed from the recorded lambda_hat (``simulation.record_dt``
apart, the samples with a <= t <= b):

``lambda_hat_min(a, b)``, ``lambda_hat_max(a, b)``
    its least and greatest value;
``lambda_hat_argmin(a, b)``, ``lambda_hat_argmax(a, b)``
    when that value is first reached, in seconds *after a* (so
    ``lambda_hat_argmin(Tf, end)`` is "s after the fault");
``lambda_hat_at(a)``
    its value at the first sample at or after a;
``lambda_hat_time_below(v, a, b)``
    how long it is below v within [a, b]: the samples below v times the
    record step.

Run this file as a script (``python tests/test_quoted_numbers.py``) to print
every quote beside the value the current code gives.
"""

from __future__ import annotations

import json
import re
import sys
from dataclasses import dataclass
from decimal import ROUND_HALF_EVEN, Decimal
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import heli
from heli._core import run_batch
from heli.run.result import METRIC_WIDTHS, describe_divergence
from heli.run.simulate import _metrics

#: One pytest-xdist worker (pyproject.toml: -n auto --dist loadgroup) takes
#: every test of this file, so that its module-scoped runs are made once.
pytestmark = pytest.mark.xdist_group("test_quoted_numbers")

ROOT = Path(__file__).resolve().parent.parent
#: The files whose quotes are checked.
FILES = (ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md")))

#: Metrics a diverged run still has (the core's outcome of the run).
OUTCOME = ("t_diverged", "diverged_value", "diverged_bound", "t_last")
DERIVED = ("lambda_hat_min", "lambda_hat_max", "lambda_hat_argmin", "lambda_hat_argmax",
           "lambda_hat_at", "lambda_hat_time_below")
#: Number of arguments of each derived quantity.
DERIVED_ARITY = {"lambda_hat_min": 2, "lambda_hat_max": 2, "lambda_hat_argmin": 2,
                 "lambda_hat_argmax": 2, "lambda_hat_at": 1, "lambda_hat_time_below": 3}

_NUMBER = r"-?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?"
#: A quote: VALUE, UNIT, then the comment "<!-- = RUN: METRIC [*SCALE] -->".
QUOTE = re.compile(
    rf"(?<![\w.])(?P<value>{_NUMBER}|never)(?P<unit>[ \t]*[A-Za-z%/]*[ \t]*)"
    r"<!--\s*=\s*(?P<run>(?:(?!-->).)+?)\s*:\s*(?P<metric>[A-Za-z_]\w*(?:\[[^\]]*\]|\([^)]*\))?)"
    r"\s*(?:\*\s*(?P<scale>" + _NUMBER + r"))?\s*-->")
#: Any comment that means to be a quote or a run definition (to catch typos).
MARKER = re.compile(r"<!--\s*(?:=|run\b)")
DEFINITION = re.compile(r"<!--\s*run\s+(?P<name>[A-Za-z_]\w*)\s*=\s*(?P<run>(?:(?!-->).)+?)\s*-->")
RUN_SPEC = re.compile(r"^(?P<preset>[A-Za-z_]\w*)\s*(?P<json>\{.*\})?$")
TIME = re.compile(r"^(?:(?P<base>Tf|end)(?P<off>[-+]\d+(?:\.\d+)?)?|(?P<abs>\d+(?:\.\d+)?))$")


@dataclass(frozen=True)
class Quote:
    where: str          # "docs/x.md:12"
    value: str          # as written
    run: str            # the run's key (config_key)
    label: str          # the run as written, for messages
    metric: str         # the name
    index: int | None   # for list metrics
    args: tuple[str, ...]  # for derived quantities
    scale: str | None


def config_key(scenario: heli.Scenario) -> str:
    data = scenario.to_dict()
    data.pop("name"), data.pop("description")
    return json.dumps(data, sort_keys=True)


def _scenario(spec: str, defined: dict[str, heli.Scenario]) -> heli.Scenario:
    m = RUN_SPEC.match(spec.strip())
    if not m:
        raise ValueError(f"run {spec!r} is not PRESET, PRESET {{JSON}} or a defined NAME")
    name, js = m["preset"], m["json"]
    if js is None and name in defined:
        return defined[name]
    if name not in heli.presets():
        raise ValueError(f"{name!r} is neither a preset nor a run defined in this file")
    overrides = json.loads(js) if js else {}
    if not isinstance(overrides, dict):
        raise ValueError(f"the overrides of {spec!r} are not a JSON object")
    return heli.preset(name).with_(overrides)


def _metric(text: str) -> tuple[str, int | None, tuple[str, ...]]:
    m = re.match(r"^(?P<name>\w+)(?:\[(?P<index>[^\]]*)\]|\((?P<args>[^)]*)\))?$", text)
    if not m:
        raise ValueError(f"metric {text!r} is not NAME, NAME[i] or NAME(args)")
    name = m["name"]
    if name in DERIVED:
        args = tuple(a.strip() for a in (m["args"] or "").split(",")) if m["args"] else ()
        if m["index"] is not None or len(args) != DERIVED_ARITY[name]:
            raise ValueError(f"{name} takes {DERIVED_ARITY[name]} arguments in (), got {text!r}")
        for a in args[1:] if name == "lambda_hat_time_below" else args:
            if not TIME.match(a):
                raise ValueError(f"{text!r}: time {a!r} is not a number, Tf, Tf+x, Tf-x or end")
        if name == "lambda_hat_time_below":
            float(args[0])
        return name, None, args
    if name not in METRIC_WIDTHS:
        raise ValueError(f"unknown metric {name!r} (not in METRIC_WIDTHS nor {', '.join(DERIVED)})")
    width = METRIC_WIDTHS[name]
    if m["args"] is not None:
        raise ValueError(f"{name} is a metric of the core, not a derived quantity: no ()")
    if width == 0:
        if m["index"] is not None:
            raise ValueError(f"{name} is a number: no index")
        return name, None, ()
    if m["index"] is None or not m["index"].strip().isdigit() or int(m["index"]) >= width:
        raise ValueError(f"{name} is a list of {width}: it needs an index [0..{width - 1}]")
    return name, int(m["index"]), ()


def collect(files=FILES) -> tuple[list[Quote], dict[str, heli.Scenario], list[str]]:
    """Every quote of the files, the scenario of each distinct run, and the
    markers that do not parse ("file:line: why")."""
    quotes, runs, errors = [], {}, []
    for path in files:
        rel = path.relative_to(ROOT).as_posix()
        defined: dict[str, heli.Scenario] = {}
        lines = path.read_text(encoding="utf-8").splitlines()
        for no, line in enumerate(lines, 1):  # definitions first: usable above them
            for d in DEFINITION.finditer(line):
                try:
                    if d["name"] in defined or d["name"] in heli.presets():
                        raise ValueError(f"run {d['name']!r} is defined twice or is a preset name")
                    defined[d["name"]] = _scenario(d["run"], {})
                except Exception as e:  # noqa: BLE001 - reported as a test failure
                    errors.append(f"{rel}:{no}: {e}")
        for no, line in enumerate(lines, 1):
            for m in QUOTE.finditer(line):
                where = f"{rel}:{no}"
                try:
                    scenario = _scenario(m["run"], defined)
                    name, index, args = _metric(m["metric"])
                    if m["scale"] is not None and float(m["scale"]) <= 0:
                        raise ValueError("the scale must be > 0")
                except Exception as e:  # noqa: BLE001
                    errors.append(f"{where}: {e}")
                    continue
                key = config_key(scenario)
                runs.setdefault(key, scenario)
                quotes.append(Quote(where, m["value"], key, m["run"], name, index, args, m["scale"]))
            # a marker that QUOTE or DEFINITION did not take is a typo
            taken = [(m.start(), m.end()) for m in (*QUOTE.finditer(line), *DEFINITION.finditer(line))]
            for mk in MARKER.finditer(line):
                if not any(a <= mk.start() < b for a, b in taken):
                    errors.append(f"{rel}:{no}: marker does not parse: {line[mk.start():mk.start() + 80]!r}")
    return quotes, runs, errors


QUOTES, RUNS, ERRORS = collect()


# -- the runs -------------------------------------------------------------------


@dataclass
class Outcome:
    scenario: heli.Scenario
    raw_metrics: dict[str, Any]
    metrics: dict[str, Any]
    trajectory: dict[str, np.ndarray] | None

    @property
    def divergence(self) -> str | None:
        return describe_divergence(self.raw_metrics)


def simulate_all(runs: dict[str, heli.Scenario], quotes: list[Quote]) -> dict[str, Outcome]:
    """Every run once: one batch with trajectories (runs a derived quantity
    needs), one without."""
    derived = {q.run for q in quotes if q.metric in DERIVED}
    out: dict[str, Outcome] = {}
    for with_traj in (True, False):
        keys = [k for k in runs if (k in derived) == with_traj]
        if not keys:
            continue
        raws = run_batch([json.dumps(runs[k].to_dict()) for k in keys], trajectories=with_traj)
        for k, raw in zip(keys, raws):
            assert raw["status"] in ("ok", "diverged"), f"{runs[k].name}: {raw}"
            out[k] = Outcome(runs[k], raw["metrics"], _metrics(raw["metrics"]), raw.get("trajectory"))
    return out


def _time(text: str, o: Outcome, t: np.ndarray) -> float:
    m = TIME.match(text)
    if m["abs"] is not None:
        return float(m["abs"])
    base = o.scenario.fault.Tf if m["base"] == "Tf" else float(t[-1])
    return base + (float(m["off"]) if m["off"] else 0.0)


def derived(name: str, args: tuple[str, ...], o: Outcome) -> float:
    """A derived quantity of the lambda_hat trajectory (module docstring)."""
    t, lam = np.asarray(o.trajectory["t"]), np.asarray(o.trajectory["lambda_hat"])
    sane = np.isfinite(lam)
    if o.raw_metrics.get("t_last") is not None:
        sane &= t <= o.raw_metrics["t_last"] + 1e-12
    t, lam = t[sane], lam[sane]
    if name == "lambda_hat_at":
        a = _time(args[0], o, t)
        i = int(np.searchsorted(t, a - 1e-9))
        assert i < len(t), f"no sample at or after {a} s"
        return float(lam[i])
    if name == "lambda_hat_time_below":
        v, (a, b) = float(args[0]), (_time(x, o, t) for x in args[1:])
        w = (t >= a - 1e-9) & (t <= b + 1e-9)
        return float(np.count_nonzero(lam[w] < v)) * o.scenario.simulation.record_dt
    a, b = (_time(x, o, t) for x in args)
    w = (t >= a - 1e-9) & (t <= b + 1e-9)
    assert w.any(), f"no samples in [{a}, {b}] s"
    tw, lw = t[w], lam[w]
    if name == "lambda_hat_min":
        return float(lw.min())
    if name == "lambda_hat_max":
        return float(lw.max())
    i = int(lw.argmin() if name == "lambda_hat_argmin" else lw.argmax())
    return float(tw[i] - a)


def value_of(q: Quote, o: Outcome) -> float | None:
    """The number a quote stands for (before scaling), None for "never"."""
    if q.metric in DERIVED:
        return derived(q.metric, q.args, o)
    if o.divergence is not None and q.metric not in OUTCOME:
        raise AssertionError(f"{q.where}: {q.label} {o.divergence}: it has no {q.metric}")
    v = (o.raw_metrics if q.metric in OUTCOME else o.metrics)[q.metric]
    return v if v is None or q.index is None else v[q.index]


def rounded(v: float, q: Quote) -> Decimal:
    """v times the quote's scale, rounded to the quote's last digit."""
    scale = Decimal(q.scale) if q.scale else Decimal(1)
    exact = Decimal(v) * scale
    return exact.quantize(Decimal(1).scaleb(Decimal(q.value).as_tuple().exponent), ROUND_HALF_EVEN)


def check(q: Quote, o: Outcome) -> str | None:
    """Why the quote is wrong, or None."""
    v = value_of(q, o)
    what = f"{q.where}: {q.value} quotes {q.label}: {q.metric}" + \
        (f"[{q.index}]" if q.index is not None else f"({', '.join(q.args)})" if q.args else "")
    if q.value == "never":
        return None if v is None else f"{what} = {v!r}, not None"
    if v is None:
        return f"{what} is None (never)"
    r = rounded(v, q)
    return None if r == Decimal(q.value) else f"{what} = {v!r}{' *' + q.scale if q.scale else ''}, rounds to {r}"


# -- the tests ------------------------------------------------------------------


def test_every_marker_parses() -> None:
    assert not ERRORS, "\n".join(ERRORS)


def test_the_docs_quote_runs() -> None:
    # the quotes are found at all (a broken pattern would pass everything)
    assert len(QUOTES) >= 40 and len(RUNS) >= 10
    assert {q.where.split(":")[0] for q in QUOTES} >= {"docs/measured-signals.md", "docs/realtime.md"}


@pytest.fixture(scope="module")
def outcomes() -> dict[str, Outcome]:
    # Over 10 s (about 1-2 CPU-minutes): every run a doc quotes, most of them
    # 30 s presets at dt = 1e-4, each made once for all the quotes of it.
    return simulate_all(RUNS, QUOTES)


@pytest.mark.parametrize("q", QUOTES, ids=[f"{q.where}:{q.metric}" for q in QUOTES])
def test_quoted_number_is_the_run_s(q: Quote, outcomes) -> None:
    problem = check(q, outcomes[q.run])
    assert problem is None, problem


def test_parser_on_examples() -> None:
    """The syntax above, on lines made up for the test."""
    line = ('settles in 0.97 s<!-- = case_b_proposed_measured: lambda_settle_time --> and '
            '16.3 mrad<!-- = case_b_proposed {"sensor.noise": 0.001}: tracking_rms_post[1] *1000 -->, '
            'r1 = 0.8 and never<!-- = x: lambda_hat_min(Tf, end) -->')
    found = [(m["value"], m["unit"].strip(), m["run"], m["metric"], m["scale"]) for m in QUOTE.finditer(line)]
    assert found == [
        ("0.97", "s", "case_b_proposed_measured", "lambda_settle_time", None),
        ("16.3", "mrad", 'case_b_proposed {"sensor.noise": 0.001}', "tracking_rms_post[1]", "1000"),
        ("never", "", "x", "lambda_hat_min(Tf, end)", None),
    ]
    assert _metric("tracking_rms_post[1]") == ("tracking_rms_post", 1, ())
    assert _metric("lambda_hat_time_below(0.5, Tf, Tf+1)") == (
        "lambda_hat_time_below", None, ("0.5", "Tf", "Tf+1"))
    for bad in ("tracking_rms_post", "lambda_settle_time[0]", "lambda_hat_min(Tf)", "nope",
                "lambda_hat_at(later)"):
        with pytest.raises(ValueError):
            _metric(bad)
    q = Quote("x", "2.8e4", "", "", "peak_u", 1, (), None)
    assert rounded(28255.4, q) == Decimal("2.8e4") and rounded(28255.4, q) != Decimal("2.9e4")
    q = Quote("x", "16.3", "", "", "tracking_rms_post", 0, (), "1000")
    assert rounded(0.016314, q) == Decimal("16.3")


if __name__ == "__main__":  # print every quote beside the current value
    if ERRORS:
        print("\n".join(ERRORS))
    results = simulate_all(RUNS, QUOTES)
    bad = 0
    for quote in QUOTES:
        try:
            problem = check(quote, results[quote.run])
        except AssertionError as e:
            problem = str(e)
        try:
            value = value_of(quote, results[quote.run])
        except AssertionError:
            value = None
        bad += problem is not None
        print(("ok   " if problem is None else "FAIL ") + f"{quote.where} {quote.value} "
              f"{quote.metric}{[quote.index] if quote.index is not None else ''}{quote.args or ''} "
              f"= {value!r}" + ("" if problem is None else f"  <- {problem}"))
    print(f"{len(QUOTES)} quotes, {len(RUNS)} runs, {bad} wrong")
    sys.exit(1 if bad or ERRORS else 0)
