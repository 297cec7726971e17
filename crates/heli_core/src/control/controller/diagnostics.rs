//! The networks' terms of one evaluation, for the activity diagnostics of
//! `docs/networks.md`: computed only when asked ([`Controller::set_diagnostics`]).

use nalgebra::SVector;

use super::{Controller, ObserverTerms, VirtualControl};
use crate::control::network_terms::NetworkTerms;
use crate::control::state::ControllerState;
use crate::linalg::Vec2;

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
