//! Loop-timing budgets of the core (`cargo bench`). Each figure is printed
//! beside its budget: the share of a 1 kHz and of a 500 Hz control period.
//! Targets and measured values: BENCHMARKS.md.

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::Criterion;
use heli_core::control::controller::{Controller, Inputs};
use heli_core::control::rbf::Rbf;
use heli_core::control::state::ControllerState;
use heli_core::scenario::{ExpKind, Integrator, Layout, Mode, NetworkConfig, Scenario};
use heli_core::simulator::sampled::SampledController;
use heli_core::{Simulator, Vec2, Vec4};
use nalgebra::SVector;

fn network<const N: usize, const I: usize>(layout: Layout, exp: ExpKind) -> Rbf<N, I> {
    let cfg = NetworkConfig { layout, half_range: vec![0.5; I], width: 1.0, centres: Vec::new() };
    Rbf::from_config(&cfg, exp, "bench").expect("valid network")
}

fn case_b() -> Scenario {
    Scenario::default() // the Section IV / Case B proposed controller, 256 + 256 nodes
}

fn sampled_1khz() -> Scenario {
    let mut sc = case_b();
    sc.simulation.mode = Mode::Sampled;
    sc.simulation.sample_rate = 1000.0;
    sc
}

/// Case B at 1 kHz in measured-signal form.
fn measured_1khz() -> Scenario {
    sampled_1khz().measured_form(Some(heli_core::scenario::measured_form::OMEGA_O)).expect("valid")
}

