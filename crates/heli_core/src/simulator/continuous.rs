//! The continuous mode's fixed-step engine: one RK4 over the whole closed
//! loop (plant, observer, adaptive laws), each step wholly on one side of
//! every event (`docs/model.md`, "Integration events"):
//! - Tf: the step that starts at Tf is faulty in all its stages, and a Tf
//!   inside a step splits it;
//! - the corners of the saturation and the dead zone (8): the stages of a
//!   step hold the actuator's pieces of its start ([`Trace`]); a step whose
//!   end or an inner stage has left them is cut where the command crossed the
//!   corner (found on the step's Hermite interpolant, reached by an RK4 step
//!   from the step's start) and finished from there on the new pieces.

use crate::control::controller::Controller;
use crate::integrate::events::{crossing, MAX_CROSSINGS_PER_STEP};
use crate::integrate::ode::Rk4;
use crate::linalg::{Vec2, Vec4};
use crate::model::actuator::TraceMode;
use crate::simulator::closed_loop::{closed_loop_rhs, ClosedLoopState, Evaluation, World};
use crate::simulator::metrics::raise_peaks;

/// Width (s) of the final bracket of a located corner crossing.
const CROSSING_TOL: f64 = 1e-12;

/// A margin (V) this far below 0 at a step's start is rounding, not a crossing.
const MARGIN_ROUNDING: f64 = 1e-9;

/// Where the interpolant of a step is probed when one of its inner stages
/// (at the half step and the end) left its pieces but the end did not: the
/// stage's own instant first, then the quarters around it.
const INSIDE_PROBES: [f64; 3] = [0.5, 0.25, 0.75];

/// RK4 over the closed loop with its events.
#[derive(Debug, Clone)]
pub struct Continuous<const N: usize> {
    pub controller: Controller<N>,
    pub state: ClosedLoopState<N>,
    rk: Rk4<ClosedLoopState<N>>,
    /// Locate the actuator's corners (off when the sensor noise, redrawn
    /// every step, makes the input jump at every step anyway).
    locate: bool,
    /// The evaluation at the current instant, its derivative in the first stage.
    ready: Option<Evaluation>,
    /// Interpolated state and its derivative, for the search of a crossing.
    probe: Box<ClosedLoopState<N>>,
    probe_rate: Box<ClosedLoopState<N>>,
    /// Corner crossings located so far.
    pub crossings: u64,
    /// Peaks of |u|, |u_applied| over the evaluations since the last [`Self::take_peaks`].
    peaks: [Vec2; 2],
}

impl<const N: usize> Continuous<N> {
    pub fn new(controller: Controller<N>, state: ClosedLoopState<N>, locate: bool) -> Self {
        let rk = Rk4::new(&state);
        let probe = Box::new(state.clone());
        let probe_rate = Box::new(state.clone());
        Self { controller, state, rk, locate, ready: None, probe, probe_rate, crossings: 0, peaks: [Vec2::zeros(); 2] }
    }

    fn stage_mode(&self) -> TraceMode {
        if self.locate {
            TraceMode::Replay
        } else {
            TraceMode::Off
        }
    }

    /// The evaluation at (t, state now), reused when the last step left it.
    pub(crate) fn evaluate(&mut self, world: &World, t: f64, faulty: bool, diagnostics: bool) -> Evaluation {
        if let Some(e) = self.ready {
            if e.t == t && e.faulty == faulty && (e.diagnostics || !diagnostics) {
                return e;
            }
        }
        let mode = if self.locate { TraceMode::Record } else { TraceMode::Off };
        self.controller.set_diagnostics(diagnostics);
        let (out, u_applied, y_f) =
            closed_loop_rhs(world, &mut self.controller, mode, faulty, t, &self.state, self.rk.k1_mut());
        self.controller.set_diagnostics(false);
        raise_peaks(&mut self.peaks, &out.u, &u_applied);
        let e = Evaluation { t, faulty, diagnostics, out, u_applied, y_f };
        self.ready = Some(e);
        e
    }

    /// Drop the evaluation made for the next step (the plant's input changed:
    /// a new wind interval).
    pub(crate) fn forget_evaluation(&mut self) {
        self.ready = None;
    }

    /// The peaks of |u| and |u_applied| at the step starts since the last call
    /// (the first faulty stage at Tf is not a sample).
    pub fn take_peaks(&mut self) -> [Vec2; 2] {
        std::mem::replace(&mut self.peaks, [Vec2::zeros(); 2])
    }

    pub fn x(&self) -> Vec4 {
        self.state.x
    }

    /// One step from t to t1 (the evaluation at t made), split at Tf.
    /// `diagnostics_at_t1`: the sample at t1 is on the record grid.
    pub(crate) fn advance(&mut self, world: &World, t: f64, t1: f64, tf: f64, diagnostics_at_t1: bool) {
        if t == tf {
            self.ready = None;
            self.segment(world, t, t1, true, diagnostics_at_t1);
        } else if t < tf && tf < t1 {
            self.segment(world, t, tf, false, false);
            self.ready = None;
            self.segment(world, tf, t1, true, diagnostics_at_t1);
        } else {
            self.segment(world, t, t1, t > tf, diagnostics_at_t1);
        }
    }

