//! A trajectory sampled once at a control rate, for many runs that share it (the seeds of a
//! sweep): every step's sample of the [`IncrementalReference`], in bounded memory.

use alloc::vec::Vec;

use super::{IncrementalReference, TrajectoryRef};
use crate::reference::ControlSample;
use crate::scalar::Real;

/// One step of a [`SampledReference`]: the control sample and (sin, cos) of its heading.
pub type TableEntry<S> = (ControlSample<S>, (S, S));

/// The largest table [`SampledReference::new`] builds, bytes (per trajectory): beyond it the runs
/// step their own [`IncrementalReference`].
pub const MAX_TABLE_BYTES: usize = 64 << 20;

/// The samples of an [`IncrementalReference`] at steps 0 .. n of a period, precomputed: step k
/// of the table is [`IncrementalReference::control_sample`]`(k)` bit for bit, so a run that
/// reads the table and one that steps its own reference compute the same numbers. It owns its
/// samples (no borrow of the trajectory), so it can sit beside the plan it was made from.
#[derive(Clone, Debug)]
pub struct SampledReference<S> {
    dt: S,
    duration: S,
    samples: Vec<TableEntry<S>>,
}

impl<S: Real> SampledReference<S> {
    /// The bytes a table of `steps` steps takes.
    pub const fn bytes_for(steps: u64) -> Option<usize> {
        let entry = core::mem::size_of::<TableEntry<S>>() as u64;
        match steps.checked_mul(entry) {
            Some(b) if b <= usize::MAX as u64 => Some(b as usize),
            _ => None,
        }
    }

    /// `traj` sampled at steps 0 .. `steps` of period `dt` (s); `None` when that would take
    /// more than `max_bytes` (at most [`MAX_TABLE_BYTES`]) or the allocation fails.
    pub fn new(traj: TrajectoryRef<'_, S>, dt: S, steps: u64, max_bytes: usize) -> Option<Self> {
        let bytes = Self::bytes_for(steps)?;
        if bytes > max_bytes.min(MAX_TABLE_BYTES) {
            return None;
        }
        let n = usize::try_from(steps).ok()?;
        let mut samples = Vec::new();
        samples.try_reserve_exact(n).ok()?;
        let mut inc = IncrementalReference::new(traj, dt);
        samples.extend((0..steps).map(|k| inc.control_sample(k)));
        Some(SampledReference {
            dt,
            duration: traj.duration(),
            samples,
        })
    }

    /// The period, s.
    pub fn period(&self) -> S {
        self.dt
    }

    /// Steps held.
    pub fn len(&self) -> usize {
        self.samples.len()
    }

    /// Whether no step is held.
    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }

    /// Step `k`'s sample and heading (sin, cos); `None` past the table.
    #[inline]
    pub fn get(&self, k: u64) -> Option<&TableEntry<S>> {
        usize::try_from(k).ok().and_then(|k| self.samples.get(k))
    }

    /// Whether this table serves runs of `traj` at period `dt`: the same period and duration,
    /// bit for bit, and the same samples at its first, middle and last steps (a step is a
    /// function of the trajectory, the period and its index alone).
    pub fn serves(&self, traj: &TrajectoryRef<'_, S>, dt: S) -> bool {
        let same = |a: S, b: S| a.to_f64().to_bits() == b.to_f64().to_bits();
        if !same(self.dt, dt) || !same(self.duration, traj.duration()) {
            return false;
        }
        let n = self.samples.len();
        let mut inc = IncrementalReference::new(*traj, dt);
        [0, n / 2, n.saturating_sub(1)]
            .into_iter()
            .filter(|&k| k < n)
            .all(|k| Some(&inc.control_sample(k as u64)) == self.samples.get(k))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::example::SOLEA_NUNES_2006;
    use crate::planner::{plan, PlannerConfig};

    #[test]
    fn the_table_is_the_incremental_reference_bit_for_bit_within_its_bound() {
        let traj = plan(&SOLEA_NUNES_2006, &PlannerConfig::default()).unwrap();
        let view = traj.view();
        let table = SampledReference::new(view, 1e-3, 30_000, MAX_TABLE_BYTES).unwrap();
        let mut inc = view.incremental(1e-3);
        for k in 0..30_000 {
            assert_eq!(table.get(k), Some(&inc.control_sample(k)));
        }
        assert_eq!((table.len(), table.get(30_000)), (30_000, None));
        assert!(table.serves(&view, 1e-3) && !table.serves(&view, 2e-3));
        // The wheelbase (the steering angle, which the table leaves out) does not matter;
        // another trajectory does.
        let wider = traj.clone().with_wheelbase(3.0);
        assert!(table.serves(&wider.view(), 1e-3));
        let short = plan(&SOLEA_NUNES_2006[..6], &PlannerConfig::default()).unwrap();
        assert!(!table.serves(&short.view(), 1e-3));
        // 112 bytes a step: 64 MiB hold 599 186 steps, and no more.
        assert_eq!(core::mem::size_of::<TableEntry<f64>>(), 112);
        assert!(SampledReference::new(view, 1e-3, 599_186, MAX_TABLE_BYTES).is_some());
        assert!(SampledReference::new(view, 1e-3, 599_187, usize::MAX).is_none());
        assert!(SampledReference::new(view, 1e-3, u64::MAX, usize::MAX).is_none());
    }
}
