//! The analytic alpha1' against a central finite difference of the alpha1
//! that is computed, along a recorded closed-loop trajectory, for every
//! option that changes alpha1 or its derivative (away from Tf, where y_f
//! jumps). A derivative that differentiates something other than what the
//! controller computes fails here: (45) as printed does, by exactly
//! `c1 [h_hat' y_f + (h_hat lam - 1) x2]`, which the last test checks.

use heli_core::scenario::*;
use heli_core::{Sample, Simulator};

/// Step of the recorded trajectory, s. The five-point central difference and
/// the RK4 trajectory are both O(dt^4).
const DT: f64 = 2e-5;
/// Fault time and run length, s.
const TF: f64 = 0.3;
const T_END: f64 = 0.6;
/// Samples within this time of Tf are left out (the step in y_f at Tf makes
/// alpha1 jump; the difference straddling it is meaningless).
const AROUND_TF: f64 = 2e-3;
/// Time after Tf left out for the regressor law (its filters' transient).
const REGRESSOR_TRANSIENT: f64 = 0.1;
/// |finite difference - alpha1'| over max |alpha1'| on the run, for options
/// that differentiate exactly: the truncation error of the difference and of
/// the fixed-point passes, with a margin.
const EXACT: f64 = 1e-6;

/// Case B with the model equal to the plant (no uncertainty), so that e5'
/// (from the model at the true state) is the exact derivative of e5.
fn base() -> Scenario {
    let mut sc = Scenario::default();
    sc.fault.tf = TF;
    sc.simulation.t_end = T_END;
    sc.simulation.dt = DT;
    sc.simulation.record_dt = DT;
    sc
}

fn record(sc: &Scenario) -> Vec<Sample> {
    let mut sim = Simulator::<256>::new(sc).expect("valid scenario");
    let mut out = Vec::new();
    while let Some(s) = sim.sample() {
        out.push(s);
        if s.t >= T_END - 0.5 * DT || !sim.advance() {
            break;
        }
    }
    assert!(!sim.diverged(), "the run diverged");
    out
}

/// The five-point central difference of `f` along the run at sample k.
fn fd(run: &[Sample], k: usize, f: impl Fn(&Sample) -> f64) -> f64 {
    (f(&run[k - 2]) - 8.0 * f(&run[k - 1]) + 8.0 * f(&run[k + 1]) - f(&run[k + 2])) / (12.0 * DT)
}

/// The mismatch `d/dt alpha1 - alpha1'` per channel at each interior sample
/// outside `[Tf - AROUND_TF, Tf + after]`.
fn mismatches(run: &[Sample], after: f64) -> Vec<(usize, [f64; 2])> {
    (2..run.len() - 2)
        .filter(|&k| run[k].t < TF - AROUND_TF || run[k].t > TF + after)
        .map(|k| {
            let d = |j: usize| fd(run, k, |s| s.control.alpha1[j]) - run[k].control.alpha1_dot[j];
            (k, [d(0), d(1)])
        })
        .collect()
}

fn scale(run: &[Sample]) -> f64 {
    run.iter().map(|s| s.control.alpha1_dot.amax()).fold(0.0, f64::max)
}

/// The largest mismatch over max |alpha1'|.
fn worst(run: &[Sample], after: f64) -> f64 {
    let m = mismatches(run, after);
    m.iter().map(|(_, d)| d[0].abs().max(d[1].abs())).fold(0.0, f64::max) / scale(run)
}

#[test]
fn consistent_alpha1_dot_is_the_derivative_of_alpha1_for_every_option() {
    let kinds = [ControllerKind::Proposed, ControllerKind::Comparison, ControllerKind::NoFaultCompensation];
    let mut checked = 0;
    for kind in kinds {
        for z1 in [Z1Source::HhatYf, Z1Source::Truth] {
            for e5 in [VelocityError::Truth, VelocityError::Zero] {
                for law in [FaultLaw::Paper, FaultLaw::Regressor] {
                    for h_law in [HLaw::Corrected, HLaw::Printed] {
                        if law == FaultLaw::Regressor && h_law == HLaw::Printed {
                            continue; // the bracket of (33) is not used by the regressor law
                        }
                        let mut sc = base();
                        sc.controller.kind = kind;
                        sc.controller.z1 = z1;
                        sc.controller.e5 = e5;
                        sc.estimator.law = law;
                        // The regressor law's projection (lam_max = 1, where
                        // lambda_hat starts) and rate limit make h_hat' jump or
                        // kink where they engage, and its filters ring for tens of
                        // ms after the step in y_f (the trajectory is stiff there,
                        // and the difference's O(dt^4) error large): bounds out of
                        // reach, no limit, and that transient left out.
                        let after = match law {
                            FaultLaw::Paper => AROUND_TF,
                            FaultLaw::Regressor => REGRESSOR_TRANSIENT,
                        };
                        (sc.estimator.lam_min, sc.estimator.lam_max, sc.estimator.rate_limit) = (0.05, 2.0, 0.0);
                        sc.observer.h_law = h_law;
                        let err = worst(&record(&sc), after);
                        eprintln!("{kind:?} z1={z1:?} e5={e5:?} {law:?} {h_law:?}: {err:.3e}");
                        assert!(
                            err < EXACT,
                            "{kind:?} z1={z1:?} e5={e5:?} {law:?} {h_law:?}: |fd - alpha1'| / max|alpha1'| = {err:.3e}"
                        );
                        checked += 1;
                    }
                }
            }
        }
    }
    assert_eq!(checked, 3 * 2 * 2 * 3);
}

