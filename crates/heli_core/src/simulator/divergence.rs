//! When a run has diverged: a non-finite value, the numerical bounds
//! (`simulation.divergence_limit`, `simulation.command_limit`) and the
//! physical envelope of the Aero 2 (`simulation.envelope`), all of the
//! `[simulation]` section. A run that breaks one stops there with the reason,
//! the value and the bound.

use crate::linalg::{Vec2, Vec4};
use crate::scenario::simulation::SimulationConfig;

/// Which bound a diverged run broke.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DivergenceReason {
    /// A state, the command or the controller's state is NaN or infinite.
    NonFinite,
    /// Some |x_i| > `simulation.divergence_limit`.
    StateLimit,
    /// Some |controller state| > `simulation.divergence_limit`.
    ControllerState,
    /// Some |u_j| > `simulation.command_limit`.
    CommandLimit,
    /// |theta| > `simulation.envelope.pitch`.
    Pitch,
    /// |psi - psi_d| > `simulation.envelope.yaw_error`.
    YawError,
    /// |theta'| or |psi'| > `simulation.envelope.rate`.
    Rate,
    /// The adaptive integrator's step fell below its floor (the value is the
    /// step, the bound the floor): the solution is no longer smooth enough to
    /// follow at `simulation.rtol`.
    StepSize,
    /// The adaptive integrator tried more steps, accepted and rejected, than
    /// `simulation.max_steps` allows (the value is the attempts): a stiff
    /// loop that dp5 can only cross in ever shorter steps.
    StepBudget,
}

impl DivergenceReason {
    /// The configuration field of the bound ("non_finite" for a NaN or inf).
    pub fn field(&self) -> &'static str {
        match self {
            Self::NonFinite => "non_finite",
            Self::StateLimit => "simulation.divergence_limit",
            Self::ControllerState => "simulation.divergence_limit (controller state)",
            Self::CommandLimit => "simulation.command_limit",
            Self::Pitch => "simulation.envelope.pitch",
            Self::YawError => "simulation.envelope.yaw_error",
            Self::Rate => "simulation.envelope.rate",
            Self::StepSize => "simulation.rtol (step size)",
            Self::StepBudget => "simulation.max_steps",
        }
    }
}

/// A broken bound: the reason, the offending value and the bound.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Divergence {
    pub reason: DivergenceReason,
    pub value: f64,
    pub bound: f64,
}

/// The first entry of `v` with |v_i| > bound (or not finite), as |v_i|.
#[inline]
fn beyond(v: &[f64], bound: f64) -> Option<f64> {
    v.iter().map(|x| x.abs()).find(|a| !(*a <= bound))
}

/// The first bound of `sim` that a sample breaks, in this order: non-finite
/// values, `divergence_limit` on x, `command_limit` on u, then the envelope
/// (pitch, yaw error, rates). None inside every bound.
#[inline]
pub fn check(sim: &SimulationConfig, x: &Vec4, x_d: &Vec2, u: &Vec2) -> Option<Divergence> {
    let at = |reason, value, bound| Some(Divergence { reason, value, bound });
    if !(x.iter().all(|v| v.is_finite()) && u.iter().all(|v| v.is_finite())) {
        return at(DivergenceReason::NonFinite, f64::NAN, f64::NAN);
    }
    if let Some(v) = beyond(x.as_slice(), sim.divergence_limit) {
        return at(DivergenceReason::StateLimit, v, sim.divergence_limit);
    }
    if let Some(v) = beyond(u.as_slice(), sim.command_limit) {
        return at(DivergenceReason::CommandLimit, v, sim.command_limit);
    }
    let e = &sim.envelope;
    if !e.enabled {
        return None;
    }
    if let Some(v) = beyond(&[x[0]], e.pitch) {
        return at(DivergenceReason::Pitch, v, e.pitch);
    }
    if let Some(v) = beyond(&[x[1] - x_d[1]], e.yaw_error) {
        return at(DivergenceReason::YawError, v, e.yaw_error);
    }
    if let Some(v) = beyond(&[x[2], x[3]], e.rate) {
        return at(DivergenceReason::Rate, v, e.rate);
    }
    None
}
