//! The neighbour table: the latest radio message heard from each other agent, kept
//! sorted by sender id so that the sums of Eq. (7) and (10) run in a fixed order (float
//! addition is not associative: order is part of determinism).
//!
//! A neighbour is forgotten when its last message *arrived* more than
//! `radio.neighbour_timeout` ago (docs/DESIGN.md §3). Not for: deciding who is in range; the
//! radio medium does that.

use swarm_model::delivered::Delivered;
use swarm_model::protocol::RadioMsg;
use swarm_model::vecmath::v3;
use swarm_model::Vec3;

/// What the agent remembers of one neighbour.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Neighbour {
    pub id: u32,
    /// Measured position at `sent_at`.
    pub pos: Vec3,
    /// Measured velocity at `sent_at`.
    pub vel: Vec3,
    pub sent_at: f64,
    pub arrived_at: f64,
}

/// Latest message per neighbour, sorted by id.
#[derive(Debug, Clone, Default)]
pub struct NeighbourTable {
    entries: Vec<Neighbour>,
    /// `merge`'s scratch: whether `entries[i]` was set by the copies being merged.
    updated: Vec<bool>,
    /// `merge`'s scratch: (sender << 32 | index) of the valid copies from senders not
    /// held yet.
    keys: Vec<u64>,
    merged: Vec<Neighbour>,
    /// Messages dropped as malformed (non-finite fields, own id).
    pub rejected: u64,
}

/// Whether a copy sent at `new` replaces the one sent at `held`. Against a message held
/// from before, only a later send time does. Among one batch's copies of a sender the
/// latest sent wins, of equal send times the earliest delivered, and -0.0 before +0.0
/// (the order `total_cmp` gives): `held_from_batch` says which of the two rules applies.
fn replaces(new: f64, held: f64, held_from_batch: bool) -> bool {
    new > held || (held_from_batch && new == held && new.total_cmp(&held).is_lt())
}

/// Whether every number of `m` is finite: `0 · x` is ±0 for a finite `x` and NaN for an
/// infinite or NaN one, and a sum of such terms is zero only if every term is.
fn is_finite(m: &RadioMsg) -> bool {
    let [a, b, c] = m.pos;
    let [d, e, f] = m.vel;
    let zero = |x: f64| 0.0 * x;
    zero(m.sent_at) + zero(m.arrived_at) + zero(a) + zero(b) + zero(c) + zero(d) + zero(e) + zero(f)
        == 0.0
}

fn neighbour_of(m: &RadioMsg) -> Neighbour {
    Neighbour {
        id: m.sender,
        pos: v3(m.pos),
        vel: v3(m.vel),
        sent_at: m.sent_at,
        arrived_at: m.arrived_at,
    }
}

impl NeighbourTable {
    pub fn new() -> Self {
        Self::default()
    }

    /// Merges delivered messages: a message replaces the held one only if it was sent
    /// later (with jitter an older message may arrive after a newer one). Messages with
    /// non-finite fields or from `own_id` are dropped and counted.
    ///
    /// A copy from a sender already held updates its entry in place (found by a binary
    /// search); copies from new senders are sorted by sender and merged into the table in
    /// one pass. Either way the result is that of taking, per sender, the copy that
    /// [`replaces`] all others of the batch, then keeping it if it replaces the held one.
    pub fn merge<M: Delivered + ?Sized>(&mut self, own_id: u32, msgs: &M) {
        self.updated.clear();
        self.updated.resize(self.entries.len(), false);
        self.keys.clear();
        for k in 0..msgs.count() {
            let m = msgs.msg(k);
            if !is_finite(m) || m.sender == own_id {
                self.rejected += 1;
                continue;
            }
            match self.entries.binary_search_by_key(&m.sender, |e| e.id) {
                Ok(i) => {
                    if replaces(m.sent_at, self.entries[i].sent_at, self.updated[i]) {
                        self.entries[i] = neighbour_of(m);
                        self.updated[i] = true;
                    }
                }
                Err(_) => self.keys.push((u64::from(m.sender) << 32) | k as u64),
            }
        }
        if self.keys.is_empty() {
            return;
        }
        // New senders: sort compact keys, not the copies: (sender, index in `msgs`).
        self.keys.sort_unstable();
        self.merged.clear();
        self.merged.reserve(self.entries.len() + self.keys.len());
        let (old, keys) = (&self.entries, &self.keys);
        let (mut i, mut j) = (0, 0);
        while i < old.len() || j < keys.len() {
            let id = keys.get(j).map(|k| (k >> 32) as u32);
            if id.is_none_or(|id| i < old.len() && old[i].id < id) {
                self.merged.push(old[i]);
                i += 1;
                continue;
            }
            let id = id.expect("checked above");
            // Of this sender's copies, in delivery order, the one that replaces the rest.
            let mut best = msgs.msg((keys[j] & 0xFFFF_FFFF) as usize);
            j += 1;
            while j < keys.len() && (keys[j] >> 32) as u32 == id {
                let m = msgs.msg((keys[j] & 0xFFFF_FFFF) as usize);
                if replaces(m.sent_at, best.sent_at, true) {
                    best = m;
                }
                j += 1;
            }
            self.merged.push(neighbour_of(best));
        }
        std::mem::swap(&mut self.entries, &mut self.merged);
    }

