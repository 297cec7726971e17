//! The sensor fault at Tf as a time event of the integrator: no RK4 step
//! mixes healthy and faulty stages, so the closed loop keeps RK4's fourth
//! order across the fault, whether Tf falls on a step or inside one. A step
//! that straddled Tf with mixed stages would be first order there.

use heli_core::scenario::Scenario;
use heli_core::Simulator;

/// Each halving of dt must shrink the difference between successive
/// solutions by at least 2^ORDER (4 expected; a mixed step gives about 1).
const ORDER: f64 = 3.5;
const T_END: f64 = 0.3;
const STEPS: [f64; 3] = [4e-4, 2e-4, 1e-4];

/// The closed-loop state at T_END (plant state, lambda_hat) for step dt.
fn final_state(tf: f64, dt: f64) -> Vec<f64> {
    let mut sc = Scenario::default();
    // The dead zone's kinks would cost RK4 its order wherever u crosses them:
    // off, so that the fault is the only non-smooth event.
    sc.dead_zone.enabled = false;
    sc.fault.tf = tf;
    sc.simulation.t_end = T_END;
    sc.simulation.dt = dt;
    sc.simulation.record_dt = 1e-2;
    let mut sim = Simulator::<256>::new(&sc).expect("valid");
    sim.run_to_end();
    assert!(!sim.diverged());
    let s = sim.sample().expect("a sample at t_end");
    assert!((s.t - T_END).abs() < 1e-9);
    let mut v: Vec<f64> = s.x.iter().copied().collect();
    v.push(s.lambda_hat);
    v
}

fn observed_order(tf: f64) -> f64 {
    let x: Vec<Vec<f64>> = STEPS.iter().map(|&dt| final_state(tf, dt)).collect();
    let diff = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(p, q)| (p - q).abs()).fold(0.0, f64::max);
    let (d1, d2) = (diff(&x[0], &x[1]), diff(&x[1], &x[2]));
    eprintln!("Tf = {tf}: differences {d1:.3e}, {d2:.3e}");
    (d1 / d2).log2()
}

#[test]
fn fourth_order_across_a_fault_on_the_step_grid() {
    let p = observed_order(0.1); // a step of every dt starts at Tf
    assert!(p > ORDER, "observed order {p:.2}");
}

#[test]
fn fourth_order_across_a_fault_inside_a_step() {
    let tf = 0.10013; // strictly inside a step for every dt: the step is split there
    for dt in STEPS {
        let k = tf / dt;
        assert!((k - k.round()).abs() > 0.1, "Tf on the grid of dt = {dt}");
    }
    let p = observed_order(tf);
    assert!(p > ORDER, "observed order {p:.2}");
}

/// The closed-loop state at `t_end` of Case B (dead zone (8) on, and the
/// saturation at +-limit when given) for step dt, with the crossings located.
fn case_b_state(dt: f64, t_end: f64, limit: Option<f64>) -> (Vec<f64>, u64) {
    let mut sc = Scenario::default();
    sc.simulation.t_end = t_end;
    sc.simulation.dt = dt;
    sc.simulation.record_dt = 1e-2;
    sc.fault.tf = 100.0; // no fault: its spike is a fast transient, not a corner
    sc.simulation.corner_events = true;
    if let Some(l) = limit {
        sc.saturation.enabled = true;
        sc.saturation.limit = [l; 2];
    }
    let mut sim = Simulator::<256>::new(&sc).expect("valid");
    sim.run_to_end();
    assert!(!sim.diverged());
    let s = sim.sample().expect("a sample at t_end");
    let mut v: Vec<f64> = s.x.iter().chain(s.x_hat.iter()).copied().collect();
    v.push(s.lambda_hat);
    (v, sim.corner_crossings())
}

fn case_b_order(t_end: f64, limit: Option<f64>) -> (f64, u64) {
    let runs: Vec<(Vec<f64>, u64)> = STEPS.iter().map(|&dt| case_b_state(dt, t_end, limit)).collect();
    let diff = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(p, q)| (p - q).abs()).fold(0.0, f64::max);
    let (d1, d2) = (diff(&runs[0].0, &runs[1].0), diff(&runs[1].0, &runs[2].0));
    eprintln!(
        "limit {limit:?}: differences {d1:.3e}, {d2:.3e}, crossings {:?}",
        runs.iter().map(|r| r.1).collect::<Vec<_>>()
    );
    ((d1 / d2).log2(), runs[2].1)
}

#[test]
fn fourth_order_across_the_dead_zone_corners() {
    let (p, crossings) = case_b_order(2.0, None);
    assert!(crossings >= 2, "the command crossed a corner {crossings} times");
    assert!(p > ORDER, "observed order {p:.2}");
}

#[test]
fn fourth_order_across_the_saturation_corners() {
    // Case B's command rises to about 6.5 V within 2 s: a 15 V limit clips its first transient.
    let (p, crossings) = case_b_order(2.0, Some(15.0));
    assert!(crossings >= 6, "the command crossed a corner {crossings} times");
    assert!(p > ORDER, "observed order {p:.2}");
}
