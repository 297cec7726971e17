//! A run carried on to its end or into a record, asking its caller every
//! [`CHECK_EVERY`] steps whether to give up (a Ctrl-C).

use crate::simulator::record::Record;
use crate::simulator::run::Simulator;
use crate::simulator::stopping::{Cancelled, CHECK_EVERY};

impl<const N: usize> Simulator<N> {
    /// Run to t_end without recording (the metrics still see every step).
    pub fn run_to_end(&mut self) {
        let _ = self.run_to_end_checked(|| false);
    }

    /// [`Self::run_to_end`], asking `stop` every [`CHECK_EVERY`] steps
    /// whether to give up (a Ctrl-C): `Err(Cancelled)` if it said so.
    pub fn run_to_end_checked(&mut self, mut stop: impl FnMut() -> bool) -> Result<(), Cancelled> {
        let left = self.end_index().saturating_sub(self.step_index);
        for k in 0..left {
            if k % CHECK_EVERY == CHECK_EVERY - 1 && stop() {
                return Err(Cancelled);
            }
            if !self.advance_with(&mut stop)? {
                return Ok(());
            }
        }
        self.sample();
        Ok(())
    }

    /// Fill `rec` with samples on the record grid (every `record_dt` from
    /// t = 0), from the first instant not yet handed out, stopping early on
    /// divergence or at t_end; returns the number of rows written. Never
    /// allocates.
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
        let first = self.next_record_index();
        let mut steps = 0u64;
        for i in 0..rec.len() {
            let target = first + i as u64 * per_record;
            while self.step_index < target {
                steps += 1;
                if steps % CHECK_EVERY == 0 && stop() {
                    return Err(Cancelled);
                }
                if !self.advance_with(&mut stop)? {
                    return Ok(i);
                }
            }
            match self.sample() {
                Some(s) => {
                    rec.write(i, &s);
                    self.handed_out = Some(self.step_index);
                }
                None => return Ok(i),
            }
        }
        Ok(rec.len())
    }
}
