"""Families "heli run SIGINT / SIGTERM / SIGKILL": a real ``heli run`` in a
subprocess, signalled at a random instant."""

from __future__ import annotations

import random
import signal
import time
from pathlib import Path

from .common import finish, short, spawn

RUN_DURATION = 1.5          # s, heli run under signals
KILL_SLACK = 0.05           # s, measurement slack on the kill -9 loss


def make_log(tmp: Path) -> tuple[Path, float]:
    """A real log, and the start-up time of heli run (spawn to the log's header)."""
    log = tmp / "orig.helilog"
    t0 = time.time()
    p = spawn(["run", "exp_b_proposed", "--backend", "virtual", "--duration", "1", "--log", str(log),
                "--quiet", "--watchdog", "1", "--no-overrun-budget"], tmp)
    while not log.exists() and p.poll() is None:
        time.sleep(0.002)
    startup = time.time() - t0
    code, _, err = finish(p, 60)
    if code != 0:
        raise SystemExit(f"probe setup: heli run failed ({code}): {err}")
    return log, startup


def probe_signal(rng: random.Random, sig: signal.Signals, n: int, tmp: Path, startup: float):
    from heli.realtime import load_log

    results = []
    for i in range(n):
        log = tmp / f"sig-{sig.name}-{i}.helilog"
        delay = rng.uniform(0.3 * startup, startup + RUN_DURATION * 1.05)
        second = sig != signal.SIGKILL and rng.random() < 1 / 3
        gap = rng.uniform(0.0, 0.05)
        desc = f"{sig.name} at {delay:.3f} s after spawn" + (f", again {gap * 1e3:.0f} ms later" if second else "")
        p = spawn(["run", "exp_b_proposed", "--backend", "virtual", "--duration", str(RUN_DURATION),
                    "--log", str(log), "--quiet", "--watchdog", "1", "--no-overrun-budget"], tmp)
        spawned = time.time()
        while time.time() < spawned + delay and p.poll() is None:
            time.sleep(0.001)
        t_kill = time.time()
        if p.poll() is None:
            p.send_signal(sig)
            if second:
                time.sleep(gap)
                if p.poll() is None:
                    p.send_signal(sig)
        code, out, err = finish(p, 20 + RUN_DURATION)
        if code is None:
            results.append(("hang", f"{desc}: no exit within {20 + RUN_DURATION:g} s"))
            continue
        results.append(_judge_signal(sig, desc, code, err, log, t_kill, load_log))
    return results


def _judge_signal(sig, desc, code, err, log, t_kill, load_log):
    import heli

    if not log.exists():
        if sig == signal.SIGKILL or code in (-sig, 128 + sig, 1):
            return "clean", "stopped before the run began"
        return "crash", f"{desc}: no log, exit {code}: {short(err)}"
    try:
        r = load_log(log)
    except heli.HeliError as e:
        return "data lost", f"{desc}: the log does not load: {e}"
    rows = len(r.t)
    if sig == signal.SIGKILL:
        if r.end is not None:
            return "clean", "completed before the kill"
        rate, flush = r.meta["rate_hz"], r.meta.get("flush_interval", 0.1)
        t_last = (r.t[-1] + 1 / rate) if rows else 0.0
        lost = (t_kill - r.meta["started_unix"]) - t_last
        if lost > flush + KILL_SLACK:
            return "data lost", (f"{desc}: {rows} rows, last t = {t_last:.3f} s, killed at "
                                 f"{t_kill - r.meta['started_unix']:.3f} s: lost {lost:.3f} s > "
                                 f"{flush} s flush interval (+{KILL_SLACK} s slack)")
        return "clean", f"lost {lost * 1e3:.0f} ms"
    if r.end is None:
        return "crash", f"{desc}: exit {code}, the log has no end record (no safe stop recorded): {short(err)}"
    stop = r.end.get("stop") or {}
    if not (stop.get("zero_volts") and stop.get("disabled")):
        return "wrong-silent", f"{desc}: stop record {stop}: machine not safe"
    if rows != r.end.get("periods"):
        return "data lost", f"{desc}: {rows} rows in the log, {r.end.get('periods')} periods ran"
    want = {"interrupted": 130, "terminated": 143, "completed": 0, "error": 2}.get(r.reason)
    # A signal that arrives once the safe stop is done and the log closed (a
    # late one, or the second of two) meets Python's default handler during
    # the summary: the process dies of it, which a shell reports as 128 + N,
    # the documented status. The machine was already safe and the log whole.
    after_stop = code == -sig and r.reason in ("completed", {signal.SIGINT: "interrupted",
                                                             signal.SIGTERM: "terminated"}[sig])
    if code != want and not after_stop:
        kind = "crash" if "Traceback" in err else "wrong-silent"
        return kind, f"{desc}: reason {r.reason!r} but exit {code}: {short(err)}"
    return "clean", r.reason + (" (then killed by the signal after the stop)" if after_stop else "")

