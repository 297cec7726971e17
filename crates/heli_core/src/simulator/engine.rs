//! The engine that steps a run: chosen by `[simulation]`'s mode and
//! integrator (continuous RK4, adaptive dp5, or the sampled controller with
//! the plant in RK4 sub-steps), and built at the run's start.

use crate::control::controller::Controller;
use crate::error::ConfigError;
use crate::integrate::dp5::Tolerance;
use crate::integrate::ode::Rk4;
use crate::linalg::Vec4;
use crate::model::plant::PlantState;
use crate::scenario::config::Scenario;
use crate::scenario::simulation::{Integrator, Mode};
use crate::simulator::adaptive::Adaptive;
use crate::simulator::closed_loop::{ClosedLoopState, World};
use crate::simulator::continuous::Continuous;
use crate::simulator::sampled::SampledController;

/// How a run is stepped (see the module docs).
pub(super) enum Engine<const N: usize> {
    Continuous(Box<Continuous<N>>),
    Adaptive(Box<Adaptive<N>>),
    Sampled { controller: SampledController<N>, p: PlantState, rk: Rk4<PlantState>, substeps: u64 },
}

impl<const N: usize> Engine<N> {
    /// The engine of a valid scenario, its states at t = 0 from x0 and the
    /// measurement `world` gives there.
    pub(super) fn build(sc: &Scenario, world: &World, x0: Vec4) -> Result<Self, ConfigError> {
        Ok(match sc.simulation.mode {
            Mode::Continuous => {
                let controller = Controller::<N>::new(sc.controller_setup())?;
                let y0 = world.inputs(sc.fault.active(0.0), &x0, &Vec4::zeros()).y_f;
                let c = controller.initial_state(0.0, &y0, &x0);
                let state = ClosedLoopState { x: x0, c, r: Vec4::zeros() };
                // Sensor noise redrawn every step makes the input jump at
                // every step: the corners are then not located.
                let quiet = sc.sensor.noise.iter().all(|&n| n == 0.0);
                let sim = &sc.simulation;
                match sim.integrator {
                    Integrator::Rk4 => {
                        let locate = sim.corner_events && quiet;
                        Engine::Continuous(Box::new(Continuous::new(controller, state, locate)))
                    }
                    Integrator::Dp5 => {
                        let tol = Tolerance { rtol: sim.rtol, atol: sim.atol };
                        Engine::Adaptive(Box::new(Adaptive::new(controller, state, sim.dt, tol, sim.max_steps)))
                    }
                }
            }
            Mode::Sampled => Engine::Sampled {
                controller: SampledController::build(sc)?,
                p: PlantState::at_rest(x0),
                rk: Rk4::new(&PlantState::at_rest(x0)),
                substeps: sc.simulation.substeps(),
            },
        })
    }
}
