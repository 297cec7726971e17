//! A closed-loop run: the [`Simulator`] built from a scenario, its samples
//! one instant at a time (evaluated once, checked against the bounds and
//! added to the metrics) and its steps, by the engine `[simulation]` chose.

use crate::control::controller::ControlOutput;
use crate::control::state::ControllerState;
use crate::error::ConfigError;
use crate::linalg::{Vec2, Vec4};
use crate::model::actuator::Actuator;
use crate::model::disturbance::Wind;
use crate::model::plant::PlantState;
use crate::model::signals::NoiseSource;
use crate::scenario::config::ScenarioRef;
use crate::scenario::simulation::{Integrator, Mode, SimulationConfig};
use crate::simulator::closed_loop::{StepStats, World};
use crate::simulator::divergence::{self, Divergence, DivergenceReason};
use crate::simulator::engine::Engine;
use crate::simulator::metrics::{Metrics, MetricsAccumulator};
use crate::simulator::record::Sample;
use crate::simulator::stopping::{Cancelled, Ended, Halt};

/// A closed-loop run with N nodes per network.
pub struct Simulator<const N: usize> {
    world: World,
    /// The `[simulation]` section: the run's grid (read by `rollout.rs` too).
    pub(super) sim: SimulationConfig,
    /// Tf, put on the step grid in continuous mode when it falls on a step (to
    /// 1e-9 of a step), so that the step that starts there is the first faulty one.
    tf: f64,
    engine: Engine<N>,
    pub(super) step_index: u64,
    noise: NoiseSource,
    /// The wind's generator, and the steps per interval of its grid.
    wind: Wind,
    wind_every: u64,
    /// The evaluation at the current instant, if already made.
    current: Option<Sample>,
    /// The step index of the last sample handed out (`next_sample`, a rollout's record).
    pub(super) handed_out: Option<u64>,
    metrics: MetricsAccumulator,
}