/// One benchmark: a name and a closure timing `iters` iterations.
type Bench = (&'static str, Box<dyn FnMut(u64) -> Duration>);

fn timed(mut f: impl FnMut() + 'static) -> Box<dyn FnMut(u64) -> Duration> {
    Box::new(move |iters| {
        let t = Instant::now();
        for _ in 0..iters {
            f();
        }
        t.elapsed()
    })
}

fn rbf_bench<const N: usize, const I: usize>(layout: Layout, exp: ExpKind) -> Box<dyn FnMut(u64) -> Duration> {
    let net = network::<N, I>(layout, exp);
    let x = SVector::<f64, I>::from_fn(|k, _| 0.05 * k as f64 - 0.1);
    let mut s = SVector::<f64, N>::zeros();
    timed(move || {
        net.eval(black_box(&x), &mut s);
        black_box(&s);
    })
}

fn benches() -> Vec<Bench> {
    let mut out: Vec<Bench> = vec![
        ("rbf 256x4", rbf_bench::<256, 4>(Layout::Grid, ExpKind::Fast)),
        ("rbf 256x8", rbf_bench::<256, 8>(Layout::Grid, ExpKind::Fast)),
        ("rbf 55x4", rbf_bench::<55, 4>(Layout::Diagonal, ExpKind::Fast)),
        ("rbf 256x8 (libm exp)", rbf_bench::<256, 8>(Layout::Grid, ExpKind::Libm)),
    ];

    // The observer derivative alone, (22)-(23), (26), (33)-(35): its network,
    // the model at x_hat, the state and adaptation rates.
    let sc = case_b();
    let obs = sc.observer;
    let model = sc.model;
    let net = network::<256, 4>(Layout::Grid, ExpKind::Fast);
    let x_hat = Vec4::new(0.1, -0.05, 0.2, 0.1);
    let w = nalgebra::SMatrix::<f64, 256, 2>::from_fn(|i, j| 1e-3 * (i + j) as f64);
    let mut dw = nalgebra::SMatrix::<f64, 256, 2>::zeros();
    let mut s_obs = SVector::<f64, 256>::zeros();
    let (y, e) = (Vec2::new(0.1, -0.05), Vec2::new(1e-3, -2e-3));
    out.push((
        "observer derivative (network 256x4, (22)-(23), (33)-(35))",
        timed(move || {
            net.eval(black_box(&x_hat), &mut s_obs);
            let delta_a = obs.output_and_weights_dot(&s_obs, &e, &w, &mut dw);
            let terms = model.terms(&x_hat);
            let nu = y * 1.01 - Vec2::new(x_hat[0], x_hat[1]);
            let acc_free = terms.a + obs.p2().component_mul(&nu) + delta_a;
            let b_o = terms.b * Vec2::new(3.0, 4.0);
            black_box(obs.x_hat_dot(&x_hat, &nu, &acc_free, &b_o));
            black_box(obs.h_hat_dot(&e, &e, &y, 1.01));
            black_box(&dw);
        }),
    ));

    // The observer and controller evaluation: both networks, all laws.
    let sc = case_b().validated().expect("valid");
    let mut ctl = Controller::<256>::new(sc.controller_setup()).expect("valid");
    let x = Vec4::new(0.1, -0.05, 0.2, 0.1);
    let y = Vec2::new(0.1, -0.05);
    let c = ctl.initial_state(0.0, &y, &x);
    let mut dc = ControllerState::<256>::zeros();
    let inputs = Inputs { y_f: y, y_f_rate: Vec2::new(x[2], x[3]), truth: x, rotor_speed: Vec2::zeros() };
    out.push((
        "controller evaluation (observer + control, 256 + 256)",
        timed(move || {
            black_box(ctl.evaluate(1.0, black_box(&c), &inputs, &mut dc));
        }),
    ));

    let mut sim = Box::new(Simulator::<256>::new(&case_b()).expect("valid"));
    out.push((
        "closed-loop RK4 step, continuous (Case B)",
        timed(move || black_box(sim.advance()).then_some(()).unwrap_or(())),
    ));

    let mut sim = Box::new(Simulator::<256>::new(&sampled_1khz()).expect("valid"));
    out.push((
        "sampled-mode period at 1 kHz (controller + 10 plant sub-steps)",
        timed(move || {
            black_box(sim.advance());
        }),
    ));

    let mut rt = Box::new(SampledController::<256>::new(&sampled_1khz()).expect("valid"));
    let mut t = 0.0;
    out.push((
        "real-time controller step (SampledController::step)",
        timed(move || {
            t += 1e-3;
            black_box(rt.step(t, &y, &x).ok());
        }),
    ));

    let mut rt = Box::new(SampledController::<256>::new(&measured_1khz()).expect("valid"));
    let mut t = 0.0;
    out.push((
        "real-time controller step, measured form (regressor estimator)",
        timed(move || {
            t += 1e-3;
            black_box(rt.step(t, &y, &x).ok());
        }),
    ));
    out
}

fn main() {
    let mut criterion = Criterion::default().configure_from_args();
    let mut medians = Vec::new();
    for (name, mut f) in benches() {
        criterion.bench_function(name, |b| b.iter_custom(&mut f));
        // A plain median for the budget table (criterion keeps its own statistics).
        let mut samples: Vec<f64> = (0..31).map(|_| f(2000).as_secs_f64() / 2000.0).collect();
        samples.sort_by(f64::total_cmp);
        medians.push((name, samples[15]));
    }

    // Whole 30 s runs of Case B with each integrator of the continuous mode
    // (their accuracy: benches/integrator_bench.py, BENCHMARKS.md "Integrators").
    let rollouts: Vec<(String, f64)> = whole_runs()
        .into_iter()
        .map(|(label, sc)| {
            let t = Instant::now();
            let mut sim = Box::new(Simulator::<256>::new(&sc).expect("valid"));
            sim.run_to_end();
            (format!("30 s Case B run, {label}"), t.elapsed().as_secs_f64())
        })
        .collect();

    let paired = step_against_kernel(31, 2000);

    criterion.final_summary();
    println!("\n{:<62} {:>10} {:>12} {:>12}", "median per call", "us", "of 1 kHz", "of 500 Hz");
    for (name, s) in medians {
        println!("{name:<62} {:>10.3} {:>11.1}% {:>11.1}%", s * 1e6, s / 1e-3 * 100.0, s / 2e-3 * 100.0);
    }
    for (name, secs) in rollouts {
        println!("{name:<62} {secs:>10.3} s");
    }
    let Paired { step, kernel, ratio } = paired;
    println!("\nRK4 step against the C kernel of its networks and laws (thread CPU time, {} pairs):", ratio.len());
    println!("  closed-loop RK4 step, Case B  {:>8.3} us (median)", step * 1e6);
    println!("  C kernel, one RK4 step        {:>8.3} us (median)", kernel * 1e6);
    let [lo, mid, hi] = [ratio[0], ratio[ratio.len() / 2], ratio[ratio.len() - 1]];
    println!("  step / kernel                 {mid:>8.3} (median of the pairs; {lo:.3} to {hi:.3})");
}

/// The closed-loop step against the C kernel, per call (s), and the pairs' ratios sorted.
struct Paired {
    step: f64,
    kernel: f64,
    ratio: Vec<f64>,
}

/// The closed-loop RK4 step of Case B against the C kernel of the same
/// step's networks and laws (`benches/kernel/kernel.c`): blocks of `steps`
/// calls of each in turn, A B A B, timed by the thread's CPU clock, so that
/// the two share whatever the machine's other jobs do; the ratio pair by pair.
fn step_against_kernel(pairs: usize, steps: u64) -> Paired {
    use heli_c_kernel::thread_cpu_seconds;
    let mut sc = case_b();
    sc.simulation.t_end = 1000.0; // never reached here: every call a step of Case B
    let mut sim = Box::new(Simulator::<256>::new(&sc).expect("valid"));
    heli_c_kernel::init();
    let h = sc.simulation.dt;
    let timed = |f: &mut dyn FnMut()| {
        let t = thread_cpu_seconds();
        f();
        (thread_cpu_seconds() - t) / steps as f64
    };
    let (mut a, mut b, mut ratio) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..=pairs {
        let ta = timed(&mut || {
            for _ in 0..steps {
                black_box(sim.advance());
            }
        });
        let tb = timed(&mut || {
            black_box(heli_c_kernel::rk4_steps(steps, h));
        });
        a.push(ta);
        b.push(tb);
        ratio.push(ta / tb);
    }
    // The first pair warms the caches up.
    for v in [&mut a, &mut b, &mut ratio] {
        v.remove(0);
        v.sort_by(f64::total_cmp);
    }
    Paired { step: a[a.len() / 2], kernel: b[b.len() / 2], ratio }
}

/// Case B under RK4 at dt 1e-4 (300 000 steps) and 1e-3, and the adaptive
/// pair at rtol 1e-6 and 1e-8 (atol 1e-9).
fn whole_runs() -> Vec<(&'static str, Scenario)> {
    let rk4 = |dt: f64| {
        let mut sc = case_b();
        sc.simulation.dt = dt;
        sc
    };
    let dp5 = |rtol: f64| {
        let mut sc = case_b();
        sc.simulation.integrator = Integrator::Dp5;
        sc.simulation.rtol = rtol;
        sc
    };
    vec![
        ("RK4 dt = 1e-4", rk4(1e-4)),
        ("RK4 dt = 1e-3", rk4(1e-3)),
        ("dp5 rtol = 1e-6", dp5(1e-6)),
        ("dp5 rtol = 1e-8", dp5(1e-8)),
    ]
}
