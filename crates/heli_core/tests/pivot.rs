//! The terms a real machine shows (`docs/identification.md`): the pivot's
//! torques, the stops, the locked yaw, the quadratic propeller and the
//! amplifier's slew limit, against closed forms, finite differences and
//! RK4's order; and the identification experiments' voltages.

use heli_core::control::excitation::{ExcitationConfig, Signal};
use heli_core::integrate::ode::Rk4;
use heli_core::model::pivot::{PivotConfig, StopsConfig};
use heli_core::model::plant::PlantState;
use heli_core::scenario::{PlantParams, Propeller, Scenario};
use heli_core::simulator::open_loop;
use heli_core::{Vec2, Vec4};

/// The identified twin without its stops touched and without the slew's
/// corner: a smooth right-hand side for the order test.
fn smooth_twin() -> PlantParams {
    let mut p = PlantParams::aero2_identified_twin();
    p.rotor.slew = 0.0;
    p.rotor.i_peak = 100.0;
    p
}

/// x(T) of `open_loop` at step dt under a held voltage.
fn final_state(plant: &PlantParams, x0: Vec4, volts: [f64; 2], secs: f64, dt: f64) -> Vec4 {
    let n = (secs / dt).round() as usize;
    let u: Vec<f64> = (0..n).flat_map(|_| volts).collect();
    let mut out = vec![0.0; 4 * (n + 1)];
    assert_eq!(open_loop(plant, &x0, &u, dt, &mut out, None), n + 1);
    Vec4::from_column_slice(&out[4 * n..])
}

#[test]
fn rk4_keeps_its_fourth_order_on_the_smooth_identified_twin() {
    let p = smooth_twin();
    let x0 = Vec4::new(-0.3, 0.0, 0.0, 0.0);
    let reference = final_state(&p, x0, [8.0, 0.0], 2.0, 1e-5);
    let errors: Vec<f64> = [8e-4, 4e-4, 2e-4]
        .iter()
        .map(|&dt| (final_state(&p, x0, [8.0, 0.0], 2.0, dt) - reference).abs().max())
        .collect();
    for pair in errors.windows(2) {
        let order = (pair[0] / pair[1]).log2();
        assert!(order > 3.6, "order {order} from errors {errors:?}");
    }
}

#[test]
fn with_the_stops_and_the_slew_rk4_still_converges() {
    // A body dropped onto its stop and a rotor under its slew limit: RK4
    // crosses these corners without locating them, so it keeps no order
    // there (docs/identification.md, "Numerics"); it still converges: at
    // every step up to 0.8 ms its error is far below an encoder count
    // (2.2 mrad), and the finest is the smallest.
    let p = PlantParams::aero2_identified_twin();
    let x0 = Vec4::new(0.2, 0.0, 0.0, 0.0);
    let reference = final_state(&p, x0, [2.0, 0.0], 3.0, 1e-5);
    let errors: Vec<f64> = [8e-4, 4e-4, 2e-4]
        .iter()
        .map(|&dt| (final_state(&p, x0, [2.0, 0.0], 3.0, dt) - reference).abs().max())
        .collect();
    assert!(errors.iter().all(|&e| e < 1e-6), "errors {errors:?}");
    assert!(errors[2] < errors[0], "errors {errors:?}");
}

#[test]
fn the_pivot_s_linear_part_is_its_derivative_at_level() {
    // linear_part's stiffness against a central difference of the drift.
    let mut p = PlantParams::aero2();
    p.pivot = PivotConfig { kg: 0.03, theta0: 0.2, bias: 0.05, dq: 0.01 };
    let h = 1e-6;
    let acc = |theta: f64| p.derivative(&Vec4::new(theta, 0.0, 0.0, 0.0), &Vec2::zeros())[2];
    let fd = -(acc(h) - acc(-h)) / (2.0 * h);
    let (_, k) = p.linear_part();
    assert!((k[0] - fd).abs() <= 1e-7 * fd.abs(), "linear part {} against the difference {fd}", k[0]);
}

#[test]
fn the_pivot_s_torques_are_as_stated() {
    let piv = PivotConfig { kg: 0.03, theta0: 0.1, bias: 0.05, dq: 0.02 };
    let (theta, rate) = (0.4_f64, -0.7_f64);
    let expected = -0.03 * (theta - 0.1).sin() - 0.05 - 0.02 * rate * rate.abs();
    assert_eq!(piv.torque(theta, rate), expected);
    assert!(!PivotConfig::none().is_on() && piv.is_on());
}

#[test]
fn a_stop_pushes_never_pulls_and_holds_a_body_at_its_holding_torque() {
    let stops = StopsConfig { enabled: true, ..StopsConfig::off() };
    assert_eq!(stops.torque(0.0, 5.0), 0.0);
    assert!(stops.torque(stops.lower - 1e-3, 0.0) > 0.0);
    assert_eq!(stops.torque(stops.lower - 1e-3, 10.0), 0.0, "leaving fast: the stop lets go");
    assert!(stops.torque(stops.upper + 1e-3, 0.0) < 0.0);
    // At rest on the lower stop under the bias: sunk in by (bias + gravity) / stiffness.
    let mut p = PlantParams::aero2_identified();
    p.yaw_lock = true;
    let x = final_state(&p, Vec4::new(p.stops.lower, 0.0, 0.0, 0.0), [0.0, 0.0], 5.0, 1e-4);
    let hold = p.pivot.bias + p.pivot.kg * p.stops.lower.sin();
    let sunk = p.stops.lower - x[0];
    assert!(
        (sunk - hold / p.stops.stiffness).abs() < 1e-3 * sunk,
        "sunk {sunk}, expected {}",
        hold / p.stops.stiffness
    );
    assert!(x[2].abs() < 1e-9);
}

