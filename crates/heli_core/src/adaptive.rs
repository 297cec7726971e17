//! The continuous mode's adaptive engine: the Dormand–Prince 5(4) pair
//! ([`crate::dp5`]) over the whole closed loop with error control, every
//! step on one side of each event (`docs/model.md`, "Integration events"):
//! a step ends exactly on Tf (the next one is faulty in all its stages) and
//! on t_end. The corners of the saturation and the dead zone are left to the
//! error control (a step across one is rejected until it is short enough);
//! the fixed-step engine locates them instead. Records come from the dense
//! output, not from stepping onto each one.

use crate::actuator::TraceMode;
use crate::continuous::{closed_loop_rhs, Evaluation};
use crate::controller::Controller;
use crate::dp5::{next_step, retry_step, Dp5, Tolerance};
use crate::envelope::{Divergence, DivergenceReason};
use crate::metrics::raise_peaks;
use crate::simulator::World;
use crate::state::{ClosedLoopState, CLOSED_LOOP_PARTS};
use crate::Vec2;

type State<const N: usize> = ClosedLoopState<N>;

/// The smallest step, relative to max(1, t), before a run counts as diverged.
const MIN_STEP: f64 = 1e-13;

/// Counters of the adaptive run.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct StepStats {
    pub accepted: u64,
    pub rejected: u64,
    /// Corner crossings located (the fixed-step engine).
    pub crossings: u64,
}

#[derive(Debug, Clone)]
pub struct Adaptive<const N: usize> {
    pub controller: Controller<N>,
    /// The integrator's point (t, y) and the last accepted step [t_old, t] from y_old.
    t: f64,
    y: Box<State<N>>,
    t_old: f64,
    y_old: Box<State<N>>,
    dp: Dp5<State<N>, CLOSED_LOOP_PARTS>,
    /// The last accepted step's last stage is f(t, y) (FSAL); false at the start.
    fsal: bool,
    /// Whether the first stage at t was evaluated with the fault on.
    first_faulty: bool,
    /// The state at the current record instant, its time, and scratch.
    pub at: Box<State<N>>,
    at_t: f64,
    rate: Box<State<N>>,
    h: f64,
    err_prev: f64,
    tol: Tolerance,
    /// Peaks of |u|, |u_applied| over the step starts since the last [`Self::take_peaks`].
    peaks: [Vec2; 2],
    pub stats: StepStats,
}

impl<const N: usize> Adaptive<N> {
    pub fn new(controller: Controller<N>, state: State<N>, h0: f64, tol: Tolerance) -> Self {
        let b = || Box::new(state.clone());
        Self {
            controller,
            t: 0.0,
            y: b(),
            t_old: 0.0,
            y_old: b(),
            dp: Dp5::new(&state),
            fsal: false,
            first_faulty: false,
            at: b(),
            at_t: 0.0,
            rate: b(),
            h: h0,
            err_prev: 1.0,
            tol,
            peaks: [Vec2::zeros(); 2],
            stats: StepStats::default(),
        }
    }

    /// The evaluation at the current record instant (the state in `at`).
    pub(crate) fn evaluate(&mut self, world: &World, faulty: bool, diagnostics: bool) -> Evaluation {
        self.controller.set_diagnostics(diagnostics);
        let (out, u_applied, y_f) =
            closed_loop_rhs(world, &mut self.controller, TraceMode::Off, faulty, self.at_t, &self.at, &mut self.rate);
        self.controller.set_diagnostics(false);
        Evaluation { t: self.at_t, faulty, diagnostics, out, u_applied, y_f }
    }

    /// The peaks of |u| and |u_applied| at the step starts since the last call.
    pub fn take_peaks(&mut self) -> [Vec2; 2] {
        std::mem::replace(&mut self.peaks, [Vec2::zeros(); 2])
    }

    /// Do not reuse the last stage (it was made under a wind that has changed).
    pub(crate) fn forget_last_stage(&mut self) {
        self.fsal = false;
    }

    /// f(t, y) into the first stage, its pieces recorded, for a step faulty or not.
    fn first_stage(&mut self, world: &World, faulty: bool) {
        if self.fsal {
            self.dp.reuse_last_stage();
        }
        if !self.fsal || self.first_faulty != faulty {
            let Self { controller, y, dp, .. } = self;
            let (out, u_applied, _) =
                closed_loop_rhs(world, controller, TraceMode::Off, faulty, self.t, y, dp.k1_mut());
            raise_peaks(&mut self.peaks, &out.u, &u_applied);
        }
        self.fsal = false;
        self.first_faulty = faulty;
    }

    /// Integrate until the record instant `t_target` is covered, each step
    /// on one side of Tf (`t > Tf` faulty) and ending by `t_stop` (t_end);
    /// `stop_at_target`: end a step on t_target (a sensor noise redrawn
    /// there). Then put the state at t_target in `at`.
    pub(crate) fn advance(
        &mut self,
        world: &World,
        t_target: f64,
        tf: f64,
        t_stop: f64,
        stop_at_target: bool,
    ) -> Result<(), Divergence> {
        while self.t < t_target {
            // The step that starts at Tf is the first faulty one.
            let faulty = self.t >= tf;
            let mut end = t_stop;
            if self.t < tf && tf < end {
                end = tf;
            }
            if stop_at_target {
                end = end.min(t_target);
            }
            self.step(world, end, faulty)?;
        }
        if self.t == t_target {
            self.at.clone_from(&self.y);
        } else {
            let h = self.t - self.t_old;
            self.dp.dense(&self.y_old, h, (t_target - self.t_old) / h, &mut self.at);
        }
        self.at_t = t_target;
        Ok(())
    }

    /// One accepted step from t toward `end` (not beyond it).
    fn step(&mut self, world: &World, end: f64, faulty: bool) -> Result<(), Divergence> {
        self.first_stage(world, faulty);
        let mode = TraceMode::Off;
        let mut rejected = false;
        loop {
            let floor = MIN_STEP * self.t.abs().max(1.0);
            let mut h = self.h.min(end - self.t);
            // A last sliver of an interval joins the step before it.
            if end - self.t - h < floor {
                h = end - self.t;
            }
            if !(h >= floor) && h < end - self.t {
                return Err(Divergence { reason: DivergenceReason::StepSize, value: h, bound: floor });
            }
            let t = self.t;
            let Self { controller, y, dp, .. } = self;
            // The peaks of an accepted step include its stages (the command
            // between step starts; the stages are the pair's own samples).
            let mut peaks = self.peaks;
            let err = dp.attempt(
                |ts, ys, dy| {
                    let (out, u_applied, _) = closed_loop_rhs(world, controller, mode, faulty, ts, ys, dy);
                    raise_peaks(&mut peaks, &out.u, &u_applied);
                },
                t,
                y,
                h,
                self.tol,
            );
            if err <= 1.0 {
                self.peaks = peaks;
                let hits_end = t + h == end || (end - (t + h)).abs() <= floor;
                std::mem::swap(&mut self.y_old, &mut self.y);
                self.dp.take_y_new(&mut self.y);
                self.t_old = t;
                self.t = if hits_end { end } else { t + h };
                self.stats.accepted += 1;
                let proposal = next_step(h, err, self.err_prev, rejected);
                self.err_prev = err;
                // Keep the step control's proposal when the step was cut short
                // by an event, unless it was the one that set the pace.
                self.h = if hits_end { proposal.max(self.h) } else { proposal };
                self.fsal = true;
                return Ok(());
            }
            self.stats.rejected += 1;
            rejected = true;
            self.h = retry_step(h, err);
        }
    }
}
