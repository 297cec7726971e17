//! What a run reports: the [`Sample`] of each instant it evaluates, and the
//! caller-owned [`Record`] buffers a rollout fills, one row every
//! `simulation.record_dt` (the record grid the metrics are taken on).

use crate::control::controller::ControlOutput;
use crate::linalg::{Vec2, Vec4};

/// Everything recorded at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sample {
    pub t: f64,
    pub x: Vec4,
    pub x_hat: Vec4,
    pub x_d: Vec2,
    /// The command, before saturation and dead zone.
    pub u: Vec2,
    /// O(sat(u)), what reaches the plant.
    pub u_applied: Vec2,
    pub y_f: Vec2,
    pub lambda_hat: f64,
    pub zeta_hat: f64,
    /// The controller's evaluation at this instant (z1, z2, alpha1, alpha1',
    /// gamma and the networks' terms).
    pub control: ControlOutput,
}

/// Caller-owned buffers for a rollout: row-major, `len()` rows.
pub struct Record<'a> {
    pub t: &'a mut [f64],
    pub x: &'a mut [f64],
    pub x_hat: &'a mut [f64],
    pub x_d: &'a mut [f64],
    pub u: &'a mut [f64],
    pub u_applied: &'a mut [f64],
    pub y_f: &'a mut [f64],
    pub lambda_hat: &'a mut [f64],
    pub zeta_hat: &'a mut [f64],
}

impl Record<'_> {
    pub fn len(&self) -> usize {
        self.t.len()
    }

    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Row i := the sample s.
    #[inline]
    pub(crate) fn write(&mut self, i: usize, s: &Sample) {
        self.t[i] = s.t;
        self.x[4 * i..4 * i + 4].copy_from_slice(s.x.as_slice());
        self.x_hat[4 * i..4 * i + 4].copy_from_slice(s.x_hat.as_slice());
        self.x_d[2 * i..2 * i + 2].copy_from_slice(s.x_d.as_slice());
        self.u[2 * i..2 * i + 2].copy_from_slice(s.u.as_slice());
        self.u_applied[2 * i..2 * i + 2].copy_from_slice(s.u_applied.as_slice());
        self.y_f[2 * i..2 * i + 2].copy_from_slice(s.y_f.as_slice());
        self.lambda_hat[i] = s.lambda_hat;
        self.zeta_hat[i] = s.zeta_hat;
    }
}
