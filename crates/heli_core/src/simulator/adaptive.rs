//! The continuous mode's adaptive engine: the Dormand–Prince 5(4) pair
//! ([`crate::integrate::dp5`]) over the whole closed loop with error control, every
//! step on one side of each event (`docs/model.md`, "Integration events"):
//! a step ends exactly on Tf (the next one is faulty in all its stages) and
//! on t_end. The corners of the saturation and the dead zone are left to the
//! error control (a step across one is rejected until it is short enough);
//! the fixed-step engine locates them instead. Records come from the dense
//! output, not from stepping onto each one.

use crate::control::controller::{ControlOutput, Controller};
use crate::integrate::dp5::{next_step, retry_step, Dp5, Tolerance};
use crate::linalg::Vec2;
use crate::model::actuator::TraceMode;
use crate::simulator::closed_loop::{
    closed_loop_rhs, ClosedLoopState, Evaluation, StepStats, World, CLOSED_LOOP_PARTS,
};
use crate::simulator::divergence::{Divergence, DivergenceReason};
use crate::simulator::metrics::raise_peaks;
use crate::simulator::stopping::{Halt, CHECK_EVERY};

type State<const N: usize> = ClosedLoopState<N>;

/// [|u1|, |u2|, |u_applied1|, |u_applied2|].
#[inline]
fn abs4(u: &Vec2, u_applied: &Vec2) -> [f64; 4] {
    [u[0].abs(), u[1].abs(), u_applied[0].abs(), u_applied[1].abs()]
}

/// Interior instants of an accepted step at which the dense output is
/// searched for a peak of |u| (`Adaptive::peaks_between_stages`).
const PEAK_SAMPLES: usize = 8;

/// The smallest step, relative to max(1, t), before a run counts as diverged.
const MIN_STEP: f64 = 1e-13;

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
    /// [|u1|, |u2|, |u_applied1|, |u_applied2|] at the current step start.
    start_abs: [f64; 4],
    pub stats: StepStats,
    /// The most step attempts, accepted and rejected, of the whole run
    /// (`simulation.max_steps`).
    max_attempts: u64,
}

