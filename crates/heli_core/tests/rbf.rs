//! The Gaussian RBF network against formula (16) evaluated term by term,
//! at the paper's two sizes, and the centre layouts.

use heli_core::control::rbf::Rbf;
use heli_core::scenario::{ExpKind, Layout, NetworkConfig};
use nalgebra::SVector;

/// Both sides compute the same sum of squares and exp: only rounding differs.
const TOL: f64 = 1e-14;

fn network(layout: Layout, half_range: Vec<f64>, width: f64) -> NetworkConfig {
    NetworkConfig { layout, half_range, width, centres: Vec::new() }
}

/// s_i(X) = exp(-(X - c_i)^T (X - c_i) / b_w^2), written out for one node.
fn formula_16<const N: usize, const I: usize>(net: &Rbf<N, I>, x: &SVector<f64, I>, i: usize) -> f64 {
    let c = net.centres().row(i).transpose();
    let d = x - c;
    (-(d.dot(&d)) / (net.width() * net.width())).exp()
}

fn check<const N: usize, const I: usize>(net: &Rbf<N, I>, x: SVector<f64, I>) {
    let mut s = SVector::<f64, N>::zeros();
    net.eval(&x, &mut s);
    for i in 0..N {
        let expected = formula_16(net, &x, i);
        assert!((s[i] - expected).abs() <= TOL, "node {i}: {} vs {expected}", s[i]);
        assert!(s[i] > 0.0 && s[i] <= 1.0);
    }
}

#[test]
fn grid_256_on_4_and_8_inputs_matches_formula() {
    let obs = Rbf::<256, 4>::from_config(&network(Layout::Grid, vec![0.5, 0.5, 1.0, 1.0], 1.3), ExpKind::Libm, "obs")
        .unwrap();
    check(&obs, SVector::<f64, 4>::new(0.1, -0.2, 0.3, 0.7));
    let r8 = vec![0.5, 0.5, 1.0, 1.0, 0.5, 0.5, 1.0, 1.0];
    let ctl = Rbf::<256, 8>::from_config(&network(Layout::Grid, r8, 0.8), ExpKind::Libm, "ctl").unwrap();
    check(&ctl, SVector::<f64, 8>::from_fn(|k, _| 0.1 * k as f64 - 0.3));
}

#[test]
fn diagonal_55_matches_formula() {
    let net = Rbf::<55, 4>::from_config(&network(Layout::Diagonal, vec![1.0, 2.0, 3.0, 4.0], 2.0), ExpKind::Libm, "d")
        .unwrap();
    check(&net, SVector::<f64, 4>::new(0.5, 0.5, -1.0, 2.0));
    // The first and last centres are the corners -r and +r; the middle one the origin.
    assert_eq!(net.centres().row(0).iter().copied().collect::<Vec<_>>(), vec![-1.0, -2.0, -3.0, -4.0]);
    assert_eq!(net.centres().row(54).iter().copied().collect::<Vec<_>>(), vec![1.0, 2.0, 3.0, 4.0]);
    assert!(net.centres().row(27).iter().all(|&c| c == 0.0));
}

#[test]
fn grid_levels_cover_the_box() {
    let net =
        Rbf::<256, 4>::from_config(&network(Layout::Grid, vec![0.5, 0.5, 1.0, 1.0], 1.0), ExpKind::Libm, "g").unwrap();
    // 4 levels per input: every centre coordinate is one of linspace(-r, r, 4), each used 64 times.
    for (k, r) in [0.5, 0.5, 1.0, 1.0].into_iter().enumerate() {
        for level in [-r, -r / 3.0, r / 3.0, r] {
            let count = net.centres().column(k).iter().filter(|&&c| (c - level).abs() < 1e-15).count();
            assert_eq!(count, 64, "input {k}, level {level}");
        }
    }
    // All 256 centres are distinct.
    let mut rows: Vec<Vec<u64>> =
        (0..256).map(|i| net.centres().row(i).iter().map(|c| c.to_bits()).collect()).collect();
    rows.sort();
    rows.dedup();
    assert_eq!(rows.len(), 256);
}

#[test]
fn explicit_centres_are_used_as_given() {
    let centres: Vec<Vec<f64>> = (0..55).map(|i| vec![i as f64, 0.0, -(i as f64), 1.0]).collect();
    let cfg = NetworkConfig { layout: Layout::Explicit, half_range: vec![1.0; 4], width: 1.0, centres };
    let net = Rbf::<55, 4>::from_config(&cfg, ExpKind::Libm, "e").unwrap();
    assert_eq!(net.centres()[(7, 2)], -7.0);
    let mut s = SVector::<f64, 55>::zeros();
    net.eval(&SVector::<f64, 4>::new(7.0, 0.0, -7.0, 1.0), &mut s);
    assert_eq!(s[7], 1.0);
}

#[test]
fn layout_errors_name_the_field() {
    let e = Rbf::<55, 4>::from_config(&network(Layout::Grid, vec![1.0; 4], 1.0), ExpKind::Libm, "rbf.observer")
        .unwrap_err();
    assert_eq!(e.field, "rbf.observer.layout");
    let e = Rbf::<256, 4>::from_config(&network(Layout::Grid, vec![1.0; 3], 1.0), ExpKind::Libm, "rbf.observer")
        .unwrap_err();
    assert_eq!(e.field, "rbf.observer.half_range");
    let e = Rbf::<256, 4>::from_config(&network(Layout::Grid, vec![1.0; 4], -1.0), ExpKind::Libm, "rbf.observer")
        .unwrap_err();
    assert_eq!(e.message, "rbf.observer.width must be > 0, got -1");
}

#[test]
fn grid_factoring_agrees_with_the_direct_formula() {
    // The factorised grid path multiplies I one-dimensional Gaussians; the
    // direct path takes one exp of the summed distance: a few ulp apart.
    for exp in [ExpKind::Fast, ExpKind::Libm] {
        let r8 = vec![0.5, 0.5, 1.0, 1.0, 0.5, 0.5, 1.0, 1.0];
        let factored = Rbf::<256, 8>::from_config(&network(Layout::Grid, r8, 0.9), exp, "g").unwrap();
        let direct = factored.clone().without_grid_factoring();
        let (mut a, mut b) = (SVector::<f64, 256>::zeros(), SVector::<f64, 256>::zeros());
        for k in 0..20 {
            let x = SVector::<f64, 8>::from_fn(|i, _| ((k * 5 + i * 3) % 13) as f64 * 0.15 - 0.9);
            factored.eval(&x, &mut a);
            direct.eval(&x, &mut b);
            for i in 0..256 {
                assert!((a[i] - b[i]).abs() <= 1e-14 * b[i].max(1e-300), "{exp:?} node {i}: {} vs {}", a[i], b[i]);
            }
        }
    }
}
