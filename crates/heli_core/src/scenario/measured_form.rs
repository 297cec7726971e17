//! The measured-signal form of a scenario (`docs/measured-signals.md` §5): every
//! signal no sensor gives replaced by a measured or estimated one, and the
//! fault law (33) by the regressor estimator. The one definition of the form:
//! `heli.measured` (Python), the benches and the tests call it.

use crate::control::control_law::{NetworkInput, VelocityError, YfRate, Z1Source};
use crate::control::estimator::FaultLaw;
use crate::control::observer::{DeadZoneSignal, ObserverVelocityError, PositionError};
use crate::error::ConfigError;
use crate::scenario::config::Scenario;

/// Default observer bandwidth (rad/s) of the measured form: the paper's
/// P11 = 500, P21 = 1 put a pole at -0.002 rad/s, so that x_hat2 is in effect
/// an open-loop integration of the model once e3, e4 are gone (§2.4).
pub const OMEGA_O: f64 = 30.0;

impl Scenario {
    /// This scenario in measured form. `[model_dead_zone]` is set to the
    /// plant's dead zone (its nominal parameters are taken as known, like
    /// Kpp..Kyy). `omega_o` sets the observer gains to `P1 = 2 omega_o`,
    /// `P2 = omega_o^2`; `None` keeps the scenario's. The result is a new
    /// scenario and is validated as one: the regressor law brings rules of its
    /// own (1/h0 within its interval, its filters against the step), and the
    /// gains from `omega_o` must be finite.
    pub fn measured_form(&self, omega_o: Option<f64>) -> Result<Scenario, ConfigError> {
        let mut sc = self.clone();
        sc.estimator.law = FaultLaw::Regressor;
        sc.observer.e_pos = PositionError::Innovation;
        sc.observer.e_vel = ObserverVelocityError::Innovation;
        sc.observer.dead_zone_signal = DeadZoneSignal::Nominal;
        sc.model_dead_zone = sc.dead_zone;
        sc.controller.z1 = Z1Source::HhatYf;
        sc.controller.e5 = VelocityError::Zero;
        sc.controller.network_input = NetworkInput::Estimate;
        // h_hat' y_f is known; h_hat y_f' from x_hat2: the injection P1 nu of
        // the "observer" estimate doubles the fault's command peak (docs/measured-signals.md)
        sc.controller.yf_dot = YfRate::XHat2;
        if let Some(w) = omega_o {
            if !(w > 0.0 && w.is_finite()) {
                return Err(ConfigError::new("omega_o", w, "must be > 0"));
            }
            let o = &mut sc.observer;
            (o.p11, o.p12, o.p21, o.p22) = (2.0 * w, 2.0 * w, w * w, w * w);
        }
        sc.validate()?;
        Ok(sc)
    }
}
