//! The FIFO of a valve's lagged force changes, stored inline.
//!
//! The integrator clones the mode, and with it both valves, at every event (the event record
//! shows the mode before and after), so the queue must be cheap to copy: the first
//! [`INLINE`] changes live in a fixed ring inside the valve, and only a longer queue spills
//! the newer ones to the heap. A noisy sampled controller can toggle a valve at every sample,
//! `lag / sample_period` times within one lag (30 at 0.3 s and 100 Hz), so the spill is kept,
//! but a valve that switches a few times per lag never allocates.

use std::collections::VecDeque;

/// Changes held inline before the queue spills to the heap. At 16 bytes a change, both
/// valves' rings take 512 bytes of the mode.
pub(super) const INLINE: usize = 16;

/// A lagged change of the delivered force.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Pending {
    /// When it takes effect (s).
    pub time: f64,
    /// Whether the thruster fires from then on.
    pub on: bool,
}

/// The queue: the oldest changes in the ring `ring[(head + k) % INLINE]`, `k < len`, then
/// the newer ones in `spill` (non-empty only while the ring is full).
#[derive(Debug)]
pub(super) struct PendingQueue {
    ring: [Pending; INLINE],
    head: usize,
    len: usize,
    spill: VecDeque<Pending>,
}

impl Clone for PendingQueue {
    fn clone(&self) -> Self {
        Self {
            ring: self.ring,
            head: self.head,
            len: self.len,
            spill: self.spill.clone(),
        }
    }

    /// Copies into the existing spill storage (no allocation unless it must grow).
    fn clone_from(&mut self, source: &Self) {
        self.ring = source.ring;
        self.head = source.head;
        self.len = source.len;
        self.spill.clone_from(&source.spill);
    }
}

impl Default for PendingQueue {
    fn default() -> Self {
        Self {
            ring: [Pending {
                time: 0.0,
                on: false,
            }; INLINE],
            head: 0,
            len: 0,
            spill: VecDeque::new(),
        }
    }
}

/// Two queues are equal when they hold the same changes in the same order (wherever they
/// are stored).
impl PartialEq for PendingQueue {
    fn eq(&self, other: &Self) -> bool {
        self.len() == other.len() && self.iter().eq(other.iter())
    }
}

impl PendingQueue {
    /// Number of changes waiting.
    pub fn len(&self) -> usize {
        self.len + self.spill.len()
    }

    fn iter(&self) -> impl Iterator<Item = &Pending> + '_ {
        (0..self.len)
            .map(|k| &self.ring[(self.head + k) % INLINE])
            .chain(self.spill.iter())
    }

    /// Their times (s), oldest first.
    pub fn times(&self) -> impl Iterator<Item = f64> + '_ {
        self.iter().map(|p| p.time)
    }

    /// Appends `p` as the newest change.
    pub fn push(&mut self, p: Pending) {
        if self.len < INLINE && self.spill.is_empty() {
            self.ring[(self.head + self.len) % INLINE] = p;
            self.len += 1;
        } else {
            self.spill.push_back(p);
        }
    }

    fn back(&self) -> Option<&Pending> {
        self.spill.back().or_else(|| {
            self.len
                .checked_sub(1)
                .map(|k| &self.ring[(self.head + k) % INLINE])
        })
    }

    /// Drops the newest change if it takes effect at `time` (s); whether it did.
    pub fn pop_back_if_at(&mut self, time: f64) -> bool {
        if !self.back().is_some_and(|p| p.time == time) {
            return false;
        }
        if self.spill.pop_back().is_none() {
            self.len -= 1;
        }
        true
    }

    /// Takes the oldest change if it is due at `t` (s): its time is at or before `t`.
    pub fn pop_front_due(&mut self, t: f64) -> Option<Pending> {
        if self.len == 0 || self.ring[self.head].time > t {
            return None;
        }
        let p = self.ring[self.head];
        self.head = (self.head + 1) % INLINE;
        self.len -= 1;
        // Keep the ring holding the oldest changes.
        if let Some(q) = self.spill.pop_front() {
            self.ring[(self.head + self.len) % INLINE] = q;
            self.len += 1;
        }
        Some(p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Random pushes, cancellations and due pops, past the inline capacity and back, against
    /// a plain `VecDeque` doing the same.
    #[test]
    fn matches_a_plain_fifo_across_the_spill() {
        let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        let (mut q, mut r) = (PendingQueue::default(), VecDeque::<Pending>::new());
        let mut clock = 0.0;
        let mut longest = 0;
        for step in 0..20_000u32 {
            // Phases that fill the queue well past the ring, then drain it.
            let filling = (step / 500) % 2 == 0;
            match next() % 8 {
                0..=3 if filling || next() % 3 == 0 => {
                    clock += 0.01;
                    let p = Pending {
                        time: clock,
                        on: next() % 2 == 0,
                    };
                    q.push(p);
                    r.push_back(p);
                }
                4 => {
                    let time = if next() % 2 == 0 {
                        r.back().map_or(0.0, |p| p.time)
                    } else {
                        -1.0
                    };
                    let want = r.back().is_some_and(|p| p.time == time);
                    if want {
                        r.pop_back();
                    }
                    assert_eq!(q.pop_back_if_at(time), want);
                }
                _ => {
                    let t = r.front().map_or(0.0, |p| p.time)
                        + if next() % 4 == 0 { -1e-3 } else { 0.0 };
                    let want = if r.front().is_some_and(|p| p.time <= t) {
                        r.pop_front()
                    } else {
                        None
                    };
                    assert_eq!(q.pop_front_due(t), want);
                }
            }
            longest = longest.max(r.len());
            assert_eq!(q.len(), r.len());
            assert!(q.times().eq(r.iter().map(|p| p.time)));
            let c = q.clone();
            assert_eq!(c, q);
            let mut d = PendingQueue::default();
            for k in 0..(step % 40) {
                d.push(Pending {
                    time: -f64::from(k),
                    on: true,
                });
            }
            d.clone_from(&q);
            assert_eq!(d, q);
        }
        assert!(longest > 3 * INLINE, "the test never spilled: {longest}");
    }

    #[test]
    fn equality_ignores_where_changes_are_stored() {
        let mut a = PendingQueue::default();
        let mut b = PendingQueue::default();
        for k in 0..INLINE + 3 {
            a.push(Pending {
                time: k as f64,
                on: k % 2 == 0,
            });
        }
        for _ in 0..3 {
            a.pop_front_due(f64::INFINITY);
        }
        // `a` has its ring rotated by 3 (the spilled changes moved in); `b` holds the same
        // changes from the start of its ring.
        for k in 3..INLINE + 3 {
            b.push(Pending {
                time: k as f64,
                on: k % 2 == 0,
            });
        }
        assert_eq!(a, b);
        b.pop_back_if_at((INLINE + 2) as f64);
        assert_ne!(a, b);
    }
}
