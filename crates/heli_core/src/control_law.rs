//! The pieces of the control laws (48), (53), (55)-(57), (65)-(67).

use nalgebra::{SMatrix, SVector};

use crate::config::{C2Sign, ControllerConfig};
use crate::{Mat2, Vec2};

impl ControllerConfig {
    #[inline]
    pub fn c1(&self) -> Vec2 {
        Vec2::new(self.c1[0], self.c1[1])
    }

    /// `s c2`, with s = +1 (Lyapunov-consistent) or -1 (as printed in (53)).
    #[inline]
    pub fn signed_c2(&self) -> Vec2 {
        let s = match self.c2_sign {
            C2Sign::Lyapunov => 1.0,
            C2Sign::Printed => -1.0,
        };
        Vec2::new(s * self.c2[0], s * self.c2[1])
    }

    /// The control (55) (and (65)):
    /// `u = -B^-1 z2 zeta^2 |gamma|^2 / sqrt(zeta^2 |z2|^2 |gamma|^2 + epsilon)`.
    #[inline]
    pub fn control(&self, b_inv: &Mat2, z2: &Vec2, gamma: &Vec2, zeta_hat: f64) -> Vec2 {
        let zeta2 = zeta_hat * zeta_hat;
        let g2 = gamma.norm_squared();
        let gain = zeta2 * g2 / (zeta2 * z2.norm_squared() * g2 + self.epsilon).sqrt();
        -(b_inv * z2) * gain
    }

    /// The zeta law (56): `zeta_hat' = lambda3 (z2.gamma - sigma3 zeta_hat)`.
    #[inline]
    pub fn zeta_hat_dot(&self, z2: &Vec2, gamma: &Vec2, zeta_hat: f64) -> f64 {
        self.lambda3 * (z2.dot(gamma) - self.sigma3 * zeta_hat)
    }

    /// The weight law (57): `W3' = lambda4 (S z2^T - sigma4 W3)`.
    #[inline]
    pub fn w3_dot<const N: usize>(
        &self,
        s: &SVector<f64, N>,
        z2: &Vec2,
        w3: &SMatrix<f64, N, 2>,
        dw3: &mut SMatrix<f64, N, 2>,
    ) {
        let columns = w3.as_slice().chunks_exact(N).zip(dw3.as_mut_slice().chunks_exact_mut(N));
        for (j, (wj, dwj)) in columns.enumerate() {
            let z = z2[j];
            for ((d, &wi), &si) in dwj.iter_mut().zip(wj).zip(s.as_slice()) {
                *d = self.lambda4 * (si * z - self.sigma4 * wi);
            }
        }
    }

    /// `tanh(z2 / d1)`, the smooth sign of (66)-(67).
    #[inline]
    pub fn smooth_sign(&self, z2: &Vec2) -> Vec2 {
        z2.map(|v| (v / self.d1).tanh())
    }

    /// The Omega_f law (67): `lambda5 (z2.tanh(z2/d1) - sigma5 Omega_f)`.
    #[inline]
    pub fn omega_f_dot(&self, z2: &Vec2, omega_f: f64) -> f64 {
        self.lambda5 * (z2.dot(&self.smooth_sign(z2)) - self.sigma5 * omega_f)
    }
}
