//! The rotor model of `[plant.rotor]` (`docs/twin.md`) against the measured
//! 8 V step of a real Aero 2 (`python/heli/data/aero2/rotor0_step_8V.csv`), the plant's
//! identified torque per volt, the amplifier's current limit, closed forms,
//! and, when off, a second implementation of the sampled mode without it.

use heli_core::integrate::ode::Rk4;
use heli_core::model::plant::PlantState;
use heli_core::scenario::{Mode, PlantParams, RotorModel, Scenario, SensorConfig};
use heli_core::simulator::sampled::SampledController;
use heli_core::{Simulator, Vec2, Vec4};

/// The tolerance on the step's crossing times and final current.
const STEP_TOL: f64 = 0.15;
/// The integration step of the checks (s): the twin's dt.
const DT: f64 = 1e-4;
/// RK4 at DT on time constants >= 8 ms: relative error far below this.
const RK4_TOL: f64 = 1e-9;

/// (t, current, speed) columns of the measured step.
fn measured() -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../python/heli/data/aero2/rotor0_step_8V.csv");
    let text = std::fs::read_to_string(path).expect("the measured step is in the repository");
    let rows: Vec<Vec<f64>> = text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("t_s"))
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    let col = |k: usize| rows.iter().map(|r| r[k]).collect();
    (col(0), col(2), col(3))
}

/// Mean of ys over t >= 1.5 s (settled).
fn settled(t: &[f64], ys: &[f64]) -> f64 {
    let v: Vec<f64> = t.iter().zip(ys).filter(|(t, _)| **t >= 1.5).map(|(_, y)| *y).collect();
    v.iter().sum::<f64>() / v.len() as f64
}

/// First instant y / y_final reaches f, interpolated.
fn crossing(t: &[f64], y: &[f64], y_final: f64, f: f64) -> f64 {
    let k = y.iter().position(|v| v / y_final >= f).expect("reaches the fraction");
    let (y0, y1) = (y[k - 1] / y_final, y[k] / y_final);
    t[k - 1] + (f - y0) / (y1 - y0) * (t[k] - t[k - 1])
}

/// Hold the actuator output o on the twin's rotors (plant at rest, fixed)
/// for `secs`: times, speeds of rotor 0, currents of rotor 0, the last state.
fn hold(plant: &PlantParams, o: Vec2, secs: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>, PlantState) {
    let mut p = PlantState::at_rest(Vec4::zeros());
    let mut rk = Rk4::new(&p);
    let n = (secs / DT).round() as usize;
    let (mut t, mut w, mut i) = (vec![0.0], vec![0.0], vec![plant.rotor.current(&p.r)[0]]);
    for k in 0..n {
        // The body held still: only the rotor states move.
        rk.step(
            |_, y: &PlantState, dy: &mut PlantState| *dy = PlantState { x: Vec4::zeros(), ..y.derivative(plant, &o) },
            0.0,
            &mut p,
            DT,
            false,
        );
        t.push((k + 1) as f64 * DT);
        w.push(p.r[2]);
        i.push(plant.rotor.current(&p.r)[0]);
    }
    (t, w, i, p)
}

#[test]
fn the_motor_model_reproduces_the_measured_8v_step() {
    let (tm, im, wm) = measured();
    let (wf, if_) = (settled(&tm, &wm), settled(&tm, &im));
    let (t, w, i, _) = hold(&PlantParams::aero2_twin(), Vec2::new(8.0, 0.0), 2.0);
    let w_final = settled(&t, &w);
    for f in [0.1, 0.5, 0.632, 0.9] {
        let (model, data) = (crossing(&t, &w, w_final, f), crossing(&tm, &wm, wf, f));
        assert!((model / data - 1.0).abs() <= STEP_TOL, "{f}: model {model} s, measured {data} s");
    }
    let model_final = settled(&t, &i);
    assert!((model_final / if_ - 1.0).abs() <= STEP_TOL, "final current: model {model_final} A, measured {if_} A");
}

#[test]
fn the_steady_state_torque_per_volt_is_the_identified_gains() {
    let twin = PlantParams::aero2_twin();
    let bare = PlantParams::aero2();
    let o = Vec2::new(7.0, -5.0);
    // Ten mechanical time constants (0.17 s): e^-10 of the step is left.
    let (_, _, _, p) = hold(&twin, o, 3.0);
    let at = Vec4::new(0.1, 0.0, 0.0, 0.0);
    let with = twin.derivative(&at, &twin.rotor.output(&p.r, &o));
    let without = bare.derivative(&at, &o);
    // Torque per volt = a12 * theta'' / o: the same plant, so compare accelerations.
    for k in 2..4 {
        assert!((with[k] - without[k]).abs() <= 1e-4 * without[k].abs(), "{k}: {} vs {}", with[k], without[k]);
    }
    // The speed per volt in closed form.
    let r = twin.rotor;
    let w_ss = r.kt * o[0] / (r.rm * r.b + r.kt * r.km);
    assert!((p.r[2] / w_ss - 1.0).abs() <= 1e-4);
}

