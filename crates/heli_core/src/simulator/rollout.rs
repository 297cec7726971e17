//! A run carried on to its end or into a record, asking its caller every
//! [`CHECK_EVERY`] steps whether to give up (a Ctrl-C).

use crate::simulator::record::Record;
use crate::simulator::run::Simulator;

impl<const N: usize> Simulator<N> {
    /// Run to t_end without recording (the metrics still see every step).
    pub fn run_to_end(&mut self) {
        let _ = self.run_to_end_checked(|| false);
    }

    /// [`Self::run_to_end`], asking `stop` every [`CHECK_EVERY`] steps
    /// whether to give up (a Ctrl-C): `Err(Cancelled)` if it said so.
    pub fn run_to_end_checked(&mut self, mut stop: impl FnMut() -> bool) -> Result<(), Cancelled> {
        let left = ((self.sim.t_end - self.time()) / self.sim.step()).round().max(0.0) as u64;
        for k in 0..left {
            if k % CHECK_EVERY == CHECK_EVERY - 1 && stop() {
                return Err(Cancelled);
            }
            if !self.advance() {
                return Ok(());
            }
        }
        self.sample();
        Ok(())
    }

    /// Fill `rec` with samples every `record_dt`, starting now, stopping early
    /// on divergence; returns the number of rows written. Never allocates.
    pub fn rollout(&mut self, rec: &mut Record<'_>) -> usize {
        match self.rollout_checked(rec, || false) {
            Ok(n) => n,
            Err(Cancelled) => unreachable!("never asked to stop"),
        }
    }

    /// [`Self::rollout`], asking `stop` every [`CHECK_EVERY`] steps whether to
    /// give up: `Err(Cancelled)` if it said so (the rows written stay written).
    pub fn rollout_checked(
        &mut self,
        rec: &mut Record<'_>,
        mut stop: impl FnMut() -> bool,
    ) -> Result<usize, Cancelled> {
        let per_record = self.sim.steps_per_record();
        let mut steps = 0u64;
        for i in 0..rec.len() {
            if i > 0 {
                for _ in 0..per_record {
                    steps += 1;
                    if steps % CHECK_EVERY == 0 && stop() {
                        return Err(Cancelled);
                    }
                    if !self.advance() {
                        return Ok(i);
                    }
                }
            }
            match self.sample() {
                Some(s) => rec.write(i, &s),
                None => return Ok(i),
            }
        }
        Ok(rec.len())
    }
}

/// Steps between two questions of a checked run to its caller (about 30 ms of
/// a 256-node run on one core): short enough for Ctrl-C to feel immediate.
pub const CHECK_EVERY: u64 = 4096;

/// A checked run was asked to stop before its end.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Cancelled;
