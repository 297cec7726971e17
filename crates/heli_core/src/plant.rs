//! The 2-DOF helicopter, (1)-(7), with the corrected shape of A(x) (docs/errata.md, erratum 1).

use crate::config::PlantParams;
use crate::{Mat2, Vec2, Vec4};

/// A(x), B(x) and B(x)^-1 at one state, from one evaluation of sin/cos(theta).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantTerms {
    pub a: Vec2,
    pub b: Mat2,
    pub b_inv: Mat2,
}

impl PlantParams {
    /// The inertia terms `a12 = Jp + m l^2` and `a22 = Jy + m l^2 cos^2(theta)`
    /// of (7), with c = cos(theta).
    #[inline]
    fn inertia(&self, c: f64) -> (f64, f64) {
        let ml2 = self.m * self.l * self.l;
        (self.jp + ml2, self.jy + ml2 * c * c)
    }

    /// The drift `A(x) = [a11/a12, a21/a22]` of (6)-(7), with s, c = sin, cos(theta).
    #[inline]
    fn drift_sc(&self, x: &Vec4, s: f64, c: f64) -> Vec2 {
        let (theta, theta_dot, psi_dot) = (x[0], x[2], x[3]);
        let ml2 = self.m * self.l * self.l;
        let gravity = if self.gravity { self.m * self.g * self.l * c } else { 0.0 };
        let a11 = -gravity - self.ksp * theta - self.dpp * theta_dot - ml2 * psi_dot * psi_dot * s * c;
        let a21 = -self.dyy * psi_dot + 2.0 * ml2 * theta_dot * psi_dot * s * c;
        let (a12, a22) = self.inertia(c);
        Vec2::new(a11 / a12, a21 / a22)
    }

    /// B(x) of (6) and its inverse in closed form (`validate` guarantees
    /// Kpp Kyy - Kpy Kyp != 0), with c = cos(theta).
    #[inline]
    fn input_matrices(&self, c: f64) -> (Mat2, Mat2) {
        let (a12, a22) = self.inertia(c);
        let det = self.kpp * self.kyy - self.kpy * self.kyp;
        let b = Mat2::new(self.kpp / a12, self.kpy / a12, self.kyp / a22, self.kyy / a22);
        let b_inv = Mat2::new(self.kyy * a12, -self.kpy * a22, -self.kyp * a12, self.kpp * a22) / det;
        (b, b_inv)
    }

    /// The degree-1 terms of A(x) at theta = 0, `A(x) = -d x2 - k x1 + ...`:
    /// `d = [Dpp / a12, Dyy / a22(0)]`, `k = [Ksp / a12, 0]`. They look the same
    /// at every sensor scale (`docs/measured-signals.md` §2.2).
    pub fn linear_part(&self) -> (Vec2, Vec2) {
        let (a12, a22) = self.inertia(1.0);
        (Vec2::new(self.dpp / a12, self.dyy / a22), Vec2::new(self.ksp / a12, 0.0))
    }

    /// A(x), B(x), B(x)^-1 at x, (6)-(7).
    #[inline]
    pub fn terms(&self, x: &Vec4) -> PlantTerms {
        let (s, c) = x[0].sin_cos();
        let (b, b_inv) = self.input_matrices(c);
        PlantTerms { a: self.drift_sc(x, s, c), b, b_inv }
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

    /// The true plant `x' = [x2, A(x) + B(x) o + Delta A(x)]`, (3)-(4), for the
    /// actuator output `o = O(u)`.
    #[inline]
    pub fn derivative(&self, x: &Vec4, o: &Vec2) -> Vec4 {
        let (s, c) = x[0].sin_cos();
        let (b, _) = self.input_matrices(c);
        let acc = self.drift_sc(x, s, c) + b * o + self.uncertainty_term(x);
        Vec4::new(x[2], x[3], acc[0], acc[1])
    }
}