#[test]
fn the_current_limit_holds() {
    let twin = PlantParams::aero2_twin();
    let (_, w, i, _) = hold(&twin, Vec2::new(24.0, 0.0), 0.3);
    let peak = i.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    // 24 V at standstill would draw 24 / 8.4 = 2.86 A (less, as the amplifier's
    // voltage rises with its lag): the limit is reached and held.
    assert!(peak <= twin.rotor.i_peak * (1.0 + 1e-12), "peak {peak}");
    assert!(peak >= twin.rotor.i_peak * (1.0 - 1e-12), "the limit is reached: peak {peak}");
    let mut unlimited = twin;
    unlimited.rotor.i_peak = 100.0;
    let (_, w_free, i_free, _) = hold(&unlimited, Vec2::new(24.0, 0.0), 0.3);
    let free_peak = i_free.iter().fold(0.0_f64, |m, v| m.max(*v));
    assert!(free_peak > 1.05 * twin.rotor.i_peak, "unlimited, it would exceed the limit: {free_peak}");
    assert!(w[200] < w_free[200], "the limited rotor is slower at 20 ms");
}

#[test]
fn the_lag_model_is_a_first_order_lag() {
    let mut plant = PlantParams::aero2();
    plant.rotor.model = RotorModel::Lag;
    let o = Vec2::new(3.0, -2.0);
    let mut p = PlantState::at_rest(Vec4::zeros());
    let mut rk = Rk4::new(&p);
    for _ in 0..2000 {
        rk.step(|_, y: &PlantState, dy: &mut PlantState| *dy = y.derivative(&plant, &o), 0.0, &mut p, DT, false);
    }
    let exact = 1.0 - (-0.2 / plant.rotor.tau).exp();
    for j in 0..2 {
        assert!((plant.rotor.output(&p.r, &o)[j] / (o[j] * exact) - 1.0).abs() <= RK4_TOL);
    }
}

fn twin_scenario(mode: Mode, model: RotorModel) -> Scenario {
    let mut sc = Scenario { plant: PlantParams::aero2(), ..Scenario::default() };
    sc.plant.rotor.model = model;
    sc.saturation.enabled = true;
    sc.simulation.t_end = 2.0;
    sc.simulation.mode = mode;
    sc.simulation.sample_rate = 500.0;
    sc.simulation.record_dt = 0.002;
    sc.fault.tf = 1.0;
    sc.sensor = SensorConfig::default();
    sc
}

/// The plant state after a run, and whether the rotor states moved.
fn end_of(sc: &Scenario) -> (Vec4, Vec4) {
    let mut sim = Simulator::<256>::new(sc).expect("valid");
    sim.run_to_end();
    (sim.plant_state(), sim.rotor_state())
}

#[test]
fn every_mode_uses_the_model() {
    for mode in [Mode::Continuous, Mode::Sampled] {
        let (x_off, r_off) = end_of(&twin_scenario(mode, RotorModel::Off));
        let (x_motor, r_motor) = end_of(&twin_scenario(mode, RotorModel::Motor));
        let (x_lag, r_lag) = end_of(&twin_scenario(mode, RotorModel::Lag));
        assert_eq!(r_off, Vec4::zeros(), "{mode:?}: off, the rotor states stay at rest");
        assert!(r_motor[2] != 0.0 && r_lag[0] != 0.0, "{mode:?}: the rotors spin");
        assert!((x_motor - x_off).norm() > 1e-3 && (x_lag - x_off).norm() > 1e-3, "{mode:?}: the lag shows");
    }
}

#[test]
fn off_the_sampled_mode_is_bit_identical_to_the_plant_alone() {
    // A second implementation of the sampled mode as it was before the
    // rotors: the controller at each sample, the plant (Vec4 only) by RK4
    // sub-steps under the held O(sat(u)).
    let mut sc = twin_scenario(Mode::Sampled, RotorModel::Off);
    sc.plant.rotor.j_prop = 1.0; // unused when off
    let mut sim = Simulator::<256>::new(&sc).expect("valid");
    let mut ctl = SampledController::<256>::new(&sc).expect("valid");
    let mut x = Vec4::from(sc.simulation.x0);
    let mut rk = Rk4::new(&x);
    let period = 1.0 / sc.simulation.sample_rate;
    let substeps = sc.simulation.substeps();
    for k in 0..200 {
        let t = k as f64 * period;
        let s = sim.sample().expect("runs");
        let y_f = sc.fault.gain_in(t > sc.fault.tf).component_mul(&sc.sensor.read(&x, &Vec2::zeros()));
        let out = ctl.step(t, &y_f, &x).expect("finite");
        assert_eq!(s.x, x, "sample {k}");
        assert_eq!(s.u, out.u, "sample {k}");
        let o = ctl.actuate(&out.u);
        for _ in 0..substeps {
            rk.step(
                |_, y: &Vec4, dy: &mut Vec4| *dy = sc.plant.derivative(y, &o),
                0.0,
                &mut x,
                sc.simulation.dt,
                false,
            );
        }
        sim.advance();
    }
}

#[test]
fn bad_rotor_settings_name_their_field() {
    let mut sc = Scenario::default();
    sc.model.rotor.model = RotorModel::Lag;
    assert_eq!(sc.validate().unwrap_err().field, "model.rotor.model");
    let mut sc = Scenario::default();
    sc.plant.rotor.tau = 0.0;
    assert_eq!(sc.validate().unwrap_err().field, "plant.rotor.tau");
    let mut sc = Scenario::default();
    sc.plant.rotor = heli_core::scenario::RotorConfig::aero2_twin();
    sc.plant.rotor.amp_tau = 1e-4; // below ten electrical time constants (1.4 ms)
    assert_eq!(sc.validate().unwrap_err().field, "plant.rotor.Lm");
}
