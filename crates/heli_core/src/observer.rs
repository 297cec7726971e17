//! The adaptive observer (22)-(24) and its update laws (33)-(35).

use nalgebra::{SMatrix, SVector};

use crate::config::{HLaw, ObserverConfig};
use crate::{Vec2, Vec4};

impl ObserverConfig {
    /// P1 = diag[P11, P12] of (22).
    #[inline]
    pub fn p1(&self) -> Vec2 {
        Vec2::new(self.p11, self.p12)
    }

    /// P2 = diag[P21, P22] of (23).
    #[inline]
    pub fn p2(&self) -> Vec2 {
        Vec2::new(self.p21, self.p22)
    }

    /// The observer (22)-(23): `x_hat1' = x_hat2 + P1 nu`,
    /// `x_hat2' = acc_free + B(x_hat) O(u)`, where `nu = h_hat y_f - x_hat1` and
    /// `acc_free = A(x_hat) + P2 nu + W^T S(x_hat)` is the part that does not
    /// depend on u.
    #[inline]
    pub fn x_hat_dot(&self, x_hat: &Vec4, nu: &Vec2, acc_free: &Vec2, b_o: &Vec2) -> Vec4 {
        let p1 = self.p1();
        let acc = acc_free + b_o;
        Vec4::new(x_hat[2] + p1[0] * nu[0], x_hat[3] + p1[1] * nu[1], acc[0], acc[1])
    }

    /// The fault law (33); `e_pos = [e1, e2]`, `e_vel = [e3, e4]`.
    #[inline]
    pub fn h_hat_dot(&self, e_pos: &Vec2, e_vel: &Vec2, y_f: &Vec2, h_hat: f64) -> f64 {
        let position = self.p11 * e_pos[0] * y_f[0] + self.p12 * e_pos[1] * y_f[1];
        let velocity = self.p21 * e_vel[0] * y_f[0] + self.p22 * e_vel[1] * y_f[1];
        match self.h_law {
            HLaw::Corrected => self.r1 * (position + velocity) - self.r2 * h_hat,
            HLaw::Printed => self.r1 * position + velocity - self.r2 * h_hat,
        }
    }

    /// The weight laws (34)-(35): `W_j' = Lambda_j (S e_{2+j} - lambda_j W_j)`.
    #[inline]
    pub fn weights_dot<const N: usize>(
        &self,
        s: &SVector<f64, N>,
        e_vel: &Vec2,
        w: &SMatrix<f64, N, 2>,
        dw: &mut SMatrix<f64, N, 2>,
    ) {
        let gains = [(self.big_lambda1, self.lambda1), (self.big_lambda2, self.lambda2)];
        let columns = w.as_slice().chunks_exact(N).zip(dw.as_mut_slice().chunks_exact_mut(N));
        for (j, (wj, dwj)) in columns.enumerate() {
            let (big, small, e) = (gains[j].0, gains[j].1, e_vel[j]);
            for ((d, &wi), &si) in dwj.iter_mut().zip(wj).zip(s.as_slice()) {
                *d = big * (si * e - small * wi);
            }
        }
    }
}
