//! The wind of `[disturbance]` in the closed loop (`docs/wind.md`): a zero
//! wind leaves every engine's run bit-identical to a run without the section,
//! a seed gives one run, the torque enters (1)-(2) as the rotors' torques do,
//! and the adaptive engine meets the grid as the fixed-step one does.

use heli_core::integrate::ode::Rk4;
use heli_core::model::disturbance::{DisturbanceConfig, Wind};
use heli_core::model::plant::PlantParams;
use heli_core::scenario::{DisturbanceKind, Integrator, Layout, Mode, Scenario};
use heli_core::simulator::open_loop;
use heli_core::{Record, Simulator, Vec2, Vec4};

/// A short Section V-like run (55 diagonal nodes, Aero 2 plant, 24 V) across
/// the fault, in the given mode.
fn scenario(mode: Mode, integrator: Integrator) -> Scenario {
    let mut sc = Scenario { plant: PlantParams::aero2(), ..Scenario::default() };
    sc.rbf.nodes = 55;
    sc.rbf.observer.layout = Layout::Diagonal;
    sc.rbf.controller.layout = Layout::Diagonal;
    sc.saturation.enabled = true;
    sc.simulation.t_end = 0.4;
    sc.fault.tf = 0.2;
    sc.simulation.mode = mode;
    sc.simulation.integrator = integrator;
    sc
}

fn gusts(sc: &Scenario, seed: u64) -> Scenario {
    let mut sc = sc.clone();
    sc.disturbance.kind = DisturbanceKind::Gusts;
    sc.disturbance.seed = seed;
    // Ten times the default, so that it shows in a 0.4 s run.
    sc.disturbance.amplitude = [0.1, 0.1];
    sc
}

/// Every recorded row of a run, flattened.
fn rollout(sc: &Scenario) -> Vec<f64> {
    let mut sim = Simulator::<55>::new(sc).expect("valid scenario");
    let n = sim.records_remaining();
    let mut bufs: Vec<Vec<f64>> = [1, 4, 4, 2, 2, 2, 2, 1, 1].iter().map(|w| vec![0.0; w * n]).collect();
    let [t, x, x_hat, x_d, u, u_applied, y_f, lambda_hat, zeta_hat] = &mut bufs[..] else { unreachable!() };
    let mut rec = Record { t, x, x_hat, x_d, u, u_applied, y_f, lambda_hat, zeta_hat };
    assert_eq!(sim.rollout(&mut rec), n, "the run diverged: {:?}", sim.metrics().divergence);
    bufs.concat()
}

fn engines() -> Vec<(&'static str, Scenario)> {
    let mut corners = scenario(Mode::Continuous, Integrator::Rk4);
    corners.simulation.corner_events = true;
    let mut across = scenario(Mode::Continuous, Integrator::Rk4);
    across.simulation.corner_events = false;
    vec![
        ("rk4 across the corners", across),
        ("rk4 with corner events", corners),
        ("dp5", scenario(Mode::Continuous, Integrator::Dp5)),
        ("sampled", scenario(Mode::Sampled, Integrator::Rk4)),
    ]
}

#[test]
fn a_zero_wind_is_bit_identical_to_none() {
    for (name, calm) in engines() {
        let reference = rollout(&calm);
        for zero in [
            // Gusts of zero amplitude and mean, on a grid and seed of their own.
            DisturbanceConfig {
                kind: DisturbanceKind::Gusts,
                amplitude: [0.0; 2],
                seed: 9,
                sample_dt: 0.002,
                ..DisturbanceConfig::default()
            },
            // Kind "none" with a non-zero amplitude: no wind either.
            DisturbanceConfig { amplitude: [0.5; 2], mean: [0.1; 2], ..DisturbanceConfig::default() },
        ] {
            let mut sc = calm.clone();
            sc.disturbance = zero;
            let run = rollout(&sc);
            assert!(
                run.iter().zip(&reference).all(|(a, b)| a.to_bits() == b.to_bits()),
                "{name}: a zero wind changed the run"
            );
        }
    }
}

#[test]
fn a_seed_gives_one_run_and_the_wind_moves_it() {
    for (name, calm) in engines() {
        let a = rollout(&gusts(&calm, 4));
        assert_eq!(a, rollout(&gusts(&calm, 4)), "{name}: same seed, different runs");
        let b = rollout(&gusts(&calm, 5));
        let c = rollout(&calm);
        assert_ne!(a, b, "{name}: two seeds, one run");
        assert_ne!(a, c, "{name}: the wind did nothing");
    }
}