#[test]
fn the_observer_estimate_of_yf_dot_is_not_exact() {
    // The measured form's (h_hat y_f)' = x_hat1' = x_hat2 + P1 nu differs from
    // the true one by the observer's error: large in the fault's transient
    // (nu jumps at Tf and decays as exp(-P11 t)), small away from it.
    let mut sc = base();
    sc.controller.yf_dot = YfRate::Observer;
    let run = record(&sc);
    let near = worst(&run, AROUND_TF);
    let away = worst(&run, 0.05);
    eprintln!("observer y_f': worst mismatch {near:.3e} near Tf, {away:.3e} from Tf + 50 ms");
    assert!(near > 1e3 * EXACT, "near Tf: {near:.3e}");
    assert!(away > EXACT && away < 0.01, "away from Tf: {away:.3e}");
}

#[test]
fn the_x_hat2_estimate_misses_exactly_h_hat_y_f_dot_less_x_hat2() {
    // The measured form: x1_c' = h_hat' y_f + x_hat2, exact in h_hat' y_f and
    // x_hat2 for h_hat y_f' = h_hat lam x2. With e5 = 0 (measured form), so
    // d/dt alpha1 - alpha1' = -c1 (h_hat lam x2 - x_hat2).
    let mut sc = base().measured_form(Some(30.0)).expect("valid");
    assert_eq!(sc.controller.yf_dot, YfRate::XHat2);
    (sc.estimator.lam_min, sc.estimator.lam_max, sc.estimator.rate_limit) = (0.05, 2.0, 0.0);
    let run = record(&sc);
    let (c1, tol) = (sc.controller.c1, EXACT * scale(&run));
    let mut largest_term: f64 = 0.0;
    for (k, d) in mismatches(&run, REGRESSOR_TRANSIENT) {
        let s = &run[k];
        let lam = if s.t > TF { sc.fault.lam } else { [1.0; 2] };
        for j in 0..2 {
            let term = -c1[j] * (lam[j] / s.lambda_hat * s.x[2 + j] - s.x_hat[2 + j]);
            largest_term = largest_term.max(term.abs());
            assert!((d[j] - term).abs() < tol, "t = {}: mismatch {} against the predicted {term}", s.t, d[j]);
        }
    }
    assert!(largest_term > 100.0 * tol, "largest missing term {largest_term}");
}

#[test]
fn printed_45_misses_exactly_the_terms_of_the_computed_z1() {
    // alpha1'(printed) - alpha1'(consistent) = c1 [h_hat' y_f + (h_hat lam - 1) x2],
    // so d/dt alpha1 - alpha1'(printed) = -c1 [h_hat' y_f + (h_hat lam - 1) x2].
    let mut sc = base();
    sc.controller.z1_dot = Z1Dot::Printed;
    let run = record(&sc);
    let (c1, tol) = (sc.controller.c1, EXACT * scale(&run));
    let h = |s: &Sample| 1.0 / s.lambda_hat;
    let mut largest_term: f64 = 0.0;
    for (k, d) in mismatches(&run, AROUND_TF) {
        let h_dot = fd(&run, k, h);
        let s = &run[k];
        let lam = if s.t > TF { sc.fault.lam } else { [1.0; 2] };
        for j in 0..2 {
            let term = -c1[j] * (h_dot * s.y_f[j] + (h(s) * lam[j] - 1.0) * s.x[2 + j]);
            largest_term = largest_term.max(term.abs());
            assert!((d[j] - term).abs() < tol, "t = {}: mismatch {} against the predicted {term}", s.t, d[j]);
        }
    }
    // and the missing terms are far from negligible after the fault
    assert!(largest_term > 1e4 * tol, "largest missing term {largest_term}");
}
