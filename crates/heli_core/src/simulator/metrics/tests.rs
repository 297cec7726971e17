//! The metric table against the metrics, and the settle time's interpolation
//! against its chord bound.

use super::*;

/// Every "number" of the table has its values, as wide as its
/// components (one for a single number), and one unit per component.
#[test]
fn the_metric_table_matches_the_metrics() {
    let m = MetricsAccumulator::new(1.0, 0.6).finish();
    for e in METRIC_TABLE {
        assert_eq!(e.units.len(), e.components.len().max(1), "{}", e.name);
        match e.kind {
            "number" => assert_eq!(m.values(e.name).map(<[f64]>::len), Some(e.components.len().max(1)), "{}", e.name),
            _ => assert!(m.values(e.name).is_none(), "{}", e.name),
        }
    }
    let names: std::collections::BTreeSet<_> = METRIC_TABLE.iter().map(|e| e.name).collect();
    assert_eq!(names.len(), METRIC_TABLE.len(), "names are unique");
}

/// The settle time of `lambda_hat = lambda (1 + a e^{-(t - Tf)/tau})`,
/// sampled every h: the band is entered at `tau ln(a / band)` after Tf.
fn settle(h: f64) -> f64 {
    let (tf, lambda, a, tau) = (1.0, 0.6, 0.1, 0.3);
    let mut acc = MetricsAccumulator::new(tf, lambda);
    let zero = Vec2::zeros();
    for k in 0..=(3.0 / h).round() as u64 {
        let t = k as f64 * h;
        let lambda_hat = if t > tf { lambda * (1.0 + a * (-(t - tf) / tau).exp()) } else { 1.0 };
        acc.add(t, true, &zero, &Vec4::zeros(), lambda_hat, &zero, &zero);
    }
    acc.finish().lambda_settle_time - tau * (a / SETTLE_BAND).ln()
}

/// The interpolated band entry is within the chord's error bound,
/// `h^2/8 |g''/g'|` (= `h^2 / (8 tau)` for this exponential), at every
/// spacing: second order, far inside one sample (the entry used to sit
/// on the grid, up to h late).
#[test]
fn settle_time_is_within_the_chord_bound() {
    // Margin over the leading-order bound for the curvature's change
    // across one interval (tau / h >= 30 here).
    const MARGIN: f64 = 1.1;
    for h in [1e-2, 5e-3, 2e-3, 1e-3] {
        let bound = h * h / (8.0 * 0.3);
        let e = settle(h).abs();
        assert!(e <= MARGIN * bound, "error {e} at h = {h}, bound {bound}");
    }
}