#[test]
fn the_torque_enters_as_the_rotors_do() {
    // A steady wind torque tau equals the voltage offset du = K^-1 tau on
    // both rotors (K the thrust matrix of (1)-(2)): both are divided by
    // a12, a22 of (7). Independent of the wind's code: `open_loop` with the offset.
    let plant = PlantParams::aero2();
    let tau = Vec2::new(0.004, -0.006);
    let det = plant.kpp * plant.kyy - plant.kpy * plant.kyp;
    let du = Vec2::new(plant.kyy * tau[0] - plant.kpy * tau[1], plant.kpp * tau[1] - plant.kyp * tau[0]) / det;
    let cfg = DisturbanceConfig {
        kind: DisturbanceKind::Gusts,
        amplitude: [0.0; 2],
        mean: [tau[0], tau[1]],
        ..DisturbanceConfig::default()
    };
    let (dt, steps) = (1e-3, 500);
    let x0 = Vec4::new(0.2, 0.0, 0.0, 0.1);
    let o = Vec2::new(2.0, 1.0);
    let mut wind = Wind::new(&cfg);
    let mut p = heli_core::model::plant::PlantState::at_rest(x0);
    let mut rk = Rk4::new(&p);
    for k in 0..steps {
        wind.hold(&plant, &mut p, &mut rk, &o, k as f64 * dt, dt, dt);
    }
    let x = p.x;
    let u: Vec<f64> = (0..steps).flat_map(|_| [o[0] + du[0], o[1] + du[1]]).collect();
    let mut out = vec![0.0; 4 * (steps + 1)];
    open_loop(&plant, &x0, &u, dt, &mut out, None);
    let end = &out[4 * steps..];
    // Rounding of the two sums (tau / a vs B du), a few ulps per step.
    const ROUNDING: f64 = 1e-12;
    for i in 0..4 {
        assert!((x[i] - end[i]).abs() < ROUNDING, "x[{i}]: wind {} vs offset {}", x[i], end[i]);
    }
    assert!((x - x0).norm() > 0.01, "the run moved");
}

#[test]
fn dp5_meets_the_grid_as_rk4_does() {
    // The adaptive engine ends its steps on the wind's grid points and starts
    // each interval afresh; RK4 steps on them by construction. Between grid
    // points the loop is smooth here (no dead zone or saturation, whose
    // corners make both first order), so both converge to the same run, and
    // a step across a grid point (or a stage reused from the last interval)
    // would show as a gap.
    let smooth = |mut sc: Scenario| {
        sc.dead_zone.enabled = false;
        sc.saturation.enabled = false;
        sc
    };
    let mut fine = smooth(gusts(&scenario(Mode::Continuous, Integrator::Rk4), 1));
    fine.simulation.dt = 2.5e-5;
    let mut adaptive = smooth(gusts(&scenario(Mode::Continuous, Integrator::Dp5), 1));
    adaptive.simulation.rtol = 1e-10;
    adaptive.simulation.atol = 1e-13;
    let final_state = |sc: &Scenario| {
        let mut sim = Simulator::<55>::new(sc).unwrap();
        sim.run_to_end();
        (sim.sample().expect("not diverged").x, sim.step_stats())
    };
    let ((a, _), (b, stats)) = (final_state(&fine), final_state(&adaptive));
    // A first stage reused from the last interval is off by the jump: the
    // error control hides it by rejecting steps at every grid point until
    // they are tiny (~13 rejections per point; 40 points here, so ~550 of
    // ~1500 steps), where a fresh first stage needs a few in all (26).
    assert!(10 * stats.rejected < stats.accepted, "{stats:?}");
    // RK4 at 2.5e-5 s (fourth order: ~1e-13 here) and dp5 at rtol 1e-10
    // agree to ~1e-12 on this run; a torque jump of ~0.1 N m held one
    // 1e-4 s step too long moves theta' by ~(0.1 / 0.023) 1e-4 = 4e-4.
    const AGREE: f64 = 1e-9;
    assert!((a - b).amax() < AGREE, "rk4 {a:?} vs dp5 {b:?}");
}

#[test]
fn rk4_starts_each_interval_afresh() {
    // With corner events the fixed-step engine reuses the evaluation that
    // ended a step as the next step's first stage; on a smooth loop (no
    // corners to locate) that is all they change, so the runs with and
    // without them agree to rounding, unless the reused stage carries the
    // last interval's torque (then the records differ by ~0.2, in the
    // command, from the first grid point on).
    let mut sc = gusts(&scenario(Mode::Continuous, Integrator::Rk4), 2);
    sc.dead_zone.enabled = false;
    sc.saturation.enabled = false;
    sc.simulation.corner_events = false;
    let plain = rollout(&sc);
    sc.simulation.corner_events = true;
    let located = rollout(&sc);
    // A few ulps of the state's ~1 rad, over 4000 steps.
    const ROUNDING: f64 = 1e-12;
    let worst = plain.iter().zip(&located).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(worst < ROUNDING, "corner events changed a smooth run by {worst:e}");
}
