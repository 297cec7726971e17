//! The wind's unit tests: the gust statistics against the Ornstein-Uhlenbeck
//! closed forms, the seeds, the rules and the hold across the grid.

use super::*;
use crate::linalg::Vec4;

fn gusts(seed: u64) -> DisturbanceConfig {
    DisturbanceConfig { kind: DisturbanceKind::Gusts, seed, ..DisturbanceConfig::default() }
}

/// Samples g_0 .. g_{n-1} of one channel.
fn samples(cfg: &DisturbanceConfig, n: usize, channel: usize) -> Vec<f64> {
    let mut w = Wind::new(cfg);
    (0..n)
        .map(|_| {
            let g = w.torque()[channel] - cfg.mean[channel];
            w.next();
            g
        })
        .collect()
}

/// Samples, their sum of squares about zero and the lag-k sample autocovariance.
fn autocovariance(x: &[f64], lag: usize) -> f64 {
    let n = x.len() - lag;
    (0..n).map(|i| x[i] * x[i + lag]).sum::<f64>() / n as f64
}

/// Five standard errors: a correct generator fails a check this wide
/// with probability below 1e-6 per check.
const Z: f64 = 5.0;

/// Samples for the statistics: enough that five standard errors are a few %.
const N: usize = 400_000;

#[test]
fn variance_and_lag_one_match_the_ou_closed_form() {
    let cfg = gusts(3);
    let a = cfg.lag_one();
    for channel in 0..2 {
        let x = samples(&cfg, N, channel);
        let s2 = cfg.amplitude[channel].powi(2);
        // An AR(1) with coefficient a: the sample variance's standard error
        // is s2 sqrt(2 (1 + a^2) / (n (1 - a^2))) (Bartlett).
        let var = autocovariance(&x, 0);
        let se_var = s2 * (2.0 * (1.0 + a * a) / (N as f64 * (1.0 - a * a))).sqrt();
        assert!((var - s2).abs() < Z * se_var, "var {var} vs {s2} +- {}", Z * se_var);
        // Lag-1 autocorrelation: a, standard error sqrt((1 - a^2) / n).
        let rho = autocovariance(&x, 1) / var;
        let se_rho = ((1.0 - a * a) / N as f64).sqrt();
        assert!((rho - a).abs() < Z * se_rho, "rho {rho} vs {a} +- {}", Z * se_rho);
        // Lag 10: a^10 (the exponential decay of the first-order spectrum's
        // transform); Bartlett's bound for an AR(1) at lag k.
        let rho10 = autocovariance(&x, 10) / var;
        let a10 = a.powi(10);
        let se10 = (((1.0 + a * a) * (1.0 - a.powi(20)) / (1.0 - a * a) - 20.0 * a.powi(20)) / N as f64).sqrt();
        assert!((rho10 - a10).abs() < Z * se10, "rho10 {rho10} vs {a10} +- {}", Z * se10);
    }
    // The channels are independent: their cross-correlation is zero.
    let (p, y) = (samples(&cfg, N, 0), samples(&cfg, N, 1));
    let cross = p.iter().zip(&y).map(|(a, b)| a * b).sum::<f64>() / N as f64;
    let se = cfg.amplitude[0] * cfg.amplitude[1] * ((1.0 + a * a) / (N as f64 * (1.0 - a * a))).sqrt();
    assert!(cross.abs() < Z * se, "cross {cross} +- {}", Z * se);
}

#[test]
fn spectrum_matches_the_first_order_closed_form() {
    // Periodogram of the held samples averaged over segments against the
    // AR(1) spectrum S(f) = sigma^2 (1 - a^2) Δ / |1 - a e^{-i 2 pi f Δ}|^2,
    // the first-order (Lorentzian) one 2 sigma^2 f_c / (pi (f_c^2 + f^2))
    // at f << 1/Δ. Averaging M segments leaves a relative standard error
    // of 1/sqrt(M) in each band (a chi^2 with 2M degrees of freedom).
    let cfg = gusts(11);
    let (a, d, s2) = (cfg.lag_one(), cfg.sample_dt, cfg.amplitude[0].powi(2));
    let len = 1024; // 10.24 s per segment, frequency resolution ~0.1 Hz
                    // 4000 segments: a band's relative standard error is 1.6 %, and the
                    // periodogram's leakage bias ~1 / (len (1 - a)) = 1.6 % is inside Z of it.
    let segments = 4000;
    let x = samples(&cfg, len * segments, 0);
    for f in [0.2, 1.0, 3.0] {
        let bin = (f * len as f64 * d).round() as usize;
        let fb = bin as f64 / (len as f64 * d);
        let phase: Vec<(f64, f64)> =
            (0..len).map(|i| (-std::f64::consts::TAU * (bin * i) as f64 / len as f64).sin_cos()).collect();
        let mut power = 0.0;
        for seg in x.chunks(len) {
            let (mut re, mut im) = (0.0, 0.0);
            for (v, (s, c)) in seg.iter().zip(&phase) {
                re += v * c;
                im += v * s;
            }
            // One-sided density: 2 |X|^2 Δ / len.
            power += 2.0 * (re * re + im * im) * d / len as f64;
        }
        power /= segments as f64;
        let w = std::f64::consts::TAU * fb * d;
        let ar1 = 2.0 * s2 * (1.0 - a * a) * d / (1.0 - 2.0 * a * w.cos() + a * a);
        let lorentz = 2.0 * s2 * cfg.bandwidth / (std::f64::consts::PI * (cfg.bandwidth.powi(2) + fb * fb));
        let se = 1.0 / (segments as f64).sqrt();
        assert!((power / ar1 - 1.0).abs() < Z * se, "f {fb}: {power} vs AR(1) {ar1}");
        // The grid resolves the bandwidth: the exact AR(1) density is the
        // first-order one to a few % up to 3 f_c (here Δ f_c = 0.01).
        assert!((ar1 / lorentz - 1.0).abs() < 0.02, "f {fb}: AR(1) {ar1} vs first order {lorentz}");
    }
}

