//! The 2-DOF helicopter, (1)-(7), with the corrected shape of A(x) (NOTES.md erratum 1).

use crate::config::PlantParams;
use crate::{Mat2, Vec2, Vec4};

impl PlantParams {
    /// The inertia terms `a12 = Jp + m l^2` and `a22 = Jy + m l^2 cos^2(theta)` of (7).
    #[inline]
    pub fn inertia(&self, theta: f64) -> (f64, f64) {
        let ml2 = self.m * self.l * self.l;
        let c = theta.cos();
        (self.jp + ml2, self.jy + ml2 * c * c)
    }

    /// The drift `A(x) = [a11/a12, a21/a22]` of (6)-(7).
    #[inline]
    pub fn drift(&self, x: &Vec4) -> Vec2 {
        let (theta, theta_dot, psi_dot) = (x[0], x[2], x[3]);
        let (s, c) = theta.sin_cos();
        let ml2 = self.m * self.l * self.l;
        let gravity = if self.gravity { self.m * self.g * self.l * c } else { 0.0 };
        let a11 = -gravity - self.ksp * theta - self.dpp * theta_dot - ml2 * psi_dot * psi_dot * s * c;
        let a21 = -self.dyy * psi_dot + 2.0 * ml2 * theta_dot * psi_dot * s * c;
        let (a12, a22) = self.inertia(theta);
        Vec2::new(a11 / a12, a21 / a22)
    }

    /// The input matrix B(x) of (6); it depends on theta only.
    #[inline]
    pub fn input_matrix(&self, theta: f64) -> Mat2 {
        let (a12, a22) = self.inertia(theta);
        Mat2::new(self.kpp / a12, self.kpy / a12, self.kyp / a22, self.kyy / a22)
    }

    /// B(x)^-1 in closed form (`validate` guarantees Kpp Kyy - Kpy Kyp != 0).
    #[inline]
    pub fn input_matrix_inverse(&self, theta: f64) -> Mat2 {
        let (a12, a22) = self.inertia(theta);
        let det = self.kpp * self.kyy - self.kpy * self.kyp;
        Mat2::new(self.kyy * a12, -self.kpy * a22, -self.kyp * a12, self.kpp * a22) / det
    }

    /// The model uncertainty Delta A(x) of (4): the paper never states its own,
    /// so this is a smooth function bounded by `uncertainty` in each channel:
    /// `a [tanh(theta_dot) cos(psi), sin(theta) tanh(psi_dot)]`.
    #[inline]
    pub fn uncertainty_term(&self, x: &Vec4) -> Vec2 {
        if self.uncertainty == 0.0 {
            return Vec2::zeros();
        }
        let a = self.uncertainty;
        Vec2::new(a * x[2].tanh() * x[1].cos(), a * x[0].sin() * x[3].tanh())
    }

    /// The model's acceleration `A(x) + B(x) o`, without Delta A.
    #[inline]
    pub fn acceleration(&self, x: &Vec4, o: &Vec2) -> Vec2 {
        self.drift(x) + self.input_matrix(x[0]) * o
    }

    /// The true plant `x' = [x2, A(x) + B(x) o + Delta A(x)]`, (3)-(4), for the
    /// actuator output `o = O(u)`.
    #[inline]
    pub fn derivative(&self, x: &Vec4, o: &Vec2) -> Vec4 {
        let acc = self.acceleration(x, o) + self.uncertainty_term(x);
        Vec4::new(x[2], x[3], acc[0], acc[1])
    }
}
