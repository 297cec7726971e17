//! The closed loop the engines integrate: the world the controller acts on
//! (plant, actuator, fault, sensor, reference, wind), the joint state of
//! plant, rotors and controller, its derivative, what one evaluation of it
//! reports, and the engines' step counters.

use crate::control::controller::{ControlOutput, Controller, Inputs};
use crate::control::state::ControllerState;
use crate::integrate::dp5::Flat;
use crate::integrate::ode::OdeState;
use crate::linalg::{Vec2, Vec4};
use crate::model::actuator::{Actuator, TraceMode};
use crate::model::plant::PlantParams;
use crate::model::reference::Reference;
use crate::model::signals::{Fault, SensorConfig};

/// The environment the controller acts on.
#[derive(Debug, Clone, Copy)]
pub(crate) struct World {
    pub(crate) plant: PlantParams,
    pub(crate) actuator: Actuator,
    pub(crate) fault: Fault,
    pub(crate) sensor: SensorConfig,
    /// The sensor noise held over the current step.
    pub(crate) noise: Vec2,
    pub(crate) reference: Reference,
    /// The wind torque (N m) held over the current grid interval (`docs/wind.md`).
    pub(crate) wind: Vec2,
    /// What the actuator gave over the last sample interval (O(sat(u)) of
    /// the last sample): what a rotor that is off passes to the plant, so
    /// what its tachometer reads ([`crate::model::rotor::RotorConfig::speed`]).
    pub(crate) held_input: Vec2,
}

impl World {
    /// What the controller is given with the fault on (`faulty`) or off: the
    /// measurement (18), its true rate `lam x2`, the true state and the
    /// rotor speeds at the rotor state r.
    #[inline]
    pub(crate) fn inputs(&self, faulty: bool, x: &Vec4, r: &Vec4) -> Inputs {
        let gain = self.fault.gain_in(faulty);
        let rotor = &self.plant.rotor;
        Inputs {
            y_f: gain.component_mul(&self.sensor.read(x, &self.noise)),
            y_f_rate: gain.component_mul(&Vec2::new(x[2], x[3])),
            truth: *x,
            rotor_speed: rotor.speed(r, &rotor.output(r, &self.held_input)),
        }
    }

    /// The true plant's x' under the actuator output `o` and the held wind, (1)-(4).
    #[inline]
    pub(crate) fn plant_rate(&self, x: &Vec4, o: &Vec2) -> Vec4 {
        self.plant.disturbed_derivative(x, o, &self.wind)
    }
}

/// The closed-loop evaluation at one instant: what a sample reports.
#[derive(Debug, Clone, Copy)]
pub struct Evaluation {
    pub t: f64,
    pub faulty: bool,
    /// Whether the networks' diagnostics were computed.
    pub diagnostics: bool,
    pub out: ControlOutput,
    pub u_applied: Vec2,
    pub y_f: Vec2,
}

/// The closed-loop derivative at (t, s) with the fault on (`faulty`) or off,
/// the actuator calls treated as `mode` says.
#[inline]
pub(crate) fn closed_loop_rhs<const N: usize>(
    world: &World,
    controller: &mut Controller<N>,
    mode: TraceMode,
    faulty: bool,
    t: f64,
    s: &ClosedLoopState<N>,
    ds: &mut ClosedLoopState<N>,
) -> (ControlOutput, Vec2, Vec2) {
    controller.trace().begin(mode);
    let inputs = world.inputs(faulty, &s.x, &s.r);
    let out = controller.evaluate(t, &s.c, &inputs, &mut ds.c);
    let u_applied = controller.plant_input(&out.u);
    // The rotors between O(sat(u)) and (1)-(2) ([plant.rotor]; o itself when off),
    // and the held wind torque.
    let rotor = &world.plant.rotor;
    ds.x = world.plant_rate(&s.x, &rotor.output(&s.r, &u_applied));
    ds.r = rotor.derivative(&s.r, &u_applied);
    (out, u_applied, inputs.y_f)
}

/// Plant and controller together: the state of the continuous-mode RK4.
#[derive(Debug, Clone, PartialEq)]
pub struct ClosedLoopState<const N: usize> {
    pub x: Vec4,
    pub c: ControllerState<N>,
    /// The rotor states of `[plant.rotor]` (`model/rotor.rs`; constant 0 when off).
    pub r: Vec4,
}