    /// Forgets neighbours whose last message arrived more than `timeout` before `now`.
    pub fn expire(&mut self, now: f64, timeout: f64) {
        self.entries
            .retain(|e| now - e.arrived_at <= timeout + 1e-9);
    }

    /// The held neighbours, sorted by id.
    pub fn iter(&self) -> std::slice::Iter<'_, Neighbour> {
        self.entries.iter()
    }

    pub fn len(&self) -> usize {
        self.entries.len()
    }

    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn msg(sender: u32, sent: f64, arrived: f64, x: f64) -> RadioMsg {
        RadioMsg {
            sender,
            sent_at: sent,
            arrived_at: arrived,
            pos: [x, 0.0, 0.0],
            ..Default::default()
        }
    }

    #[test]
    fn keeps_latest_sent_per_sender_sorted() {
        let mut t = NeighbourTable::new();
        t.merge(
            0,
            &[
                msg(5, 1.0, 2.0, 1.0),
                msg(2, 1.0, 2.0, 2.0),
                msg(5, 0.8, 2.1, 3.0),
            ],
        );
        let ids: Vec<u32> = t.iter().map(|n| n.id).collect();
        assert_eq!(ids, vec![2, 5]);
        assert_eq!(
            t.iter().nth(1).unwrap().pos.x,
            1.0,
            "older message arriving later is ignored"
        );
        t.merge(0, &[msg(5, 1.2, 2.2, 4.0)]);
        assert_eq!(t.iter().nth(1).unwrap().pos.x, 4.0);
    }

    #[test]
    fn merge_equals_one_message_at_a_time() {
        // A batch merge gives the same table as merging each message alone, in order.
        let batch: Vec<RadioMsg> = (0..200)
            .map(|k| {
                msg(
                    (k * 37 % 23) as u32 + 1,
                    (k * 53 % 17) as f64 * 0.1,
                    5.0,
                    k as f64,
                )
            })
            .collect();
        let mut a = NeighbourTable::new();
        a.merge(0, &batch[..50]);
        a.merge(0, &batch[50..]);
        let mut b = NeighbourTable::new();
        for m in &batch {
            b.merge(0, std::slice::from_ref(m));
        }
        let ta: Vec<Neighbour> = a.iter().copied().collect();
        let tb: Vec<Neighbour> = b.iter().copied().collect();
        assert_eq!(ta, tb);
        assert_eq!(ta.len(), 23);
    }

    #[test]
    fn rejects_own_and_non_finite() {
        let mut t = NeighbourTable::new();
        let mut bad = msg(3, 1.0, 2.0, 0.0);
        bad.vel[1] = f64::NAN;
        t.merge(7, &[msg(7, 1.0, 2.0, 0.0), bad]);
        assert!(t.is_empty());
        assert_eq!(t.rejected, 2);
    }

    #[test]
    fn is_finite_finds_any_non_finite_number() {
        let ok = msg(1, 0.5, -0.0, -3.0);
        assert!(is_finite(&ok));
        assert!(is_finite(&RadioMsg {
            pos: [f64::MAX, -f64::MAX, f64::MIN_POSITIVE],
            ..ok
        }));
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            for field in 0..8 {
                let mut m = ok;
                match field {
                    0 => m.sent_at = bad,
                    1 => m.arrived_at = bad,
                    2..=4 => m.pos[field - 2] = bad,
                    _ => m.vel[field - 5] = bad,
                }
                assert!(!is_finite(&m), "{bad} in field {field}");
            }
        }
    }

    #[test]
    fn expires_by_arrival_time() {
        let mut t = NeighbourTable::new();
        t.merge(0, &[msg(1, 0.0, 1.0, 0.0), msg(2, 0.5, 1.5, 0.0)]);
        t.expire(2.0, 1.0);
        assert_eq!(t.len(), 2, "arrived 1.0 s ago: still held");
        t.expire(2.2, 1.0);
        assert_eq!(t.iter().map(|n| n.id).collect::<Vec<_>>(), vec![2]);
    }

    /// The merge as first written (a stable sort of whole copies by sender and send
    /// time, then the latest of each sender): the reference the merge must
    /// equal in every field, on every input.
    fn reference_merge(entries: &[Neighbour], own_id: u32, msgs: &[RadioMsg]) -> Vec<Neighbour> {
        let mut new: Vec<Neighbour> = msgs
            .iter()
            .filter(|m| {
                m.sent_at.is_finite()
                    && m.arrived_at.is_finite()
                    && m.pos.iter().chain(m.vel.iter()).all(|x| x.is_finite())
                    && m.sender != own_id
            })
            .map(|m| Neighbour {
                id: m.sender,
                pos: v3(m.pos),
                vel: v3(m.vel),
                sent_at: m.sent_at,
                arrived_at: m.arrived_at,
            })
            .collect();
        if new.is_empty() {
            return entries.to_vec();
        }
        new.sort_by(|a, b| a.id.cmp(&b.id).then(a.sent_at.total_cmp(&b.sent_at)));
        let (old, mut out) = (entries, Vec::new());
        let (mut i, mut j) = (0, 0);
        while i < old.len() || j < new.len() {
            if j == new.len() || (i < old.len() && old[i].id < new[j].id) {
                out.push(old[i]);
                i += 1;
                continue;
            }
            let id = new[j].id;
            let mut best = new[j];
            j += 1;
            while j < new.len() && new[j].id == id {
                if new[j].sent_at > best.sent_at {
                    best = new[j];
                }
                j += 1;
            }
            if i < old.len() && old[i].id == id {
                if best.sent_at <= old[i].sent_at {
                    best = old[i];
                }
                i += 1;
            }
            out.push(best);
        }
        out
    }

    #[test]
    fn compact_key_merge_equals_the_reference_bit_for_bit() {
        // xorshift64*: inputs with few senders and few send times, so that duplicates,
        // ties, -0.0 against +0.0, own and non-finite copies all occur.
        let mut x = 0x2545_F491_4F6C_DD1Du64;
        let mut next = move || {
            x ^= x >> 12;
            x ^= x << 25;
            x ^= x >> 27;
            x.wrapping_mul(0x2545_F491_4F6C_DD1D)
        };
        let times = [-0.0, 0.0, 0.1, 0.2, 0.2, 0.3, f64::NAN, 0.5];
        for round in 0..2000 {
            let mut t = NeighbourTable::new();
            let mut reference: Vec<Neighbour> = Vec::new();
            for _ in 0..4 {
                let n = (next() % 40) as usize;
                let batch: Vec<RadioMsg> = (0..n)
                    .map(|k| RadioMsg {
                        sender: (next() % 9) as u32,
                        sent_at: times[(next() % times.len() as u64) as usize],
                        arrived_at: k as f64,
                        pos: [next() as f64, k as f64, 0.0],
                        vel: [0.0, -(k as f64), 1.0],
                        ..Default::default()
                    })
                    .collect();
                reference = reference_merge(&reference, 3, &batch);
                t.merge(3, &batch);
                let got: Vec<Neighbour> = t.iter().copied().collect();
                assert_eq!(got.len(), reference.len(), "round {round}");
                for (a, b) in got.iter().zip(&reference) {
                    assert_eq!(a.id, b.id);
                    assert_eq!(a.sent_at.to_bits(), b.sent_at.to_bits(), "round {round}");
                    assert_eq!(
                        a.arrived_at.to_bits(),
                        b.arrived_at.to_bits(),
                        "round {round}"
                    );
                    assert_eq!(a.pos, b.pos);
                    assert_eq!(a.vel, b.vel);
                }
            }
        }
    }
}
