//! The plant and the integrator against closed forms: with no gravity and no
//! centre-of-mass offset, (1)-(2) are linear with constant input, and RK4's
//! error shrinks as dt^4.

use heli_core::scenario::PlantParams;
use heli_core::simulator::open_loop;
use heli_core::Vec4;

/// The paper's inertia and thrust constants with l = 0, so that (1)-(2) read
/// J theta'' = Kpp Vp + Kpy Vy - Dpp theta', a first-order system in the rate.
fn linear_plant() -> PlantParams {
    PlantParams { l: 0.0, ..PlantParams::paper() }
}

/// theta(t), theta'(t) for J x'' = F - D x', x(0) = x'(0) = 0.
fn closed_form(j: f64, d: f64, f: f64, t: f64) -> (f64, f64) {
    let tau = j / d;
    let v_inf = f / d;
    let rate = v_inf * (1.0 - (-t / tau).exp());
    let angle = v_inf * (t - tau * (1.0 - (-t / tau).exp()));
    (angle, rate)
}

fn run(plant: &PlantParams, u: [f64; 2], dt: f64, t_end: f64) -> Vec4 {
    let n = (t_end / dt).round() as usize;
    let volts: Vec<f64> = (0..n).flat_map(|_| u).collect();
    let mut out = vec![0.0; 4 * (n + 1)];
    open_loop(plant, &Vec4::zeros(), &volts, dt, &mut out, None);
    Vec4::from_column_slice(&out[4 * n..])
}

#[test]
fn linear_plant_matches_closed_form() {
    let p = linear_plant();
    let u = [3.0, -2.0];
    let x = run(&p, u, 1e-3, 2.0);
    let (fp, fy) = (p.kpp * u[0] + p.kpy * u[1], p.kyp * u[0] + p.kyy * u[1]);
    let (theta, theta_dot) = closed_form(p.jp, p.dpp, fp, 2.0);
    let (psi, psi_dot) = closed_form(p.jy, p.dyy, fy, 2.0);
    // RK4 at dt = 1e-3 on time constants of ~1-3 s: truncation error ~1e-13.
    for (got, want) in [(x[0], theta), (x[1], psi), (x[2], theta_dot), (x[3], psi_dot)] {
        assert!((got - want).abs() < 1e-11 * want.abs().max(1.0), "{got} vs {want}");
    }
}

#[test]
fn rk4_converges_at_fourth_order_on_the_full_plant() {
    // The nonlinear plant with an amplified centre-of-mass offset (so that the
    // coupling terms matter), from rest under a constant voltage.
    let p = PlantParams { l: 0.05, ..PlantParams::paper() };
    let u = [20.0, 6.0];
    let reference = run(&p, u, 1e-4, 2.0);
    let errors: Vec<f64> = [0.02, 0.01, 0.005].iter().map(|&dt| (run(&p, u, dt, 2.0) - reference).norm()).collect();
    for pair in errors.windows(2) {
        let order = (pair[0] / pair[1]).log2();
        assert!((3.8..=4.2).contains(&order), "observed order {order}, errors {errors:?}");
    }
}

#[test]
fn gravity_balanced_by_the_thrust_holds_the_helicopter_at_rest() {
    // docs/errata.md: with the paper's numbers, holding theta = 0 needs about 24 V on
    // the pitch rotor alone (Kpp Vp = m G l) ...
    let p = PlantParams::paper();
    let gravity = p.m * p.g * p.l;
    assert!((gravity / p.kpp - 23.97).abs() < 0.05, "{}", gravity / p.kpp);
    // ... and, with the cross-coupling, B(0) u = [m G l / a12, 0] holds it at rest.
    let det = p.kpp * p.kyy - p.kpy * p.kyp;
    let u = [gravity * p.kyy / det, -gravity * p.kyp / det];
    let x = run(&p, u, 1e-3, 1.0);
    assert!(x.norm() < 1e-12, "{x}");
}
