//! The regressor estimator against closed forms, and the sensor noise source.

use heli_core::model::signals::NoiseSource;
use heli_core::scenario::{EstimatorConfig, SensorConfig};
use heli_core::{Vec2, Vec4};

/// Filter states at rest on constant y and phi: `F y = y`, `F phi = phi`, so
/// `z = k y` and `psi = phi`.
fn at_rest(y: Vec2, phi: Vec2) -> (Vec4, Vec4) {
    (Vec4::new(y[0], y[1], 0.0, 0.0), Vec4::new(phi[0], phi[1], 0.0, 0.0))
}

#[test]
fn gradient_is_the_normalised_static_regression() {
    let est = EstimatorConfig { rate_limit: 0.0, ..EstimatorConfig::default() };
    let (d, k) = (Vec2::new(0.3, 0.9), Vec2::new(2.0, 0.5));
    let (phi, y) = (Vec2::new(0.4, -0.2), Vec2::new(0.1, 0.3));
    let (fy, fphi) = at_rest(y, phi);
    let h = 1.25; // lambda_hat = 0.8
    let r = est.h_rate(&y, (d, k), &fy, &fphi, h);
    let z = k.component_mul(&y);
    let eps = z - phi * 0.8;
    let g = est.gamma * phi.dot(&eps) / (1.0 + est.kappa * phi.norm_squared());
    assert!((r - (-h * h * g)).abs() < 1e-12, "{} vs {}", r, -h * h * g);
    let (dfy, dfphi) = est.filter_rates(&y, &phi, &fy, &fphi);
    assert_eq!(dfy, Vec4::zeros());
    assert_eq!(dfphi, Vec4::zeros());
}

#[test]
fn lambda_at_the_true_value_is_a_rest_point() {
    let est = EstimatorConfig::default();
    let (d, k) = (Vec2::new(0.3, 0.9), Vec2::new(2.0, 0.5));
    let lam = 0.6;
    let y = Vec2::new(0.1, -0.05);
    // z = k y = lam psi  =>  psi = k y / lam
    let phi = k.component_mul(&y) / lam;
    let (fy, fphi) = at_rest(y, phi);
    let r = est.h_rate(&y, (d, k), &fy, &fphi, 1.0 / lam);
    assert!(r.abs() < 1e-12);
}

#[test]
fn rate_limit_and_projection_bound_the_law() {
    let est = EstimatorConfig::default(); // rate_limit 5, [0.2, 1]
    let (d, k) = (Vec2::zeros(), Vec2::new(50.0, 50.0));
    let phi = Vec2::new(1.0, 1.0);
    let y = Vec2::new(1.0, 1.0); // z = 50 psi: pushes lambda_hat up hard
    let (fy, fphi) = at_rest(y, phi);
    let h = 2.0; // lambda_hat 0.5, inside
    let r = est.h_rate(&y, (d, k), &fy, &fphi, h);
    assert!((r - (-h * h * 5.0)).abs() < 1e-12, "limited to 5/s: {}", r);
    // at lam_max and pushed further up: no motion
    let r = est.h_rate(&y, (d, k), &fy, &fphi, 1.0);
    assert_eq!(r, 0.0);
    // a state past the bound (lambda 1.25) is returned to it, not moved on
    let r = est.h_rate(&y, (d, k), &fy, &fphi, 0.8);
    assert!((r - (1.0 - 0.8) / est.antiwindup_tau).abs() < 1e-12);
    assert_eq!(est.projected_h(0.8), 1.0);
    assert_eq!(est.projected_h(-3.0), 1.0);
    assert_eq!(est.projected_h(100.0), 5.0);
}

#[test]
fn filters_are_the_second_order_lag() {
    // F(s) = w^2/(s+w)^2 in the state form [F v, s F v]: its derivative
    let est = EstimatorConfig::default();
    let w = est.omega_f;
    let fy = Vec4::new(0.1, 0.2, 0.3, 0.4);
    let y = Vec2::new(1.0, -1.0);
    let (dfy, _) = est.filter_rates(&y, &Vec2::zeros(), &fy, &Vec4::zeros());
    let expect = Vec4::new(0.3, 0.4, w * w * (1.0 - 0.1) - 2.0 * w * 0.3, w * w * (-1.0 - 0.2) - 2.0 * w * 0.4);
    assert!((dfy - expect).norm() < 1e-12);
}

#[test]
fn noise_is_standard_normal_and_seeded() {
    let cfg = SensorConfig { noise: [2.0, 0.5], ..SensorConfig::default() };
    let mut a = NoiseSource::new(11);
    let n = 200_000;
    let (mut s, mut s2) = (Vec2::zeros(), Vec2::zeros());
    for _ in 0..n {
        let v = a.draw(&cfg);
        s += v;
        s2 += v.component_mul(&v);
    }
    let mean = s / n as f64;
    let var = s2 / n as f64 - mean.component_mul(&mean);
    for (j, sigma) in [2.0f64, 0.5].into_iter().enumerate() {
        assert!(mean[j].abs() < 4.0 * sigma / (n as f64).sqrt(), "mean {j}: {}", mean[j]);
        assert!((var[j].sqrt() / sigma - 1.0).abs() < 0.01, "std {j}: {}", var[j].sqrt());
    }
    let (mut b, mut c) = (NoiseSource::new(11), NoiseSource::new(12));
    let first = NoiseSource::new(11).draw(&cfg);
    assert_eq!(b.draw(&cfg), first);
    assert_ne!(c.draw(&cfg), first);
    assert_eq!(NoiseSource::new(3).draw(&SensorConfig::default()), Vec2::zeros());
}
