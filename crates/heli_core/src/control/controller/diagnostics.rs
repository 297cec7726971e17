//! The networks' terms of one evaluation, for the activity diagnostics of
//! `docs/networks.md`: computed only when asked ([`Controller::set_diagnostics`]).

use nalgebra::SVector;

use super::{Controller, ObserverTerms, VirtualControl};
use crate::control::state::ControllerState;
use crate::linalg::Vec2;

/// The networks' terms at one evaluation, for the activity diagnostics of
/// `docs/networks.md`. NaN where the controller has no such network, or
/// where they were not asked for ([`Controller::set_diagnostics`]).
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

impl<const N: usize> Controller<N> {
    /// The networks' terms of this evaluation (`docs/networks.md`).
    pub(super) fn network_terms(
        &self,
        c: &ControllerState<N>,
        ot: &ObserverTerms,
        vc: &VirtualControl,
        observer_rate: Vec2,
        gamma: &Vec2,
        net: &Vec2,
    ) -> NetworkTerms {
        let peak = |s: &SVector<f64, N>| crate::integrate::kernels::largest(s.as_slice());
        let has_net = !net[0].is_nan();
        NetworkTerms {
            observer_term: ot.delta_a_hat,
            observer_rate,
            observer_peak: peak(&self.s_obs),
            u_without_controller_net: if has_net {
                self.ctrl.control(&ot.model.b_inv, &vc.z2, &(gamma - net), c.zeta_hat)
            } else {
                Vec2::repeat(f64::NAN)
            },
            controller_peak: if has_net { peak(&self.s_ctrl) } else { f64::NAN },
        }
    }
}