impl<const N: usize> OdeState for ClosedLoopState<N> {
    #[inline]
    fn set_axpy(&mut self, base: &Self, h: f64, k: &Self) {
        self.x = base.x + k.x * h;
        self.c.set_axpy(&base.c, h, &k.c);
        self.r = base.r + k.r * h;
    }

    #[inline]
    fn add_scaled(&mut self, h: f64, k: &Self) {
        self.x += k.x * h;
        self.c.add_scaled(h, &k.c);
        self.r += k.r * h;
    }

    #[inline]
    fn add_rk4(&mut self, h: f64, k: [&Self; 4]) {
        let (a, b) = (h / 6.0, h / 3.0);
        self.x += (k[0].x + k[3].x) * a + (k[1].x + k[2].x) * b;
        self.c.add_rk4(h, k.map(|s| &s.c));
        self.r += (k[0].r + k[3].r) * a + (k[1].r + k[2].r) * b;
    }
}

/// Parts of the closed-loop state, for the Dormand–Prince pair.
pub const CLOSED_LOOP_PARTS: usize = 13;

impl<const N: usize> Flat<CLOSED_LOOP_PARTS> for ClosedLoopState<N> {
    fn part(&self, p: usize) -> &[f64] {
        let c = &self.c;
        match p {
            0 => self.x.as_slice(),
            1 => c.x_hat.as_slice(),
            2 => std::slice::from_ref(&c.h_hat),
            3 => c.w_obs.as_slice(),
            4 => std::slice::from_ref(&c.zeta_hat),
            5 => c.w3.as_slice(),
            6 => c.alpha1_f.as_slice(),
            7 => std::slice::from_ref(&c.omega_f),
            8 => c.filt_y.as_slice(),
            9 => c.filt_phi.as_slice(),
            10 => c.integral.as_slice(),
            11 => c.rate_filter.as_slice(),
            12 => self.r.as_slice(),
            _ => unreachable!("a closed-loop state has {CLOSED_LOOP_PARTS} parts"),
        }
    }

    fn part_mut(&mut self, p: usize) -> &mut [f64] {
        let c = &mut self.c;
        match p {
            0 => self.x.as_mut_slice(),
            1 => c.x_hat.as_mut_slice(),
            2 => std::slice::from_mut(&mut c.h_hat),
            3 => c.w_obs.as_mut_slice(),
            4 => std::slice::from_mut(&mut c.zeta_hat),
            5 => c.w3.as_mut_slice(),
            6 => c.alpha1_f.as_mut_slice(),
            7 => std::slice::from_mut(&mut c.omega_f),
            8 => c.filt_y.as_mut_slice(),
            9 => c.filt_phi.as_mut_slice(),
            10 => c.integral.as_mut_slice(),
            11 => c.rate_filter.as_mut_slice(),
            12 => self.r.as_mut_slice(),
            _ => unreachable!("a closed-loop state has {CLOSED_LOOP_PARTS} parts"),
        }
    }
}

/// Counters of a run's integration steps: the adaptive engine's accepted
/// and rejected steps, and the corner crossings the fixed-step one located.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct StepStats {
    pub accepted: u64,
    pub rejected: u64,
    /// Corner crossings located (the fixed-step engine).
    pub crossings: u64,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::rotor::RotorModel;

    /// What every engine gives the controller as the tachometers' reading:
    /// the motor's speeds, the lag's output, and, with the rotors off, what
    /// the plant received over the last sample, each in rad/s.
    #[test]
    fn the_inputs_carry_the_rotor_speeds() {
        let mut world = World {
            plant: PlantParams::aero2_twin(),
            actuator: Actuator { saturation: Default::default(), dead_zone: Default::default() },
            fault: Fault::default(),
            sensor: SensorConfig::default(),
            noise: Vec2::zeros(),
            reference: Reference::default(),
            wind: Vec2::zeros(),
            held_input: Vec2::new(3.0, -2.0),
        };
        let (x, r) = (Vec4::zeros(), Vec4::new(1.0, 2.0, 50.0, -40.0));
        assert_eq!(world.inputs(false, &x, &r).rotor_speed, Vec2::new(50.0, -40.0));
        let wpv = world.plant.rotor.speed_per_volt();
        world.plant.rotor.model = RotorModel::Lag;
        assert_eq!(world.inputs(false, &x, &r).rotor_speed, Vec2::new(1.0, 2.0) * wpv);
        world.plant.rotor.model = RotorModel::Off;
        assert_eq!(world.inputs(false, &x, &r).rotor_speed, Vec2::new(3.0, -2.0) * wpv);
    }
}
