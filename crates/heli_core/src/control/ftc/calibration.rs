//! The calibration of the fault estimator (`docs/ftc-machine.md`, "The fault
//! estimator"): while the sensor is healthy (lambda = 1 known), a least
//! squares per channel of `z_i = F[s^2 + d_i s + k_i] y_i - a0_i` on
//! `[B0_i1 F f1, B0_i2 F f2, F y_i, s F y_i]` learns how far the model's
//! input gain (and degree-1 terms) are off, so that after the fault the
//! input-gain error is not taken for the sensor's. A ridge pulls towards
//! the model, `theta = [1, 1, 0, 0]`; a channel without stiffness (yaw) has
//! no `F y` regressor. Solved once, at the end of the window, by a
//! fixed-size Cholesky factorisation; a sensor step inside the window
//! keeps the model (the calibration is aborted).

use nalgebra::{Matrix3, Matrix4, Vector3, Vector4};

/// The calibration's sums and result, per channel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Calibration {
    normal: [Matrix4<f64>; 2],
    rhs: [Vector4<f64>; 2],
    /// `[input gain of f1, of f2, stiffness, damping]` corrections per channel.
    pub theta: [Vector4<f64>; 2],
    /// A sensor step came inside the window: the model is kept.
    pub aborted: bool,
    /// Solved (at the window's end).
    pub done: bool,
}

/// The model's values, `theta = [1, 1, 0, 0]`.
fn model_theta() -> Vector4<f64> {
    Vector4::new(1.0, 1.0, 0.0, 0.0)
}

impl Calibration {
    /// Nothing accumulated; theta is the model's.
    pub fn new() -> Self {
        Self {
            normal: [Matrix4::zeros(); 2],
            rhs: [Vector4::zeros(); 2],
            theta: [model_theta(); 2],
            aborted: false,
            done: false,
        }
    }

    /// One sample of channel i: the regressors `phi` and the target z.
    #[inline]
    pub fn add(&mut self, i: usize, phi: &Vector4<f64>, z: f64) {
        self.normal[i] += phi * phi.transpose();
        self.rhs[i] += phi * z;
    }

    /// Solve both channels' ridge-regularised least squares; `stiff[i]`:
    /// channel i has a stiffness term (else its `F y` regressor is left out).
    pub fn solve(&mut self, stiff: [bool; 2], ridge: f64) {
        self.done = true;
        let th0 = model_theta();
        for i in 0..2 {
            let a = &self.normal[i];
            let b = self.rhs[i] - a * th0;
            let mut th = th0;
            if stiff[i] {
                let mu = ridge * a.trace() / 4.0 + 1e-12;
                let m = a + Matrix4::identity() * mu;
                if let Some(step) = m.cholesky().map(|c| c.solve(&b)) {
                    th += step;
                }
            } else {
                // Without the stiffness regressor (index 2).
                const KEEP: [usize; 3] = [0, 1, 3];
                let sub = Matrix3::from_fn(|r, c| a[(KEEP[r], KEEP[c])]);
                let mu = ridge * sub.trace() / 3.0 + 1e-12;
                let m = sub + Matrix3::identity() * mu;
                if let Some(step) = m.cholesky().map(|c| c.solve(&Vector3::from_fn(|r, _| b[KEEP[r]]))) {
                    for (r, &k) in KEEP.iter().enumerate() {
                        th[k] += step[r];
                    }
                }
            }
            self.theta[i] = th;
        }
        if self.aborted {
            self.theta = [th0; 2];
        }
    }
}

impl Default for Calibration {
    fn default() -> Self {
        Self::new()
    }
}
