//! When the live view goes out. A revolution is flown in a few milliseconds and its
//! live view (`messages::live_view`) used to leave in one burst; here its steps wait
//! in a queue, each with the wall time it falls due:
//! - as fast as possible (no `run.realtime`): due at once, published while rotor_sim
//!   waits for the next FlapCommand, so the view costs the lockstep nothing;
//! - with `run.realtime`: step j of a revolution of period T is due T psi_j / (2 pi)
//!   after the revolution was published, so a subscriber sees the rotor turn at its
//!   own speed, and `/clock` advances one live-view step at a time.
//!
//! What is left of a revolution goes out before the next one's, so every stamp rises.

use std::collections::VecDeque;
use std::time::{Duration, Instant};

/// Live-view items, in order, each with the wall time it falls due.
#[derive(Debug)]
pub struct LiveQueue<T> {
    items: VecDeque<(Instant, T)>,
}

impl<T> Default for LiveQueue<T> {
    fn default() -> Self {
        LiveQueue {
            items: VecDeque::new(),
        }
    }
}

impl<T> LiveQueue<T> {
    /// An empty queue.
    pub fn new() -> Self {
        Self::default()
    }

    /// Queue a revolution's items, each with the fraction of the revolution (psi / 2 pi,
    /// in [0, 1]) at which it falls: due at `start` + fraction `period` with a period
    /// (real time), at `start` without.
    pub fn push_revolution(
        &mut self,
        start: Instant,
        period: Option<Duration>,
        items: impl IntoIterator<Item = (T, f64)>,
    ) {
        for (item, fraction) in items {
            let due = match period {
                Some(p) => start + p.mul_f64(fraction.clamp(0.0, 1.0)),
                None => start,
            };
            self.items.push_back((due, item));
        }
    }

    /// The first item, if it is due by `now`.
    pub fn pop_due(&mut self, now: Instant) -> Option<T> {
        match self.items.front() {
            Some((due, _)) if *due <= now => self.items.pop_front().map(|(_, t)| t),
            _ => None,
        }
    }

    /// When the first item falls due.
    pub fn next_due(&self) -> Option<Instant> {
        self.items.front().map(|(d, _)| *d)
    }

    /// Every item left, in order, due or not.
    pub fn drain(&mut self) -> impl Iterator<Item = T> + '_ {
        self.items.drain(..).map(|(_, t)| t)
    }

    /// Items waiting.
    pub fn len(&self) -> usize {
        self.items.len()
    }

    /// Nothing waiting.
    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Without real time every item is due at once, in order.
    #[test]
    fn as_fast_as_possible_all_due_at_once() {
        let t0 = Instant::now();
        let mut q = LiveQueue::new();
        q.push_revolution(t0, None, [(1, 0.0), (2, 0.5), (3, 1.0)]);
        assert_eq!(q.next_due(), Some(t0));
        let got: Vec<i32> = std::iter::from_fn(|| q.pop_due(t0)).collect();
        assert_eq!(got, [1, 2, 3]);
        assert!(q.is_empty());
    }

    /// In real time each step falls due at its azimuth's share of the period; nothing
    /// leaves early, and what is left drains in order.
    #[test]
    fn real_time_steps_at_their_azimuth() {
        let t0 = Instant::now();
        let period = Duration::from_millis(100);
        let mut q = LiveQueue::new();
        q.push_revolution(t0, Some(period), (0..4).map(|j| (j, j as f64 / 4.0)));
        assert_eq!(q.pop_due(t0), Some(0));
        assert_eq!(q.pop_due(t0), None, "step 1 is due 25 ms later");
        assert_eq!(q.next_due(), Some(t0 + Duration::from_millis(25)));
        assert_eq!(q.pop_due(t0 + Duration::from_millis(25)), Some(1));
        assert_eq!(q.pop_due(t0 + Duration::from_millis(49)), None);
        assert_eq!(q.len(), 2);
        assert_eq!(q.drain().collect::<Vec<_>>(), [2, 3]);
    }
}
