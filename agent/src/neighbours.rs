//! The neighbour table: the latest radio message heard from each other agent, kept
//! sorted by sender id so that the sums of Eq. (7) and (10) run in a fixed order (float
//! addition is not associative: order is part of determinism).
//!
//! A neighbour is forgotten when its last message *arrived* more than
//! `radio.neighbour_timeout` ago (DESIGN §3). Not for: deciding who is in range; the
//! radio medium does that.

use swarm_common::protocol::RadioMsg;
use swarm_common::vecmath::v3;
use swarm_common::Vec3;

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
    /// Messages dropped as malformed (non-finite fields, own id).
    pub rejected: u64,
}

impl NeighbourTable {
    pub fn new() -> Self {
        Self::default()
    }

    /// Merges delivered messages: a message replaces the held one only if it was sent
    /// later (with jitter an older message may arrive after a newer one). Messages with
    /// non-finite fields or from `own_id` are dropped and counted.
    pub fn merge(&mut self, own_id: u32, msgs: &[RadioMsg]) {
        for m in msgs {
            let finite = m.sent_at.is_finite()
                && m.arrived_at.is_finite()
                && m.pos.iter().chain(m.vel.iter()).all(|x| x.is_finite());
            if !finite || m.sender == own_id {
                self.rejected += 1;
                continue;
            }
            let n = Neighbour {
                id: m.sender,
                pos: v3(m.pos),
                vel: v3(m.vel),
                sent_at: m.sent_at,
                arrived_at: m.arrived_at,
            };
            match self.entries.binary_search_by_key(&m.sender, |e| e.id) {
                Ok(i) => {
                    if n.sent_at > self.entries[i].sent_at {
                        self.entries[i] = n;
                    }
                }
                Err(i) => self.entries.insert(i, n),
            }
        }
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
    fn rejects_own_and_non_finite() {
        let mut t = NeighbourTable::new();
        let mut bad = msg(3, 1.0, 2.0, 0.0);
        bad.vel[1] = f64::NAN;
        t.merge(7, &[msg(7, 1.0, 2.0, 0.0), bad]);
        assert!(t.is_empty());
        assert_eq!(t.rejected, 2);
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
}
