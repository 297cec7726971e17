//! The settle time's interpolation against its chord bound.

use super::*;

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