impl<const N: usize> Adaptive<N> {
    pub fn new(controller: Controller<N>, state: State<N>, h0: f64, tol: Tolerance, max_attempts: u64) -> Self {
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
            start_abs: [0.0; 4],
            stats: StepStats::default(),
            max_attempts,
        }
    }

    /// The closed loop's outputs at (t, `at`): its derivative, written to
    /// `rate`, is scratch, so the controller forms no weight rates.
    fn outputs_at(&mut self, world: &World, faulty: bool, t: f64) -> (ControlOutput, Vec2, Vec2) {
        self.controller.set_weight_rates(false);
        let outputs = closed_loop_rhs(world, &mut self.controller, TraceMode::Off, faulty, t, &self.at, &mut self.rate);
        self.controller.set_weight_rates(true);
        outputs
    }

    /// The evaluation at the current record instant (the state in `at`).
    pub(crate) fn evaluate(&mut self, world: &World, faulty: bool, diagnostics: bool) -> Evaluation {
        self.controller.set_diagnostics(diagnostics);
        let (out, u_applied, y_f) = self.outputs_at(world, faulty, self.at_t);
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
            self.start_abs = abs4(&out.u, &u_applied);
        }
        self.fsal = false;
        self.first_faulty = faulty;
    }

    /// Integrate until the record instant `t_target` is covered, each step
    /// on one side of Tf (`t > Tf` faulty) and ending by `t_stop` (t_end);
    /// `stop_at_target`: end a step on t_target (a sensor noise redrawn
    /// there). Then put the state at t_target in `at`. Every step attempt
    /// counts toward `simulation.max_steps`, and every `CHECK_EVERY` of
    /// them `cancel` is asked whether to give up.
    pub(crate) fn advance(
        &mut self,
        world: &World,
        t_target: f64,
        tf: f64,
        t_stop: f64,
        stop_at_target: bool,
        cancel: &mut dyn FnMut() -> bool,
    ) -> Result<(), Halt> {
        // A record instant past t_end by rounding is t_end's.
        let t_target = t_target.min(t_stop);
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
            let before = self.t;
            self.step(world, end, faulty, cancel)?;
            if !(self.t > before) {
                // No progress (an interval of zero length): a bound, never a spin.
                return Err(
                    Divergence { reason: DivergenceReason::StepSize, value: self.t - before, bound: 0.0 }.into()
                );
            }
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

    /// The peaks of |u| inside an accepted step with a local maximum that
    /// may raise them: the
    /// command on the dense output at `PEAK_SAMPLES` interior instants, then
    /// at the vertex of the parabola through the largest sample and its
    /// neighbours, per channel and signal. The spike after Tf is narrower
    /// than the stages' spacing at loose tolerances; this finds its top to
    /// the dense output's accuracy. Steps that raise no peak (all but a few
    /// of a run) cost nothing more.
    fn peaks_between_stages(&mut self, world: &World, faulty: bool, t0: f64, h: f64) {
        let mut samples = [[0.0; 4]; PEAK_SAMPLES + 2];
        let at = |me: &mut Self, theta: f64| -> [f64; 4] {
            me.dp.dense(&me.y_old, h, theta, &mut me.at);
            let (out, u_applied, _) = me.outputs_at(world, faulty, t0 + theta * h);
            raise_peaks(&mut me.peaks, &out.u, &u_applied);
            abs4(&out.u, &u_applied)
        };
        let theta = |i: usize| i as f64 / (PEAK_SAMPLES + 1) as f64;
        for (i, sample) in samples.iter_mut().enumerate().skip(1).take(PEAK_SAMPLES) {
            *sample = at(self, theta(i));
        }
        for q in 0..4 {
            let best = (1..=PEAK_SAMPLES).max_by(|&a, &b| samples[a][q].total_cmp(&samples[b][q])).unwrap_or(1);
            if best == 1 || best == PEAK_SAMPLES {
                continue; // at an end: the stages there already bound it
            }
            let (l, c, r) = (samples[best - 1][q], samples[best][q], samples[best + 1][q]);
            let curvature = l - 2.0 * c + r;
            if curvature < 0.0 {
                let offset = 0.5 * (l - r) / curvature;
                at(self, theta(best) + offset.clamp(-1.0, 1.0) / (PEAK_SAMPLES + 1) as f64);
            }
        }
    }

    /// The size of the next step toward `end`, and the floor below which a
    /// step counts as no progress; a step that would fall below it (the
    /// solution too rough to follow) is a divergence.
    fn step_size(&self, end: f64) -> Result<(f64, f64), Divergence> {
        let floor = MIN_STEP * self.t.abs().max(1.0);
        let mut h = self.h.min(end - self.t);
        // A last sliver of an interval joins the step before it.
        if end - self.t - h < floor {
            h = end - self.t;
        }
        if !(h >= floor) && h < end - self.t {
            return Err(Divergence { reason: DivergenceReason::StepSize, value: h, bound: floor });
        }
        Ok((h, floor))
    }

    /// Whether the accepted step's stages (|u|, |u_applied| at stages 2-5
    /// inside it, 6-7 at its end) show a peak inside the step: an inner stage
    /// above both ends and at least the peak since the last record instant
    /// (the engine's peaks are taken there; the ends are exact samples already).
    fn peak_inside(&self, stage_abs: &[[f64; 4]; 6]) -> bool {
        let old = [self.peaks[0][0], self.peaks[0][1], self.peaks[1][0], self.peaks[1][1]];
        let end_abs = stage_abs[5];
        (0..4).any(|q| {
            let inner = stage_abs[..4].iter().map(|v| v[q]).fold(0.0, f64::max);
            inner > self.start_abs[q].max(end_abs[q]) && inner >= old[q]
        })
    }

    /// The step budget and the cancellation, before each attempt.
    fn may_attempt(&self, cancel: &mut dyn FnMut() -> bool) -> Result<(), Halt> {
        let attempts = self.stats.accepted + self.stats.rejected;
        if attempts >= self.max_attempts {
            let bound = self.max_attempts as f64;
            return Err(Divergence { reason: DivergenceReason::StepBudget, value: attempts as f64, bound }.into());
        }
        if attempts % CHECK_EVERY == CHECK_EVERY - 1 && cancel() {
            return Err(Halt::Cancelled);
        }
        Ok(())
    }

    /// One accepted step from t toward `end` (not beyond it).
    fn step(&mut self, world: &World, end: f64, faulty: bool, cancel: &mut dyn FnMut() -> bool) -> Result<(), Halt> {
        self.first_stage(world, faulty);
        let mode = TraceMode::Off;
        let mut rejected = false;
        loop {
            self.may_attempt(cancel)?;
            let (h, floor) = self.step_size(end)?;
            let t = self.t;
            let Self { controller, y, dp, .. } = self;
            // The peaks of an accepted step include its stages (the command
            // between step starts; the stages are the pair's own samples).
            let mut peaks = self.peaks;
            // |u|, |u_applied| per stage: stages 2-5 inside the step, 6-7 at its end.
            let (mut stage_abs, mut call) = ([[0.0; 4]; 6], 0);
            let err = dp.attempt(
                |ts, ys, dy| {
                    let (out, u_applied, _) = closed_loop_rhs(world, controller, mode, faulty, ts, ys, dy);
                    raise_peaks(&mut peaks, &out.u, &u_applied);
                    stage_abs[call.min(5)] = abs4(&out.u, &u_applied);
                    call += 1;
                },
                t,
                y,
                h,
                self.tol,
            );
            if err <= 1.0 {
                let inside = self.peak_inside(&stage_abs);
                self.start_abs = stage_abs[5];
                self.peaks = peaks;
                let hits_end = t + h == end || (end - (t + h)).abs() <= floor;
                std::mem::swap(&mut self.y_old, &mut self.y);
                self.dp.take_y_new(&mut self.y);
                self.t_old = t;
                self.t = if hits_end { end } else { t + h };
                if inside {
                    self.peaks_between_stages(world, faulty, t, h);
                }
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
