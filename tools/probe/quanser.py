"""Family "Quanser double, failing writes": the card's writes fail from a
random period on; the outputs must be 0 V and disabled after the stop."""

from __future__ import annotations

import copy
import math
import random
import sys
import time
import traceback
from pathlib import Path

from .common import DOUBLE, same

def task_quanser(payload, tmp: Path):
    if str(DOUBLE) not in sys.path:
        sys.path.insert(0, str(DOUBLE))
    from quanser.hardware import _device

    import heli
    from heli.errors import HardwareError, HeliError, SafeStopError
    from heli.hardware import LED_WATCHDOG, QuanserAero2
    from heli.realtime import SafetyLimits, load_log, run

    t_fail, n, m, k, watchdog, duration = payload
    s = heli.preset("exp_b_proposed").with_({"fault.Tf": 0.3})
    dev = _device.install(heli.preset("exp_b_proposed"))
    limits = SafetyLimits.for_scenario(s, watchdog_s=watchdog, overrun_budget=None)
    kinds = {kind: c for kind, c in (("analog", n), ("digital", m), ("other", k)) if c}
    armed = []

    def status(st) -> None:
        if st.t >= t_fail and not armed:
            dev.fail_writes.update(kinds)
            armed.append(len(dev.history))

    log = tmp / "q.helilog"
    log.unlink(missing_ok=True)
    error, report = None, None
    try:
        report = run(s, QuanserAero2("0"), duration, 500.0, log, safety=limits, status=status,
                     status_interval=0.002)
    except HeliError as e:
        error = e
    except BaseException:  # noqa: BLE001
        return "crash", f"{payload}: " + traceback.format_exc(limit=6)
    outs = [copy.deepcopy(dev.outputs)]
    time.sleep(0.2)
    outs.append(copy.deepcopy(dev.outputs))
    where = f"fail from t = {t_fail:.3f} s: analog {n}, digital {m}, LED {k}, watchdog {watchdog} s"
    for when, o in zip(("at once", "0.2 s later"), outs):
        if o["analog"] != {0: 0.0, 1: 0.0} or o["digital"] != {0: 0, 1: 0}:
            return "wrong-silent", f"{where}: motors live {when} after the stop: {o}"
    kinds_seen = [h[0] for h in dev.history]
    failed = {kd: kinds_seen.count(kd + "_failed") for kd in ("analog", "digital", "other")}
    expired = "watchdog_expired" in kinds_seen
    stop = (error.stop.to_dict() if isinstance(error, SafeStopError) and error.stop is not None else
            report.stop if report is not None else None)
    try:
        end = load_log(log).end
    except HeliError as e:
        return "data lost", f"{where}: the log does not load: {e}"
    if end is None:
        return "data lost", f"{where}: the log has no end record"
    if stop is None:
        stop = end["stop"]
    if not same(end["stop"], stop):
        return "data lost", f"{where}: the log's stop record {end['stop']} differs from the error's {stop}"
    stop_failed = not (stop["zero_volts"] and stop["disabled"])
    if isinstance(error, SafeStopError) != bool(stop["errors"]):
        return "wrong-silent", f"{where}: {type(error).__name__ if error else 'no error'} with stop {stop}"
    if (failed["analog"] or failed["digital"] > 2 or failed["other"] or expired) and error is None:
        return "wrong-silent", f"{where}: writes failed ({failed}, expired {expired}) but run returned normally"
    # the stop record against the card's history
    writes = [h for h in dev.history if h[0] in ("analog", "digital")]
    last = {kd: next((v for kk, v in reversed(writes) if kk == kd), None) for kd in ("analog", "digital")}
    if stop["zero_volts"] and last["analog"] != {0: 0.0, 1: 0.0}:
        return "wrong-silent", f"{where}: stop says 0 V confirmed, last analog write {last['analog']}"
    if stop["disabled"] and last["digital"] != {0: 0, 1: 0}:
        return "wrong-silent", f"{where}: stop says disabled, last digital write {last['digital']}"
    if stop_failed:
        if stop["watchdog"] != "expired" or "watchdog_stop" in kinds_seen or not expired:
            return "wrong-silent", f"{where}: failed stop not left to the watchdog: {stop}"
        if tuple(outs[0]["other"].values()) != LED_WATCHDOG:
            return "wrong-silent", f"{where}: failed stop, outputs not in the expiry state: {outs[0]}"
    # retries: 3 tries each, when the run's error was the loop's failed analog write
    loop_write_failed = isinstance(getattr(error, "run_error", error), HardwareError) and \
        "write_analog" in str(getattr(error, "run_error", error)) and not expired
    if loop_write_failed and armed:
        want_zero = (n - 1) < 3
        want_disabled = m < 3
        if (stop["zero_volts"], stop["disabled"]) != (want_zero, want_disabled):
            return "wrong-silent", (f"{where}: after {n} analog / {m} digital failures the stop gave "
                                    f"0 V {stop['zero_volts']}, disabled {stop['disabled']}; 3 tries "
                                    f"each should give {want_zero}, {want_disabled}")
    if error is None:
        return "clean", f"completed ({report.reason})"
    return "clean", type(error).__name__ + (" (watchdog cut the outputs)" if stop_failed else "")



def gen_quanser(rng: random.Random, n: int) -> list:
    counts = [0, 1, 2, 3, 4, 5, math.inf]
    out = []
    for _ in range(n):
        a, d = rng.choice(counts), rng.choice(counts)
        if a == d == 0:
            a = rng.choice(counts[1:])
        k = rng.choice([0, 0, 0, 1, math.inf])
        out.append((round(rng.uniform(0.02, 0.45), 3), a, d, k, rng.choice([0.05, 0.1, 0.2]), 0.6))
    return out