#[test]
fn a_locked_yaw_never_moves() {
    let mut p = PlantParams::aero2_identified_twin();
    p.yaw_lock = true;
    let x = final_state(&p, Vec4::new(-0.5, 0.3, 0.0, 0.0), [8.0, 8.0], 3.0, 1e-4);
    assert_eq!((x[1], x[3]), (0.3, 0.0));
    p.yaw_lock = false;
    let free = final_state(&p, Vec4::new(-0.5, 0.3, 0.0, 0.0), [8.0, 8.0], 3.0, 1e-4);
    assert!((free[1] - 0.3).abs() > 0.1, "the yaw rotor turns a free yaw");
}

#[test]
fn the_quadratic_propeller_settles_where_its_closed_form_says() {
    // Steady state: kt i = c2 w^2 and V = Rm i + km w (quasi-static armature).
    let mut p = smooth_twin();
    p.rotor.propeller = Propeller::Quadratic;
    let r = p.rotor;
    let volts = 8.0;
    let mut s = PlantState::at_rest(Vec4::zeros());
    let mut rk = Rk4::new(&s);
    for _ in 0..60_000 {
        rk.step(
            |_, y: &PlantState, dy: &mut PlantState| {
                *dy = PlantState { x: Vec4::zeros(), ..y.derivative(&p, &Vec2::new(volts, 0.0)) }
            },
            0.0,
            &mut s,
            1e-4,
            false,
        );
    }
    // c2 Rm / kt w^2 + km w - V = 0
    let (a, b, c) = (r.c2 * r.rm / r.kt, r.km, -volts);
    let w = (-b + (b * b - 4.0 * a * c).sqrt()) / (2.0 * a);
    // after 6 s, 30 of the rotor's time constants: settled far below this
    assert!((s.r[2] - w).abs() < 1e-9 * w, "speed {} against {w}", s.r[2]);
    let thrust = r.output(&s.r, &Vec2::new(volts, 0.0))[0];
    assert!((thrust - r.thrust_gain * w * w).abs() < 1e-9 * thrust);
}

#[test]
fn the_slew_limit_ramps_the_amplifier_at_its_rate() {
    let mut p = PlantParams::aero2_identified_twin();
    p.rotor.slew = 300.0;
    let dv = p.rotor.derivative(&Vec4::zeros(), &Vec2::new(8.0, -8.0));
    assert_eq!((dv[0], dv[1]), (300.0, -300.0));
    p.rotor.slew = 0.0;
    let dv = p.rotor.derivative(&Vec4::zeros(), &Vec2::new(8.0, 0.0));
    assert_eq!(dv[0], 8.0 / p.rotor.amp_tau);
}

#[test]
fn the_model_refuses_the_plant_s_own_configuration() {
    let mut sc = Scenario::default();
    sc.model.stops.enabled = true;
    assert_eq!(sc.validate().unwrap_err().field, "model.stops.enabled");
    let mut sc = Scenario::default();
    sc.model.yaw_lock = true;
    assert_eq!(sc.validate().unwrap_err().field, "model.yaw_lock");
    let mut sc = Scenario::default();
    sc.plant.stops = StopsConfig { lower: 0.5, upper: 0.4, ..StopsConfig::off() };
    assert_eq!(sc.validate().unwrap_err().field, "plant.stops.lower");
}

#[test]
fn an_excitation_is_its_signal_and_stays_inside_the_amplifier() {
    let e = ExcitationConfig {
        signal: Signal::Step,
        amplitude: [8.0, 2.0],
        offset: [0.0, 1.0],
        start: 0.5,
        ..Default::default()
    };
    assert_eq!(e.command(0.4), Vec2::zeros());
    assert_eq!(e.command(0.6), Vec2::new(8.0, 3.0));
    let chirp = ExcitationConfig {
        signal: Signal::Chirp,
        amplitude: [2.0, 0.0],
        offset: [8.0, 0.0],
        f0: 0.1,
        f1: 1.0,
        sweep: 10.0,
        ..Default::default()
    };
    // phase(tau) = f0 tau + (f1 - f0) tau^2 / (2 sweep)
    let tau: f64 = 3.0;
    let phase = 0.1 * tau + 0.9 * tau * tau / 20.0;
    assert!((chirp.command(tau)[0] - (8.0 + 2.0 * (2.0 * std::f64::consts::PI * phase).sin())).abs() < 1e-12);
    assert_eq!(chirp.command(10.5), Vec2::new(8.0, 0.0), "after the sweep: the offset");
    let prbs = ExcitationConfig {
        signal: Signal::Prbs,
        amplitude: [2.0, 0.0],
        offset: [8.0, 0.0],
        hold: 0.5,
        ..Default::default()
    };
    let levels: Vec<f64> = (0..200).map(|k| prbs.command(k as f64 * 0.5 + 0.25)[0]).collect();
    assert!(levels.iter().all(|&v| v == 6.0 || v == 10.0));
    let high = levels.iter().filter(|&&v| v == 10.0).count();
    assert!((70..=130).contains(&high), "a fair binary sequence: {high} of 200 high");
    assert_eq!(prbs.command(0.1), prbs.command(0.4), "held over each interval");
    let mut bad = ExcitationConfig { amplitude: [20.0, 0.0], offset: [5.0, 0.0], ..Default::default() };
    assert_eq!(bad.validate().unwrap_err().field, "excitation.amplitude");
    bad.offset = [4.0, 0.0];
    assert!(bad.validate().is_ok());
}
