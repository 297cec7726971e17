"""Speed of heli from Python (a benchmark, not a test):

- per-step time and a whole 30 s Case B run through ``heli.simulate``, against
  the plain numpy implementation of the same closed loop (tests/reference_impl.py);
- scipy ``solve_ivp`` on the plant alone, against ``heli.open_loop``;
- the cost of ``Controller.step()`` called from Python, beyond the Rust step
  (``cargo bench``'s "real-time controller step");
- ``heli identify`` on the shipped recording (docs/identification.md: its
  target is under 60 s on the 2-core machine).

    python benches/python_bench.py [--numpy-horizon 0.5] [--repeats 5]

The numpy loop is timed over a short horizon and its 30 s figure
extrapolated (it costs ~5 ms a step); every other figure is measured whole.
Prints a Markdown table for BENCHMARKS.md. Needs scipy (the test extra)."""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

import heli

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from reference_impl import simulate_reference  # noqa: E402


def median_time(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--numpy-horizon", type=float, default=0.5, help="s of closed loop for the numpy timing")
    p.add_argument("--repeats", type=int, default=5)
    args = p.parse_args()

    case_b = heli.preset("case_b_proposed")
    steps_30 = round(case_b.simulation.t_end / case_b.simulation.dt)
    rows = []

    whole = median_time(lambda: heli.simulate(case_b), args.repeats)
    rows.append(("heli.simulate, Case B, 30 s at dt = 1e-4", whole, whole / steps_30))
    # The other integrators of the continuous mode, per record (30 001 of them);
    # their accuracy: benches/integrator_bench.py.
    n_records = round(case_b.simulation.t_end / case_b.simulation.record_dt) + 1
    for label, options in (("RK4 at dt = 1e-3", {"simulation.dt": 1e-3}),
                           ("dp5 at rtol = 1e-6", {"simulation.integrator": "dp5", "simulation.rtol": 1e-6}),
                           ("dp5 at rtol = 1e-8", {"simulation.integrator": "dp5", "simulation.rtol": 1e-8})):
        sc = case_b.with_(options)
        whole = median_time(lambda: heli.simulate(sc), args.repeats)
        rows.append((f"heli.simulate, Case B, 30 s, {label} (per record)", whole, whole / n_records))

    short = case_b.with_({"simulation.t_end": args.numpy_horizon})
    n_short = round(args.numpy_horizon / case_b.simulation.dt)
    t_numpy = median_time(lambda: simulate_reference(short.to_dict()), max(1, args.repeats // 2))
    rows.append((f"numpy reference, Case B (timed over {args.numpy_horizon} s, 30 s extrapolated)",
                 t_numpy / n_short * steps_30, t_numpy / n_short))

    # The plant alone, 10 s under a held voltage sequence at 1 kHz.
    from scipy.integrate import solve_ivp

    plant = heli.PlantParams.paper()
    dt, n = 1e-3, 10_000
    u = np.column_stack([24.0 + 2.0 * np.sin(np.arange(n) * dt), 1.0 + np.cos(np.arange(n) * dt)])
    t_open = median_time(lambda: heli.open_loop(plant, np.zeros(4), u, dt), args.repeats)
    rows.append(("heli.open_loop, plant alone, 10 s at dt = 1e-3 (RK4)", t_open, t_open / n))

    m, g, l = plant.m, plant.G, plant.l
    ml2 = m * l * l

    def rhs(_t, x, v):
        th, _ps, thd, psd = x
        s, c = np.sin(th), np.cos(th)
        a12, a22 = plant.Jp + ml2, plant.Jy + ml2 * c * c
        thdd = (plant.Kpp * v[0] + plant.Kpy * v[1] - m * g * l * c - plant.Dpp * thd - ml2 * psd**2 * c * s) / a12
        psdd = (plant.Kyp * v[0] + plant.Kyy * v[1] - plant.Dyy * psd + 2 * ml2 * thd * psd * c * s) / a22
        return [thd, psd, thdd, psdd]

    def scipy_run():
        x = np.zeros(4)
        for k in range(n):
            x = solve_ivp(rhs, (k * dt, (k + 1) * dt), x, args=(u[k],), method="RK45", rtol=1e-9, atol=1e-12).y[:, -1]

    t_scipy = median_time(scipy_run, 1)
    rows.append(("scipy solve_ivp (RK45, rtol 1e-9), plant alone, 10 s, restarted per 1 ms hold", t_scipy, t_scipy / n))

    # Controller.step() from Python at 1 kHz, replaying the measurements of a
    # sampled-mode simulation of the same scenario (20 000 samples).
    for name, preset in (("Case B (256 nodes)", "case_b_proposed"), ("exp B (55 nodes)", "exp_b_proposed")):
        sc = heli.preset(preset).with_({"simulation.mode": "sampled", "simulation.sample_rate": 1000.0,
                                        "simulation.t_end": 20.0})
        r = heli.simulate(sc)
        samples = list(zip(r.t.tolist(), map(tuple, r.y_f.tolist()), map(tuple, r.x.tolist())))
        ctl = heli.controller(sc)

        def loop():
            ctl.reset()
            for t, y, x in samples:
                ctl.step(t, y, x)

        t_ctl = median_time(loop, args.repeats)
        rows.append((f"Controller.step() from Python, {name}, 1 kHz", t_ctl, t_ctl / len(samples)))

    import heli.identify as hi

    recording = hi.read_experiment("step_8V_pitch")
    steps = len(recording.t) - 1
    t_id = median_time(lambda: hi.fit([recording]), max(1, args.repeats // 2))
    rows.append(("heli identify on the shipped 88.8 s recording (both stages; per sample)", t_id, t_id / steps))

    print(f"| what | total (s) | per step (us) |\n|---|---|---|")
    for what, total, per in rows:
        print(f"| {what} | {total:.3f} | {per * 1e6:.2f} |")


if __name__ == "__main__":
    main()