    /// [t0, t1] on one side of Tf, its first stage ready if `ready` says so;
    /// cut at each corner crossing.
    fn segment(&mut self, world: &World, t0: f64, t1: f64, faulty: bool, diagnostics_at_t1: bool) {
        self.evaluate(world, t0, faulty, false);
        let mode = self.stage_mode();
        let mut t = t0;
        let mut crossings = 0;
        loop {
            let h = t1 - t;
            let stage_margin = self.step_on_pieces(world, t, h, faulty, mode);
            if !self.locate {
                self.ready = None;
                return;
            }
            // The end of the step on the held pieces: the next step's first
            // stage if no command has left them, there or at a stage.
            let Self { controller, state, rk, .. } = self;
            controller.set_diagnostics(diagnostics_at_t1);
            let (out, u_applied, y_f) =
                closed_loop_rhs(world, controller, TraceMode::Replay, faulty, t1, state, rk.spare_mut());
            controller.set_diagnostics(false);
            let g1 = controller.trace().margin();
            let left = if g1 < 0.0 {
                Some((1.0, g1))
            } else if stage_margin < 0.0 {
                self.left_inside(world, t, h, faulty)
            } else {
                None
            };
            let Some((theta1, g1)) = left else {
                let Self { rk, .. } = self;
                rk.adopt_spare();
                let diagnostics = diagnostics_at_t1;
                self.ready = Some(Evaluation { t: t1, faulty, diagnostics, out, u_applied, y_f });
                return;
            };
            let cut = if crossings < MAX_CROSSINGS_PER_STEP {
                self.cut_at_crossing(world, t, h, faulty, theta1, g1)
            } else {
                None
            };
            let Some(tc) = cut else {
                // Not located (calls that cross together, a chattering
                // corner): keep the step, record the pieces afresh at t1.
                self.ready = None;
                return;
            };
            t = tc;
            crossings += 1;
            self.crossings += 1;
        }
    }

    /// One RK4 step of h from t, its stages on the pieces held (`mode`);
    /// returns the least margin over the stages: a command may leave its
    /// piece and come back within the step, unseen at the step's end.
    fn step_on_pieces(&mut self, world: &World, t: f64, h: f64, faulty: bool, mode: TraceMode) -> f64 {
        let Self { controller, state, rk, .. } = self;
        let mut stage_margin = f64::INFINITY;
        rk.step(
            |ts, y, dy| {
                closed_loop_rhs(world, controller, mode, faulty, ts, y, dy);
                stage_margin = stage_margin.min(controller.trace().margin());
            },
            t,
            state,
            h,
            true,
        );
        stage_margin
    }

    /// The step [t, t + h] ended on its pieces but a stage left them: the
    /// first of the interpolant's instants [`INSIDE_PROBES`] off its pieces,
    /// (theta, margin there), or None if the interpolant stays on them (the
    /// stage's excursion is below the interpolant's resolution).
    fn left_inside(&mut self, world: &World, t: f64, h: f64, faulty: bool) -> Option<(f64, f64)> {
        let Self { controller, state, rk, probe, probe_rate, .. } = self;
        INSIDE_PROBES.iter().find_map(|&theta| {
            rk.hermite(state, h, theta, probe);
            closed_loop_rhs(world, controller, TraceMode::Replay, faulty, t + theta * h, probe, probe_rate);
            let g = controller.trace().margin();
            (g < 0.0).then_some((theta, g))
        })
    }

    /// The last step [t, t + h] left its pieces by `theta1` of it (margin
    /// g1 < 0 there): find the first crossing on the step's interpolant, move
    /// the state there, hold the new pieces and evaluate the first stage of
    /// the rest. Returns the crossing instant, or None (the state left at the
    /// step's end) if the step did not begin on its pieces or they do not
    /// settle past it.
    fn cut_at_crossing(&mut self, world: &World, t: f64, h: f64, faulty: bool, theta1: f64, g1: f64) -> Option<f64> {
        let Self { controller, state, rk, probe, probe_rate, .. } = self;
        // The margin at a fraction s of [t, t + theta1 h].
        let mut margin_at = |s: f64| {
            rk.hermite(state, h, s * theta1, probe);
            closed_loop_rhs(world, controller, TraceMode::Replay, faulty, t + s * theta1 * h, probe, probe_rate);
            controller.trace().margin()
        };
        // A step that starts on a corner (after a cut) starts at margin 0, to
        // the rounding of the rebuilt start.
        let g0 = margin_at(0.0);
        if g0 < -MARGIN_ROUNDING {
            return None;
        }
        let theta = theta1 * crossing(&mut margin_at, g0, g1, CROSSING_TOL / (theta1 * h));
        margin_at(theta / theta1);
        let tc = t + theta * h;
        if theta <= 0.0 || theta >= 1.0 {
            return None;
        }
        // The pieces just past the crossing, then the state there by an RK4
        // step of theta h from the step's start on the old pieces (fifth-order
        // local error, where the interpolant has fourth).
        let past = controller.trace().seen();
        rk.hermite(state, h, 0.0, probe);
        state.clone_from(probe);
        rk.step(
            |ts, y, dy| {
                closed_loop_rhs(world, controller, TraceMode::Replay, faulty, ts, y, dy);
            },
            t,
            state,
            theta * h,
            true,
        );
        controller.trace().set_seen(&past);
        self.ready = None;
        // The pieces the calls are on just past the crossing; a call's
        // argument depends on the calls before it, so repeat until they hold.
        for _ in 0..4 {
            controller.trace().adopt_seen();
            closed_loop_rhs(world, controller, TraceMode::Replay, faulty, tc, state, rk.k1_mut());
            if controller.trace().margin() >= 0.0 {
                return Some(tc);
            }
        }
        // Unsettled: go on from the crossing on the pieces recorded there.
        closed_loop_rhs(world, controller, TraceMode::Record, faulty, tc, state, rk.k1_mut());
        Some(tc)
    }
}
