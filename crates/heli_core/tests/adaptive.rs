//! The adaptive Dormand–Prince engine against fixed-step RK4 at a small step
//! on the paper's Case B, with the fault and the dead zone's corners.

use heli_core::scenario::{Integrator, Scenario};
use heli_core::simulator::metrics::Metrics;
use heli_core::Simulator;

fn case_b(t_end: f64) -> Scenario {
    let mut sc = Scenario::default();
    sc.simulation.t_end = t_end;
    sc.fault.tf = 0.6 * t_end;
    sc
}

fn run(sc: &Scenario) -> (Metrics, Vec<f64>, heli_core::simulator::StepStats, f64) {
    let mut sim = Simulator::<256>::new(sc).expect("valid");
    let t0 = std::time::Instant::now();
    sim.run_to_end();
    let secs = t0.elapsed().as_secs_f64();
    let s = sim.sample().unwrap_or_else(|| {
        panic!("no sample at t_end: {:?} at {}, {:?}", sim.metrics().divergence, sim.metrics().t_last, sim.step_stats())
    });
    let mut v: Vec<f64> = s.x.iter().chain(s.x_hat.iter()).copied().collect();
    v.push(s.lambda_hat);
    (sim.metrics(), v, sim.step_stats(), secs)
}

fn rk4(t_end: f64, dt: f64) -> Scenario {
    let mut sc = case_b(t_end);
    sc.simulation.dt = dt;
    sc
}

fn dp5(t_end: f64, rtol: f64) -> Scenario {
    let mut sc = case_b(t_end);
    sc.simulation.integrator = Integrator::Dp5;
    sc.simulation.rtol = rtol;
    sc.simulation.atol = rtol * 1e-3;
    sc
}

/// The metrics a run reports, by name.
fn named(m: &Metrics) -> Vec<(String, f64)> {
    let mut v = vec![];
    for j in 0..2 {
        v.push((format!("tracking_rms_pre[{j}]"), m.tracking_rms_pre[j]));
        v.push((format!("tracking_rms_post[{j}]"), m.tracking_rms_post[j]));
        v.push((format!("tracking_max_pre[{j}]"), m.tracking_max_pre[j]));
        v.push((format!("tracking_max_post[{j}]"), m.tracking_max_post[j]));
        v.push((format!("peak_u[{j}]"), m.peak_u[j]));
        v.push((format!("peak_u_applied[{j}]"), m.peak_u_applied[j]));
    }
    for k in 0..4 {
        v.push((format!("observer_rms_pre[{k}]"), m.observer_rms_pre[k]));
        v.push((format!("observer_rms_post[{k}]"), m.observer_rms_post[k]));
    }
    v.push(("lambda_hat_final".into(), m.lambda_hat_final));
    v
}

fn largest_relative_error(a: &Metrics, reference: &Metrics) -> (String, f64) {
    named(a)
        .into_iter()
        .zip(named(reference))
        .map(|((name, x), (_, r))| (name, ((x - r) / r).abs()))
        .fold((String::new(), 0.0), |acc, e| if e.1 > acc.1 { e } else { acc })
}

#[test]
fn agrees_with_rk4_at_a_small_step_on_every_metric() {
    let t_end = 5.0;
    let (reference, y_ref, _, _) = run(&rk4(t_end, 2.5e-5));
    let (m, y, stats, _) = run(&dp5(t_end, 1e-8));
    assert!(!m.diverged);
    let (name, worst) = largest_relative_error(&m, &reference);
    eprintln!(
        "peaks dp5 {:?} {:?} rk4 {:?} {:?}",
        m.peak_u, m.peak_u_applied, reference.peak_u, reference.peak_u_applied
    );
    eprintln!("dp5 rtol 1e-8: {stats:?}, worst metric {name} {worst:.2e}");
    assert!(worst < 1e-3, "{name} off by {worst:.2e}");
    let dy = y.iter().zip(&y_ref).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(dy < 1e-6, "final state differs by {dy:.2e}");
    assert!(stats.accepted > 0, "{stats:?}");
}

#[test]
fn the_error_shrinks_with_rtol() {
    let t_end = 3.0;
    let (_, y_ref, _, _) = run(&dp5(t_end, 1e-11));
    let err = |rtol: f64| {
        let (_, y, _, _) = run(&dp5(t_end, rtol));
        y.iter().zip(&y_ref).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max)
    };
    let (e5, e7) = (err(1e-5), err(1e-7));
    eprintln!("final-state error: rtol 1e-5 {e5:.2e}, rtol 1e-7 {e7:.2e}");
    // Local error control: the global error follows rtol within a factor.
    assert!(e7 < e5 / 20.0, "rtol 1e-5: {e5:.2e}, 1e-7: {e7:.2e}");
    assert!(e5 < 1e-3 && e7 < 1e-5);
}

/// The sample at time `t` of a run (a record instant).
fn sample_at(sc: &Scenario, t: f64) -> heli_core::Sample {
    let mut sim = Simulator::<256>::new(sc).expect("valid");
    while sim.time() < t - 1e-12 {
        assert!(sim.advance(), "diverged before {t}");
    }
    sim.sample().expect("a sample")
}

/// Tf is an event: a step of the pair ends on it exactly, so the state there
/// is the one of a run that ends at Tf, to the last bit. Tf = 1.25 s is a
/// record instant but not a step end of the pair's own choosing (its steps are
/// irregular); a step across it would put a dense-output value there instead.
#[test]
fn a_step_ends_exactly_on_tf() {
    let mut long = dp5(2.5, 1e-6);
    long.fault.tf = 1.25;
    long.simulation.record_dt = 0.05;
    let mut short = long.clone();
    short.simulation.t_end = 1.25;
    let (a, b) = (sample_at(&long, 1.25), sample_at(&short, 1.25));
    assert_eq!(a.t, 1.25);
    assert_eq!((a.x, a.x_hat, a.lambda_hat), (b.x, b.x_hat, b.lambda_hat));
    // And the fault is on from there: the runs part after Tf.
    let after = sample_at(&long, 1.3);
    let mut healthy = long.clone();
    healthy.fault.lam = [1.0, 1.0];
    assert_ne!(after.lambda_hat, sample_at(&healthy, 1.3).lambda_hat);
}
