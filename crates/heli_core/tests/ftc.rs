//! The lag-aware controllers in the core (`docs/ftc-machine.md`): the
//! sampled engine feeds them the plant's rotor speeds (a hand-made loop that
//! reads `RotorConfig::speed` gives the engine's run bit for bit, with the
//! rotors modelled and with them off), both track on the twin with each
//! channel's lambda_hat settled, and the model's estimate stands in for
//! missing tachometers.

use heli_core::integrate::ode::Rk4;
use heli_core::model::actuator::Actuator;
use heli_core::model::plant::PlantState;
use heli_core::model::signals::NoiseSource;
use heli_core::scenario::{ControllerKind, Mode, PlantParams, RotorModel, Scenario};
use heli_core::simulator::sampled::SampledController;
use heli_core::{Record, Simulator, Vec2, Vec4};

const NODES: usize = 256;

/// The twin's settings (`exp_b_ftc_twin`, `exp_b_ftlqr_twin`): the twin as
/// plant and model, +-24 V, lambda = 0.7 at 10 s, 500 Hz, encoders, noise.
fn twin(kind: ControllerKind, t_end: f64) -> Scenario {
    let mut sc = Scenario { plant: PlantParams::aero2_twin(), model: PlantParams::aero2_twin(), ..Default::default() };
    sc.saturation.enabled = true;
    sc.fault.lam = [0.7; 2];
    sc.simulation.mode = Mode::Sampled;
    sc.simulation.sample_rate = 500.0;
    sc.simulation.record_dt = 2e-3;
    sc.simulation.t_end = t_end;
    sc.sensor.resolution = [2.0 * std::f64::consts::PI / 2880.0, 2.0 * std::f64::consts::PI / 4096.0];
    sc.sensor.noise = [1e-4; 2];
    sc.sensor.seed = 7;
    sc.controller.kind = kind;
    sc.ftc.estimator.detect = kind == ControllerKind::Ftc;
    sc
}

/// What a hand-made loop records per sample.
#[derive(Default)]
struct Trace {
    t: Vec<f64>,
    u: Vec<Vec2>,
    error: Vec<Vec2>,
    lambda: Vec<Vec2>,
}

/// The sampled engine's steps by hand: the measurement (18) with the
/// sensor's rounding and noise, the tachometers (`RotorConfig::speed` of
/// what the plant received over the last sample, or NaN: none), the
/// controller, O(sat(u)) held over the period, the plant's RK4 sub-steps.
fn hand_loop(sc: &Scenario, tachometers: bool) -> Trace {
    let mut ctl = SampledController::<NODES>::new(sc).unwrap();
    let actuator = Actuator { saturation: sc.saturation, dead_zone: sc.dead_zone };
    let (period, substeps) = (1.0 / sc.simulation.sample_rate, sc.simulation.substeps());
    let mut p = PlantState::at_rest(Vec4::from(sc.simulation.x0));
    let mut rk = Rk4::new(&p);
    let mut source = NoiseSource::new(sc.sensor.seed);
    let mut noise = source.draw(&sc.sensor);
    let mut held = Vec2::zeros();
    let mut out = Trace::default();
    let rotor = sc.plant.rotor;
    for k in 0..=(sc.simulation.t_end / period).round() as u64 {
        let t = k as f64 * period;
        let y = sc.fault.measure(t, &p.x, &sc.sensor, &noise);
        let w = if tachometers { rotor.speed(&p.r, &rotor.output(&p.r, &held)) } else { Vec2::repeat(f64::NAN) };
        let u = ctl.step_sensed(t, &y, &p.x, &w, None).unwrap().u;
        let xd = sc.reference.eval(t).xd;
        out.t.push(t);
        out.u.push(u);
        out.error.push(Vec2::new(p.x[0], p.x[1]) - xd);
        out.lambda.push(ctl.lambda_hat_channels());
        held = actuator.apply(&u);
        for _ in 0..substeps {
            rk.step(
                |_, y: &PlantState, dy: &mut PlantState| *dy = y.derivative(&sc.plant, &held),
                0.0,
                &mut p,
                sc.simulation.dt,
                false,
            );
        }
        noise = source.draw(&sc.sensor);
    }
    out
}

