//! The baselines `lqr` and `pid` (`docs/baselines.md`) against what they
//! must be by construction: the PID's gain is the decoupler times its
//! diagonal gains and decouples B(0); on an exact model with an exact
//! start, the model-inverse feed-forward tracks the sine with no error; the
//! rules of `[baseline]` name their field.

use heli_core::control::baseline_design::decoupler;
use heli_core::scenario::{ControllerKind, FeedForward, Mode, PlantParams, RateSource, Scenario};
use heli_core::{Mat2, Simulator, Vec2, Vec4};

/// Entries of B(0) D off the diagonal: rounding of a 2 x 2 inverse of
/// entries ~0.1.
const DECOUPLED_TOL: f64 = 1e-15;
/// Tracking error (rad) of an exact feed-forward with an exact start: the
/// reference is then a solution of the closed loop, so only rounding and
/// RK4's error on a smooth sine remain (measured 4e-16 RMS over 2 s).
const EXACT_TRACKING_TOL: f64 = 1e-12;

#[test]
fn the_pid_gain_is_the_decoupler_times_its_diagonal_gains() {
    let sc = Scenario::default();
    let b = &sc.baseline;
    let k = b.gain(ControllerKind::Pid, &sc.model);
    let d = decoupler(&sc.model);
    for (block, g) in [b.kp, b.kd, b.ki].iter().enumerate() {
        let expect = d * Mat2::from_diagonal(&Vec2::from(*g));
        assert_eq!(k.fixed_view::<2, 2>(0, 2 * block).into_owned(), expect);
    }
    let b0 = sc.model.terms(&Vec4::zeros()).b;
    let bd = b0 * d;
    assert!(bd[(0, 1)].abs() < DECOUPLED_TOL && bd[(1, 0)].abs() < DECOUPLED_TOL, "B(0) D = {bd}");
    assert!((bd[(0, 0)] - b0[(0, 0)]).abs() < DECOUPLED_TOL && (bd[(1, 1)] - b0[(1, 1)]).abs() < DECOUPLED_TOL);
    // Without the decoupler the pitch PID drives the pitch rotor only.
    let plain = heli_core::scenario::BaselineConfig { decoupler: false, ..*b };
    let k = plain.gain(ControllerKind::Pid, &sc.model);
    assert_eq!((k[(0, 0)], k[(1, 0)], k[(1, 1)], k[(0, 1)]), (b.kp[0], 0.0, b.kp[1], 0.0));
}

/// The exact-model scenario: plant = model (with gravity), no dead zone, no
/// fault, the state starting on the reference, the rates from the observer
/// started there too.
fn exact(kind: ControllerKind) -> Scenario {
    let mut sc = Scenario::default();
    sc.controller.kind = kind;
    sc.dead_zone.enabled = false;
    sc.fault.tf = 100.0;
    sc.simulation.t_end = 2.0;
    let r = &sc.reference;
    let x0 = [r.offset[0], r.offset[1], r.amplitude[0] * r.omega[0], r.amplitude[1] * r.omega[1]];
    sc.simulation.x0 = x0;
    sc.observer.x_hat0 = x0;
    sc.baseline.rate = RateSource::Observer;
    sc
}

#[test]
fn the_model_feedforward_tracks_exactly_on_an_exact_model() {
    for kind in [ControllerKind::Lqr, ControllerKind::Pid] {
        let mut sim = Simulator::<256>::new(&exact(kind)).unwrap();
        sim.run_to_end();
        let m = sim.metrics();
        assert!(!m.diverged);
        for j in 0..2 {
            assert!(m.tracking_rms_pre[j] < EXACT_TRACKING_TOL, "{kind:?}: {:?}", m.tracking_rms_pre);
        }
        // Without the feed-forward the same start leaves an error the
        // feedback must remove: the check above can fail.
        let mut sc = exact(kind);
        sc.baseline.feedforward = FeedForward::None;
        let mut sim = Simulator::<256>::new(&sc).unwrap();
        sim.run_to_end();
        assert!(sim.metrics().tracking_rms_pre[0] > 1e3 * EXACT_TRACKING_TOL);
    }
}

#[test]
fn the_hover_feedforward_holds_the_plant_level() {
    // At rest on the level hover with a zero reference, u_ff = -B(0)^-1 A(0) holds it.
    let mut sc = exact(ControllerKind::Lqr);
    sc.reference.amplitude = [0.0; 2];
    sc.simulation.x0 = [0.0; 4];
    sc.observer.x_hat0 = [0.0; 4];
    sc.baseline.feedforward = FeedForward::Hover;
    let mut sim = Simulator::<256>::new(&sc).unwrap();
    let u = sim.sample().unwrap().u;
    let t = PlantParams::paper().terms(&Vec4::zeros());
    let acc = t.a + t.b * u;
    assert!(acc.norm() < 1e-12, "A(0) + B(0) u_ff = {acc}");
    sim.run_to_end();
    assert!(sim.plant_state().norm() < EXACT_TRACKING_TOL);
}

#[test]
fn the_antiwindup_keeps_the_integral_near_what_the_rail_allows() {
    // The fault drives the baseline into the 24 V rail; back-calculation
    // keeps the integral from running away.
    let integral = |kb: f64| {
        let mut sc = Scenario::default();
        sc.controller.kind = ControllerKind::Pid;
        sc.saturation.enabled = true;
        sc.saturation.limit = [10.0; 2];
        sc.baseline.antiwindup = kb;
        sc.simulation.t_end = 3.0;
        sc.fault.tf = 1.0;
        let mut sim = Simulator::<256>::new(&sc).unwrap();
        sim.run_to_end();
        sim.controller_state().integral.norm()
    };
    let (with, without) = (integral(10.0), integral(0.0));
    assert!(with < 0.5 * without, "integral with back-calculation {with}, without {without}");
}

#[test]
fn the_rules_name_their_field() {
    let mut sc = Scenario::default();
    sc.controller.kind = ControllerKind::Pid;
    sc.simulation.mode = Mode::Sampled;
    sc.simulation.sample_rate = 50.0;
    sc.baseline.rate_tau = 0.01;
    assert_eq!(sc.validate().unwrap_err().field, "baseline.rate_tau");
    let mut sc = Scenario::default();
    sc.controller.kind = ControllerKind::Pid;
    sc.baseline.ki = [0.0, 1.0];
    assert_eq!(sc.validate().unwrap_err().field, "baseline.ki");
    sc.baseline.antiwindup = 0.0;
    assert!(sc.validate().is_ok());
    sc.baseline.kd = [-1.0, 0.0];
    assert_eq!(sc.validate().unwrap_err().field, "baseline.kd[0]");
    let mut sc = Scenario::default();
    sc.controller.kind = ControllerKind::Lqr;
    sc.baseline.lqr_k[1][3] = f64::NAN;
    assert_eq!(sc.validate().unwrap_err().field, "baseline.lqr_k[1][3]");
}
