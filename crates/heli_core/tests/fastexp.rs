//! The vectorised exponential against `f64::exp`, and the RBF network with
//! it against the network with libm's exp.

use heli_core::control::rbf::Rbf;
use heli_core::integrate::kernels::fastexp::exp_nonpositive;
use heli_core::scenario::{ExpKind, Layout, NetworkConfig};
use nalgebra::SVector;

/// A few ulp: Cody-Waite reduction, a degree-13 Taylor polynomial
/// (truncation < 1.2e-17) and Horner's rounding.
const REL_TOL: f64 = 1e-15;

#[test]
fn fast_exp_matches_libm_over_the_whole_range() {
    let mut worst: f64 = 0.0;
    let n = 2_000_000;
    for k in 0..=n {
        let x = -708.0 * k as f64 / n as f64;
        for x in [x, x * 1e-3, x * 1e-6] {
            let (fast, libm) = (exp_nonpositive(x), x.exp());
            worst = worst.max(((fast - libm) / libm).abs());
        }
    }
    assert!(worst <= REL_TOL, "worst relative error {worst:e}");
    assert_eq!(exp_nonpositive(0.0), 1.0);
    assert_eq!(exp_nonpositive(-1000.0), 0.0);
    assert_eq!(exp_nonpositive(f64::NEG_INFINITY), 0.0);
}

#[test]
fn network_with_fast_exp_agrees_with_libm() {
    // The diagonal layout takes the direct path, where rbf.exp applies.
    let cfg = NetworkConfig {
        layout: Layout::Diagonal,
        half_range: vec![0.5, 0.5, 1.0, 1.0, 0.5, 0.5, 1.0, 1.0],
        width: 0.7,
        centres: Vec::new(),
    };
    let fast = Rbf::<55, 8>::from_config(&cfg, ExpKind::Fast, "c").unwrap();
    let libm = Rbf::<55, 8>::from_config(&cfg, ExpKind::Libm, "c").unwrap();
    let (mut a, mut b) = (SVector::<f64, 55>::zeros(), SVector::<f64, 55>::zeros());
    for k in 0..50 {
        let x = SVector::<f64, 8>::from_fn(|i, _| ((k * 7 + i * 3) % 11) as f64 * 0.2 - 1.0);
        fast.eval(&x, &mut a);
        libm.eval(&x, &mut b);
        for i in 0..55 {
            assert!((a[i] - b[i]).abs() <= REL_TOL * b[i], "node {i}: {} vs {}", a[i], b[i]);
        }
    }
}
