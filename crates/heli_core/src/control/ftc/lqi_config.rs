//! The `[ftlqr]` section: the fault-tolerant LQ servo's gains and Kalman
//! filter (`controller.kind = "ftlqr"`, `docs/ftc-machine.md`), computed from
//! the model by `heli.design.ftlqr` and stored here, so that a run needs no
//! design tools, and the design's constants that computation reads.

use serde::{Deserialize, Serialize};

use crate::error::ConfigError;
use crate::linalg::Mat2;
use crate::validate::{each, finite, non_negative, positive, Check};

/// The LQ servo on the plant, rotor and amplifier model `[x1, x2, f, va]`
/// with integral action, and its steady-state Kalman filter on
/// `[h_hat y_f, f]` with an acceleration-disturbance state.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FtLqrConfig {
    /// The LQ gain K on the states (one row per rotor): `[theta, psi]` (V/rad),
    /// `[theta', psi']` (V s/rad), the thrusts `[f1, f2]` (V/V) and the
    /// amplifier voltages `[va1, va2]` (V/V), deviations from the reference states.
    pub k: [[f64; 8]; 2],
    /// The LQ gain K_i on the integrals of `x1_hat - x_d` (V/(rad s)).
    pub ki: [[f64; 2]; 2],
    /// The Kalman filter's measurement-update gain (10 states by the 4
    /// measurements `[h_hat y_f, f]`): states `[x1, x2, f, va, d]`, d the
    /// acceleration disturbance (rad/s^2).
    pub kalman: [[f64; 4]; 10],
    /// The sample rate (Hz) the gains were computed for; the run's
    /// `simulation.sample_rate` must be it.
    pub sample_rate: f64,
    /// Back-calculation rate (1/s) of the integrals' anti-windup on the limited command.
    pub antiwindup: f64,
    /// Design: Bryson's angle error, a fraction of the reference amplitude.
    pub err_frac: f64,
    /// Design: the weights' bandwidth `w_b = bw_factor a_m` (a_m the rotor pole).
    pub bw_factor: f64,
    /// Design: the largest thrust gain K_f,ii, which sets the overdrive
    /// weight; below 1, so that a rotor without lag keeps the loop stable.
    pub kf_target: f64,
    /// Design: the Kalman filter's position-rate-disturbance bandwidth,
    /// `kf_bw_factor a_m`.
    pub kf_bw_factor: f64,
    /// Design: the Kalman filter's thrust bandwidth (rad/s), so that it follows the tachometer.
    pub thrust_bw: f64,
    /// Design: the tachometer's thrust noise (V) the Kalman filter assumes.
    pub thrust_noise: f64,
}

impl Default for FtLqrConfig {
    /// The design for `PlantParams.aero2_twin()` as the model at 500 Hz with
    /// the twin's encoders and noise (`heli.design.ftlqr`, 10 significant
    /// digits; tests/test_ftc.py re-designs it).
    #[rustfmt::skip]
    fn default() -> Self {
        Self {
            k: [
                [67.0785782, -26.44382954, 33.47425754, -11.42289598, 0.4745701649, -0.1080214108, 0.06412083947, -0.004830908833],
                [32.9454909, 54.75993171, 16.79643902, 24.30225386, -0.1061629839, 0.6, -0.004744638651, 0.06903296289],
            ],
            ki: [
                [61.71506567, -25.50897703],
                [29.84804987, 51.83086666],
            ],
            kalman: [
                [0.05728469277, -9.900553705e-07, 3.205404177e-09, 1.36804626e-09],
                [-5.017787006e-07, 0.05734270797, -3.104968056e-09, 5.937403781e-09],
                [0.8447520329, -2.964276353e-05, 3.312176398e-06, 1.413608227e-06],
                [-1.503363103e-05, 0.8464839158, -3.208593088e-06, 6.135554302e-06],
                [4.926694579e-06, -9.416233927e-06, 0.9877996242, 5.215121836e-14],
                [2.102682133e-06, 1.800597685e-05, 5.215121836e-14, 0.9877996242],
                [1.48156166e-15, -3.612472663e-15, 4.118077458e-15, -2.764807197e-21],
                [1.241516968e-15, 6.633529663e-15, -1.18307421e-21, 4.118079043e-15],
                [6.291055448, 3.358179889e-06, -2.165179917e-08, -9.240825562e-09],
                [1.646607756e-06, 6.290861869, 2.097401633e-08, -4.010706686e-08],
            ],
            sample_rate: 500.0,
            antiwindup: 10.0,
            err_frac: 0.02,
            bw_factor: 0.42,
            kf_target: 0.6,
            kf_bw_factor: 2.5,
            thrust_bw: 200.0,
            thrust_noise: 0.025,
        }
    }
}

impl FtLqrConfig {
    /// The section's rules.
    pub fn validate(&self) -> Check {
        for (i, row) in self.k.iter().enumerate() {
            each(&format!("ftlqr.k[{i}]"), row, finite)?;
        }
        for (i, row) in self.ki.iter().enumerate() {
            each(&format!("ftlqr.ki[{i}]"), row, finite)?;
        }
        for (i, row) in self.kalman.iter().enumerate() {
            each(&format!("ftlqr.kalman[{i}]"), row, finite)?;
        }
        if self.ki_matrix().try_inverse().is_none() {
            return Err(ConfigError::new(
                "ftlqr.ki",
                format!("{:?}", self.ki),
                "must be invertible (the anti-windup's map)",
            ));
        }
        positive("ftlqr.sample_rate", self.sample_rate)?;
        non_negative("ftlqr.antiwindup", self.antiwindup)?;
        for (name, v) in [
            ("err_frac", self.err_frac),
            ("bw_factor", self.bw_factor),
            ("kf_bw_factor", self.kf_bw_factor),
            ("thrust_bw", self.thrust_bw),
            ("thrust_noise", self.thrust_noise),
        ] {
            positive(&format!("ftlqr.{name}"), v)?;
        }
        if !(self.kf_target > 0.0 && self.kf_target < 1.0) {
            return Err(ConfigError::new("ftlqr.kf_target", self.kf_target, "must be in (0, 1)"));
        }
        Ok(())
    }

    /// K_i as a matrix.
    pub fn ki_matrix(&self) -> Mat2 {
        Mat2::new(self.ki[0][0], self.ki[0][1], self.ki[1][0], self.ki[1][1])
    }
}
