//! The exogenous signals: the sensor fault (18) and the reference x_d.

use crate::config::{Fault, Reference};
use crate::{Vec2, Vec4};

impl Fault {
    /// The sensor gain at time t: 1 (healthy) up to Tf, `lam` after.
    #[inline]
    pub fn gain(&self, t: f64) -> Vec2 {
        if t > self.tf {
            Vec2::new(self.lam[0], self.lam[1])
        } else {
            Vec2::new(1.0, 1.0)
        }
    }

    /// The faulty measurement `y_f = lam x1` of (18), (21).
    #[inline]
    pub fn measure(&self, t: f64, x: &Vec4) -> Vec2 {
        self.gain(t).component_mul(&Vec2::new(x[0], x[1]))
    }

    /// The scalar lambda that h_hat estimates: the mean of the channels' gains.
    pub fn lambda_target(&self) -> f64 {
        0.5 * (self.lam[0] + self.lam[1])
    }
}

/// x_d and its first two derivatives at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RefSample {
    pub xd: Vec2,
    pub xd_dot: Vec2,
    pub xd_ddot: Vec2,
}

impl Reference {
    /// `x_d = offset + amplitude sin(omega t + phase)` and its derivatives.
    #[inline]
    pub fn eval(&self, t: f64) -> RefSample {
        let mut r = RefSample::default();
        for j in 0..2 {
            let w = self.omega[j];
            let (s, c) = (w * t + self.phase[j]).sin_cos();
            let a = self.amplitude[j];
            r.xd[j] = self.offset[j] + a * s;
            r.xd_dot[j] = a * w * c;
            r.xd_ddot[j] = -a * w * w * s;
        }
        r
    }
}