/// The commands of the engine's run, one row per sample.
fn engine_commands(sc: &Scenario) -> Vec<Vec2> {
    let mut sim = Simulator::<NODES>::new(sc).unwrap();
    let n = sim.records_remaining();
    let mut b: Vec<Vec<f64>> = [1, 4, 4, 2, 2, 2, 2, 1, 1].iter().map(|w| vec![0.0; w * n]).collect();
    let [t, x, x_hat, x_d, u, u_applied, y_f, lambda_hat, zeta_hat] = &mut b[..] else { unreachable!() };
    let mut rec = Record { t, x, x_hat, x_d, u, u_applied, y_f, lambda_hat, zeta_hat };
    let rows = sim.rollout(&mut rec);
    (0..rows).map(|i| Vec2::new(rec.u[2 * i], rec.u[2 * i + 1])).collect()
}

#[test]
fn the_sampled_engine_feeds_the_rotor_speeds() {
    for kind in [ControllerKind::Ftc, ControllerKind::Ftlqr] {
        let motor = twin(kind, 2.0);
        let mut off = motor.clone();
        off.plant.rotor.model = RotorModel::Off; // the tachometer reads what the plant receives
        for sc in [motor, off] {
            let by_hand = hand_loop(&sc, true);
            assert_eq!(engine_commands(&sc), by_hand.u, "{kind:?}, {:?}", sc.plant.rotor.model);
            // and the speeds matter: without them the loop differs
            assert_ne!(hand_loop(&sc, false).u, by_hand.u);
        }
    }
}

/// RMS of the tracking error over [from, end] per channel (rad).
fn rms_from(trace: &Trace, from: f64) -> Vec2 {
    let tail: Vec<&Vec2> = trace.t.iter().zip(&trace.error).filter(|(t, _)| **t >= from).map(|(_, e)| e).collect();
    let sq = tail.iter().fold(Vec2::zeros(), |acc, e| acc + e.component_mul(e));
    (sq / tail.len() as f64).map(f64::sqrt)
}

/// The targets (`docs/ftc-machine.md`): tracking RMS within 2 % of the
/// amplitude from Tf + 1 s, each channel's lambda_hat within 2 % of lambda
/// from Tf + 2 s on.
const TRACK_FRACTION: f64 = 0.02;
const SETTLE_BAND: f64 = 0.02;

/// The run of `kind` on the twin to 20 s (with the tachometers or without),
/// after checking that it tracks within TRACK_FRACTION from Tf + 1 s.
fn tracking_run(kind: ControllerKind, tachometers: bool) -> (Scenario, Trace) {
    let sc = twin(kind, 20.0);
    let trace = hand_loop(&sc, tachometers);
    let amp = Vec2::from(sc.reference.amplitude);
    let rms = rms_from(&trace, sc.fault.tf + 1.0);
    assert!(rms[0] <= TRACK_FRACTION * amp[0] && rms[1] <= TRACK_FRACTION * amp[1], "{kind:?}: {rms:?}");
    (sc, trace)
}

/// Each channel's lambda_hat within SETTLE_BAND of lambda from `from` on.
fn settled_from(sc: &Scenario, trace: &Trace, from: f64) -> bool {
    trace
        .t
        .iter()
        .zip(&trace.lambda)
        .filter(|(t, _)| **t >= from)
        .all(|(_, lam)| (0..2).all(|j| (lam[j] - sc.fault.lam[j]).abs() <= SETTLE_BAND * sc.fault.lam[j]))
}

#[test]
fn both_track_on_the_twin_with_each_channels_estimate_settled() {
    for kind in [ControllerKind::Ftc, ControllerKind::Ftlqr] {
        let (sc, trace) = tracking_run(kind, true);
        assert!(settled_from(&sc, &trace, sc.fault.tf + 2.0), "{kind:?}");
    }
}

#[test]
fn without_tachometers_the_model_estimates_the_rotor_speeds() {
    for kind in [ControllerKind::Ftc, ControllerKind::Ftlqr] {
        let (sc, trace) = tracking_run(kind, false);
        let end = trace.t.last().copied().unwrap_or(0.0);
        assert!(settled_from(&sc, &trace, end), "{kind:?}: {:?}", trace.lambda.last());
    }
}
