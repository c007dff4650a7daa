//! Frames into log-time order for the tracker, and back into the report's
//! order for writing.
//!
//! A report lists frames in the order the log's files hold them (their
//! `index`), which is log-time order only where the log was written so.
//! Tracking depends on the order it sees frames in, so it must not depend
//! on how a log's messages lie in its files (or on `--jobs`): [`TimeOrder`]
//! holds frames until no frame still to come can be earlier (the caller
//! says when: the `floor` each frame comes with), tracks them in log-time
//! order (ties by `index`), and gives them back in the order they came.
//!
//! At most [`HELD_MAX`] frames are held: past that the earliest is tracked
//! at once (in a log more out of order than that, tracking is in the
//! nearest order that window allows; where it is, the same every time).

use std::collections::BTreeMap;

/// Frames held at most, waiting to be tracked or written.
pub(crate) const HELD_MAX: usize = 256;

/// Frames (`T`) held between their arrival and their writing; see the
/// module's documentation.
pub(crate) struct TimeOrder<T> {
    /// Arrived, not yet tracked: by (log time, arrival).
    untracked: BTreeMap<(u64, u64), T>,
    /// Tracked, waiting for an earlier arrival to be tracked: by arrival.
    tracked: BTreeMap<u64, T>,
    arrived: u64,
    written: u64,
    held_max: usize,
}

impl<T> Default for TimeOrder<T> {
    fn default() -> Self {
        TimeOrder::with_limit(HELD_MAX)
    }
}

impl<T> TimeOrder<T> {
    /// Holding at most `held_max` frames (at least one).
    pub(crate) fn with_limit(held_max: usize) -> TimeOrder<T> {
        TimeOrder {
            untracked: BTreeMap::new(),
            tracked: BTreeMap::new(),
            arrived: 0,
            written: 0,
            held_max: held_max.max(1),
        }
    }

    /// Frames held now.
    pub(crate) fn held(&self) -> usize {
        self.untracked.len() + self.tracked.len()
    }

    /// Take the next frame (stamped `stamp_ns`), then track (`track`) every
    /// frame stamped before `floor` (no frame after this one is earlier)
    /// in log-time order, and those over the limit; returns the frames now
    /// ready to write, in the order they came.
    pub(crate) fn push<E>(
        &mut self,
        stamp_ns: u64,
        item: T,
        floor: u64,
        track: impl FnMut(&mut T) -> Result<(), E>,
    ) -> Result<Vec<T>, E> {
        self.untracked.insert((stamp_ns, self.arrived), item);
        self.arrived += 1;
        self.release(floor, track)
    }

    /// Every frame still held, tracked in log-time order; in the order they came.
    pub(crate) fn finish<E>(
        &mut self,
        track: impl FnMut(&mut T) -> Result<(), E>,
    ) -> Result<Vec<T>, E> {
        self.release(u64::MAX, track)
    }

    fn release<E>(
        &mut self,
        floor: u64,
        mut track: impl FnMut(&mut T) -> Result<(), E>,
    ) -> Result<Vec<T>, E> {
        let mut ready = Vec::new();
        loop {
            let due = self
                .untracked
                .first_key_value()
                .is_some_and(|(&(t, _), _)| t < floor || floor == u64::MAX);
            if !due && self.held() <= self.held_max {
                break;
            }
            let Some(((_, seq), mut item)) = self.untracked.pop_first() else {
                break;
            };
            track(&mut item)?;
            self.tracked.insert(seq, item);
            while let Some(item) = self.tracked.remove(&self.written) {
                ready.push(item);
                self.written += 1;
            }
        }
        Ok(ready)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Track `stamps` (arriving in this order, each with the earliest stamp
    /// of those after it as its floor) with `limit`: (tracking order,
    /// writing order), as arrival numbers.
    fn run(stamps: &[u64], limit: usize, exact_floor: bool) -> (Vec<usize>, Vec<usize>) {
        let mut order = TimeOrder::with_limit(limit);
        let mut tracked = Vec::new();
        let mut written = Vec::new();
        for (k, &t) in stamps.iter().enumerate() {
            let floor = if exact_floor {
                stamps[k + 1..].iter().copied().min().unwrap_or(u64::MAX)
            } else {
                0
            };
            let out = order
                .push(t, k, floor, |&mut i| {
                    tracked.push(i);
                    Ok::<_, ()>(())
                })
                .unwrap();
            written.extend(out);
            assert!(order.held() <= limit);
        }
        let out = order
            .finish(|&mut i| {
                tracked.push(i);
                Ok::<_, ()>(())
            })
            .unwrap();
        written.extend(out);
        (tracked, written)
    }

    #[test]
    fn frames_are_tracked_by_log_time_and_written_as_they_came() {
        let stamps = [50, 10, 40, 10, 30, 60, 20];
        let (tracked, written) = run(&stamps, 100, true);
        // By stamp, ties by arrival.
        assert_eq!(tracked, vec![1, 3, 6, 4, 2, 0, 5]);
        assert_eq!(written, (0..stamps.len()).collect::<Vec<_>>());
        // Whatever floors are given, the order is the same within the limit.
        assert_eq!(run(&stamps, 100, false), (tracked, written));
    }

    #[test]
    fn in_order_frames_are_tracked_and_written_at_once() {
        let mut order = TimeOrder::default();
        for k in 0..1000u64 {
            let out = order
                .push(k * 10, k, k * 10 + 10, |_| Ok::<_, ()>(()))
                .unwrap();
            assert_eq!(out, vec![k]);
            assert_eq!(order.held(), 0);
        }
    }

    #[test]
    fn past_the_limit_the_earliest_held_is_tracked() {
        // Reversed, floors unknown: nothing is due until the limit.
        let stamps: Vec<u64> = (0..10).rev().collect();
        let (tracked, written) = run(&stamps, 3, false);
        assert_eq!(written, (0..10).collect::<Vec<_>>());
        // Over the limit, the held frames go earliest first until the
        // first to come (the latest stamp) is tracked and all are written.
        assert_eq!(tracked, vec![3, 2, 1, 0, 7, 6, 5, 4, 9, 8]);
    }

    #[test]
    fn a_tracking_error_is_handed_back() {
        let mut order = TimeOrder::default();
        let r = order.push(1, (), 2, |_| Err("no"));
        assert_eq!(r, Err("no"));
    }
}
