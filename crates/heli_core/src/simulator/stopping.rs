//! How a run stops short of its end: asked to (a Ctrl-C, polled every
//! [`CHECK_EVERY`] steps), past its last sample, or diverged. A leaf that the
//! engines (adaptive.rs), the run (run.rs) and the rollouts (rollout.rs) all
//! share, so that none of them imports another for these.

use crate::simulator::divergence::Divergence;

/// Steps between two questions of a checked run to its caller (about 30 ms of
/// a 256-node run on one core): short enough for Ctrl-C to feel immediate.
pub const CHECK_EVERY: u64 = 4096;

/// A checked run was asked to stop before its end.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Cancelled;

/// A run asked for a sample after the one at t_end was handed out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Ended;

/// Why [`Adaptive::advance`](crate::simulator::adaptive::Adaptive) stopped short of its target.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Halt {
    /// A bound was broken (the run has diverged).
    Diverged(Divergence),
    /// The caller asked to stop (a Ctrl-C), at a multiple of `CHECK_EVERY` attempts.
    Cancelled,
}

impl From<Divergence> for Halt {
    fn from(d: Divergence) -> Self {
        Halt::Diverged(d)
    }
}