impl<const N: usize> Simulator<N> {
    /// The run of a scenario for a build of N nodes; a plain `&Scenario` is
    /// validated first, a `&ValidScenario` trusted ([`ScenarioRef`]).
    pub fn new<'a>(sc: impl ScenarioRef<'a>) -> Result<Self, ConfigError> {
        let sc = sc.checked()?;
        let mut noise = NoiseSource::new(sc.sensor.seed);
        let wind = Wind::new(&sc.disturbance);
        let world = World {
            plant: sc.plant,
            actuator: Actuator { saturation: sc.saturation, dead_zone: sc.dead_zone },
            fault: sc.fault,
            sensor: sc.sensor,
            noise: noise.draw(&sc.sensor),
            reference: sc.reference,
            wind: wind.torque(),
            held_input: Vec2::zeros(),
        };
        let x0 = Vec4::from(sc.simulation.x0);
        let engine = Engine::build(sc, &world, x0)?;
        let step = sc.simulation.step();
        // The continuous mode's time event; the sampled controller reads the
        // fault at its sample instants, as the real-time loop does (t > Tf).
        let k = (sc.fault.tf / step).round();
        let rk4 = sc.simulation.integrator == Integrator::Rk4;
        let on_grid = sc.simulation.mode == Mode::Continuous && rk4 && (k * step - sc.fault.tf).abs() <= 1e-9 * step;
        let tf = if on_grid { k * step } else { sc.fault.tf };
        let wind_every = if wind.active() { sc.disturbance.validate_grid(step)? } else { 1 };
        Ok(Self {
            world,
            sim: sc.simulation,
            tf,
            engine,
            step_index: 0,
            noise,
            wind,
            wind_every,
            current: None,
            handed_out: None,
            metrics: MetricsAccumulator::new(sc.fault.tf, sc.fault.lambda_target()),
        })
    }

    /// The current time: `step_index * step`, not accumulated.
    pub fn time(&self) -> f64 {
        self.step_index as f64 * self.sim.step()
    }

    /// Corner crossings of the saturation and dead zone located so far
    /// (continuous mode; `docs/model.md`, "Integration events").
    pub fn corner_crossings(&self) -> u64 {
        match &self.engine {
            Engine::Continuous(e) => e.crossings,
            Engine::Adaptive(e) => e.stats.crossings,
            Engine::Sampled { .. } => 0,
        }
    }

    /// The adaptive integrator's accepted and rejected steps and located
    /// crossings (zeros for the fixed-step engines).
    pub fn step_stats(&self) -> StepStats {
        match &self.engine {
            Engine::Adaptive(e) => e.stats,
            _ => StepStats { crossings: self.corner_crossings(), ..StepStats::default() },
        }
    }

    pub fn diverged(&self) -> bool {
        self.metrics.diverged()
    }

    pub fn metrics(&self) -> Metrics {
        self.metrics.finish()
    }

    /// The step index of t_end.
    pub(super) fn end_index(&self) -> u64 {
        (self.sim.t_end / self.sim.step()).round() as u64
    }

    /// The first record instant not yet handed out, as a step index on the
    /// record grid anchored at t = 0 (whatever steps came before).
    pub(super) fn next_record_index(&self) -> u64 {
        let per = self.sim.steps_per_record();
        let next = self.step_index.div_ceil(per) * per;
        if self.handed_out == Some(next) {
            next + per
        } else {
            next
        }
    }

    /// Records a rollout from now to t_end produces: the instants of the
    /// record grid from now on not yet handed out (0 once t_end's is).
    pub fn records_remaining(&self) -> usize {
        let (next, end, per) = (self.next_record_index(), self.end_index(), self.sim.steps_per_record());
        if next > end {
            0
        } else {
            ((end - next) / per + 1) as usize
        }
    }

    /// The sample now, handed out once, then one step on (never past t_end):
    /// `Ok(None)` once diverged, `Err(Ended)` once t_end's sample was handed out.
    pub fn next_sample(&mut self) -> Result<Option<Sample>, Ended> {
        if self.handed_out == Some(self.step_index) && self.step_index >= self.end_index() {
            return Err(Ended);
        }
        let sample = self.sample();
        if sample.is_some() {
            self.handed_out = Some(self.step_index);
            self.advance();
        }
        Ok(sample)
    }

    /// The plant state now.
    pub fn plant_state(&self) -> Vec4 {
        match &self.engine {
            Engine::Continuous(e) => e.x(),
            Engine::Adaptive(e) => e.at.x,
            Engine::Sampled { p, .. } => p.x,
        }
    }

    /// The rotor states of `[plant.rotor]` now (`crate::model::rotor`; zeros when off).
    pub fn rotor_state(&self) -> Vec4 {
        match &self.engine {
            Engine::Continuous(e) => e.state.r,
            Engine::Adaptive(e) => e.at.r,
            Engine::Sampled { p, .. } => p.r,
        }
    }

    /// The controller state now.
    pub fn controller_state(&self) -> &ControllerState<N> {
        match &self.engine {
            Engine::Continuous(e) => &e.state.c,
            Engine::Adaptive(e) => &e.at.c,
            Engine::Sampled { controller, .. } => controller.state(),
        }
    }

    /// The sample at the current instant (evaluated once, then cached; each
    /// instant enters the metrics once). `None` once the run has diverged.
    pub fn sample(&mut self) -> Option<Sample> {
        if self.diverged() {
            return None;
        }
        if let Some(s) = self.current {
            return Some(s);
        }
        let t = self.time();
        let faulty = self.faulty_at(t);
        // The networks' terms only where the metrics take them (the record grid).
        let record = self.step_index % self.sim.steps_per_record() == 0;
        let (x, out, u_applied, y_f) = self.evaluate(t, faulty, record)?;
        let s = self.sample_of(t, x, out, u_applied, y_f);
        if let Some(why) = self.broken_bound(&s) {
            self.metrics.mark_diverged(t, why);
            return None;
        }
        self.metrics.add_states(t, record, &s.x, &s.x_hat, &s.x_d, s.lambda_hat, &s.u, &s.u_applied);
        if record {
            self.metrics.add_networks(&s.u, &out.networks);
        }
        self.current = Some(s);
        Some(s)
    }

    /// The engine's evaluation at t: the plant state, the controller's
    /// output, the applied voltages and y_f. None, the run marked diverged,
    /// when the sampled controller refuses the sample (a non-finite command).
    fn evaluate(&mut self, t: f64, faulty: bool, record: bool) -> Option<(Vec4, ControlOutput, Vec2, Vec2)> {
        let world = self.world;
        Some(match &mut self.engine {
            Engine::Continuous(e) => {
                let ev = e.evaluate(&world, t, faulty, record);
                (e.x(), ev.out, ev.u_applied, ev.y_f)
            }
            Engine::Adaptive(e) => {
                let ev = e.evaluate(&world, faulty, record);
                (e.at.x, ev.out, ev.u_applied, ev.y_f)
            }
            Engine::Sampled { controller, p, .. } => {
                let x = &p.x;
                let inputs = world.inputs(faulty, x, &p.r);
                let y_f = inputs.y_f;
                controller.set_diagnostics(record);
                let step = controller.step_sensed(t, &y_f, x, &inputs.rotor_speed, None);
                controller.set_diagnostics(false);
                let Ok(out) = step else {
                    let why = Divergence { reason: DivergenceReason::NonFinite, value: f64::NAN, bound: f64::NAN };
                    self.metrics.mark_diverged(t, why);
                    return None;
                };
                (*x, out, world.actuator.apply(&out.u), y_f)
            }
        })
    }

    /// The sample at t of an evaluation, with the controller's estimates now.
    fn sample_of(&self, t: f64, x: Vec4, out: ControlOutput, u_applied: Vec2, y_f: Vec2) -> Sample {
        let c = self.controller_state();
        let lambda_hat = match &self.engine {
            Engine::Continuous(e) => e.controller.lambda_hat(c),
            Engine::Adaptive(e) => e.controller.lambda_hat(c),
            Engine::Sampled { controller, .. } => controller.lambda_hat(),
        };
        Sample {
            t,
            x,
            x_hat: c.x_hat,
            x_d: self.world.reference.eval(t).xd,
            u: out.u,
            u_applied,
            y_f,
            lambda_hat,
            zeta_hat: c.zeta_hat,
            control: out,
        }
    }

    /// The first bound that the sample, or the controller state, breaks.
    fn broken_bound(&self, s: &Sample) -> Option<Divergence> {
        let limit = self.sim.divergence_limit;
        if !(s.lambda_hat.is_finite() && s.zeta_hat.is_finite() && s.u_applied.iter().all(|v| v.is_finite())) {
            // an ok run's trajectories are finite: the estimates too (h_hat = 5e-324 is an inf lambda_hat)
            return Some(Divergence { reason: DivergenceReason::NonFinite, value: s.lambda_hat, bound: limit });
        }
        divergence::check(&self.sim, &s.x, &s.x_d, &s.u).or_else(|| {
            (!self.controller_state().is_sane(limit)).then_some(Divergence {
                reason: DivergenceReason::ControllerState,
                value: f64::NAN,
                bound: limit,
            })
        })
    }

    /// Whether the fault is on at t (on the step grid: the instant Tf itself
    /// is healthy, the step that starts there faulty).
    #[inline]
    fn faulty_at(&self, t: f64) -> bool {
        t > self.tf
    }

    /// Advance one step (dt, or one sample period). Returns false once
    /// diverged, and at t_end: a run never goes past it.
    pub fn advance(&mut self) -> bool {
        self.advance_with(&mut || false).unwrap_or(false)
    }

    /// [`Self::advance`], the adaptive engine asking `cancel` every
    /// [`crate::simulator::CHECK_EVERY`] step attempts whether to give up
    /// (one of its steps may take many attempts): `Err(Cancelled)` if it said so.
    pub fn advance_with(&mut self, cancel: &mut dyn FnMut() -> bool) -> Result<bool, Cancelled> {
        if self.step_index >= self.end_index() {
            return Ok(false);
        }
        let Some(s) = self.sample() else { return Ok(false) };
        let (t, h) = (self.time(), self.sim.dt);
        let world = self.world;
        match &mut self.engine {
            Engine::Continuous(e) => {
                let t1 = (self.step_index + 1) as f64 * self.sim.step();
                let record_at_t1 = (self.step_index + 1) % self.sim.steps_per_record() == 0;
                e.advance(&world, t, t1, self.tf, record_at_t1);
                self.metrics.add_peaks(&e.take_peaks());
            }
            Engine::Adaptive(e) => {
                let t1 = (self.step_index + 1) as f64 * self.sim.step();
                let noisy = world.sensor.noise.iter().any(|&n| n != 0.0);
                // No step crosses the wind's next grid point.
                let stop = if self.wind.active() {
                    let next = (self.step_index / self.wind_every + 1) * self.wind_every;
                    self.sim.t_end.min(next as f64 * self.sim.step())
                } else {
                    self.sim.t_end
                };
                let done = e.advance(&world, t1, self.tf, stop, noisy, cancel);
                self.metrics.add_peaks(&e.take_peaks());
                match done {
                    Ok(()) => {}
                    Err(Halt::Cancelled) => return Err(Cancelled),
                    Err(Halt::Diverged(why)) => {
                        self.metrics.mark_diverged(t, why);
                        return Ok(false);
                    }
                }
            }
            Engine::Sampled { p, rk, substeps, .. } => {
                // Zero-order hold on u over the period; the plant (with its
                // rotors, [plant.rotor]) is autonomous given u.
                for _ in 0..*substeps {
                    rk.step(
                        |_, y: &PlantState, dy: &mut PlantState| {
                            *dy = y.disturbed_derivative(&world.plant, &s.u_applied, &world.wind)
                        },
                        0.0,
                        p,
                        h,
                        false,
                    );
                }
            }
        }
        self.step_index += 1;
        self.world.held_input = s.u_applied;
        self.world.noise = self.noise.draw(&self.world.sensor);
        if self.wind.active() && self.step_index % self.wind_every == 0 {
            self.next_wind();
        }
        self.current = None;
        Ok(true)
    }

    /// The wind's next grid interval: a new held torque, so no stage made
    /// under the last one is reused (`docs/wind.md`).
    fn next_wind(&mut self) {
        self.wind.next();
        self.world.wind = self.wind.torque();
        match &mut self.engine {
            Engine::Continuous(e) => e.forget_evaluation(),
            Engine::Adaptive(e) => e.forget_last_stage(),
            Engine::Sampled { .. } => {}
        }
    }
}
