//! The networks' terms of one evaluation ([`NetworkTerms`]), which every
//! controller hands out and the metrics read (`docs/networks.md`); the
//! controller computes them in `controller/diagnostics.rs`.

use crate::linalg::Vec2;

/// The networks' terms at one evaluation, for the activity diagnostics of
/// `docs/networks.md`. NaN where the controller has no such network, or
/// where they were not asked for
/// ([`Controller::set_diagnostics`](crate::control::controller::Controller::set_diagnostics)).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct NetworkTerms {
    /// W^T S(x_hat) of (26), and x_hat2' of (23), the quantity it enters.
    pub observer_term: Vec2,
    pub observer_rate: Vec2,
    /// max_i S_i(x_hat).
    pub observer_peak: f64,
    /// The command of (55) with W3^T S(X) taken out of gamma (53).
    pub u_without_controller_net: Vec2,
    /// max_i S_i(X).
    pub controller_peak: f64,
}

impl NetworkTerms {
    /// Not computed for this evaluation.
    pub fn unmeasured() -> Self {
        let nan2 = Vec2::repeat(f64::NAN);
        Self {
            observer_term: nan2,
            observer_rate: nan2,
            observer_peak: f64::NAN,
            u_without_controller_net: nan2,
            controller_peak: f64::NAN,
        }
    }
}