#[test]
fn a_seed_gives_one_sequence_and_seeds_differ() {
    let a = samples(&gusts(5), 1000, 1);
    assert_eq!(a, samples(&gusts(5), 1000, 1));
    let b = samples(&gusts(6), 1000, 1);
    assert!(a.iter().zip(&b).all(|(x, y)| x != y));
    // Not the sensor noise's stream of the same seed.
    let mut sensor = NoiseSource::new(5);
    let w = sensor.normal_pair()[1] * gusts(5).amplitude[1];
    assert_ne!(a[0], w);
}

#[test]
fn no_wind_is_zero_and_mean_adds() {
    let none = DisturbanceConfig::default();
    assert!(!none.active());
    let mut w = Wind::new(&none);
    for _ in 0..10 {
        assert_eq!(w.torque(), Vec2::zeros());
        w.next();
    }
    let zero = DisturbanceConfig { amplitude: [0.0; 2], ..gusts(1) };
    assert!(!zero.active());
    let steady = DisturbanceConfig { amplitude: [0.0; 2], mean: [0.02, -0.01], ..gusts(1) };
    let mut w = Wind::new(&steady);
    w.next();
    assert_eq!(w.torque(), Vec2::new(0.02, -0.01));
}

#[test]
fn rules_name_field_and_value() {
    let bad = |cfg: DisturbanceConfig, field: &str| {
        let e = cfg.validate().unwrap_err();
        assert_eq!(e.field, field, "{}", e.message);
    };
    bad(DisturbanceConfig { amplitude: [-1.0, 0.0], ..gusts(0) }, "disturbance.amplitude[0]");
    bad(DisturbanceConfig { mean: [0.0, f64::NAN], ..gusts(0) }, "disturbance.mean[1]");
    bad(DisturbanceConfig { bandwidth: 0.0, ..gusts(0) }, "disturbance.bandwidth");
    bad(DisturbanceConfig { sample_dt: -1.0, ..gusts(0) }, "disturbance.sample_dt");
    bad(DisturbanceConfig { sample_dt: 0.2, ..gusts(0) }, "disturbance.sample_dt");
    let e = gusts(0).validate_grid(3e-3).unwrap_err();
    assert!(e.message.contains("whole multiple"), "{}", e.message);
    assert_eq!(gusts(0).validate_grid(1e-4), Ok(100));
}

#[test]
fn hold_crosses_the_grid_at_its_points() {
    // Holding across grid points in one call equals two calls that meet
    // at one (binary fractions: the spans are exact).
    let plant = PlantParams::aero2();
    let d = 1.0 / 64.0;
    let cfg = DisturbanceConfig { sample_dt: d, ..gusts(2) };
    let o = Vec2::new(3.0, -1.0);
    let x0 = PlantState::at_rest(Vec4::new(0.1, 0.0, 0.0, 0.2));
    let (mut x1, mut x2) = (x0, x0);
    let mut rk = Rk4::new(&x0);
    let (mut w1, mut w2) = (Wind::new(&cfg), Wind::new(&cfg));
    let dt = 1.0 / 1024.0;
    w1.hold(&plant, &mut x1, &mut rk, &o, 0.0, 2.5 * d, dt);
    w2.hold(&plant, &mut x2, &mut rk, &o, 0.0, d, dt);
    w2.hold(&plant, &mut x2, &mut rk, &o, d, 1.5 * d, dt);
    assert_eq!(w1.interval(), 2);
    assert_eq!(w2.interval(), 2);
    assert_eq!(x1, x2);
    // Without wind, one span in equal sub-steps, as before the wind.
    let mut calm = Wind::new(&DisturbanceConfig::default());
    let mut x3 = x0;
    calm.hold(&plant, &mut x3, &mut rk, &o, 0.0, 2.5 * d, dt);
    let mut rk4 = Rk4::new(&x0.x);
    let mut x4 = x0.x;
    for _ in 0..40 {
        rk4.step(|_, y: &Vec4, dy: &mut Vec4| *dy = plant.derivative(y, &o), 0.0, &mut x4, dt, false);
    }
    assert_eq!(x3.x, x4);
    assert_ne!(x1, x3);
}
