//! The radio medium (docs/DESIGN.md §3): who hears a broadcast, and when.
//!
//! A broadcast reaches every other agent whose **true** position is within `r_c` of
//! the sender's at send time (a spatial grid, not all pairs), each copy is lost with
//! probability `radio.loss`, and the rest arrive `t_del` (+ uniform jitter in
//! `[0, radio.jitter]`) later, on the world's step grid. Deliveries wait in a timing
//! wheel, then in the recipient's inbox until its next sensor tick. A delivered message
//! is stored once, stamped with its arrival time; an inbox holds indices into that
//! store (docs/PERFORMANCE.md: one 72-byte copy per recipient was most of the radio's
//! memory traffic), and the store is compacted when it outgrows what inboxes still name.
//!
//! With `radio.range_test = "current"` (robotsim's) the range is tested instead when a
//! copy arrives, on the receiver's and the sender's true positions then: a broadcast
//! waits in a second wheel as a flight, and at each step of its arrival window the grid
//! of that step's positions gives the receivers within r_c of the sender (exact for any
//! N and any speed, no bound on how far a robot moves meanwhile). A copy's jitter and
//! loss are then keyed draws of (sender, send step, receiver)
//! ([`swarm_model::rng::keyed_uniform`]): the same whatever the order or the set of
//! copies tested, so both engines agree bit for bit.
//! Not for: what an agent does with a message (see `swarm_agent::neighbours`).

use rand::RngExt;
use swarm_model::config::RangeTest;
use swarm_model::config::{ceil_u64, Config};
use swarm_model::delivered::Indexed;
use swarm_model::grid::{max_displacement, SpatialGrid};
use swarm_model::protocol::RadioMsg;
use swarm_model::rng::{keyed_uniform, stream, SimRng, Stream};
use swarm_model::Vec3;

/// The smallest store size at which delivered messages are compacted.
const MIN_STORE: usize = 4096;

/// Parameters of the medium.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RadioParams {
    /// r_c (m).
    pub range: f64,
    /// t_del (s).
    pub delay: f64,
    /// Maximum extra delay (s).
    pub jitter: f64,
    /// Loss probability per copy.
    pub loss: f64,
    pub dt: f64,
    pub dims: usize,
    /// Whether the range is tested at arrival (`radio.range_test = "current"`).
    pub range_at_arrival: bool,
}

impl RadioParams {
    pub fn from_config(cfg: &Config) -> Self {
        RadioParams {
            range: cfg.radio.range,
            delay: cfg.radio.delay,
            jitter: cfg.radio.jitter,
            loss: cfg.radio.loss,
            dt: cfg.clock.dt,
            dims: cfg.dims(),
            range_at_arrival: cfg.radio.range_test == RangeTest::Current,
        }
    }
}

/// Message counts of the medium. `sent` counts copies addressed to agents in range.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub struct RadioStats {
    pub sent: u64,
    pub delivered: u64,
    pub lost: u64,
    /// Copies dropped because their recipient was down.
    pub dropped_down: u64,
}

/// One broadcast on its way to a group of recipients that share a delivery step.
#[derive(Debug, Clone)]
struct Delivery {
    msg: RadioMsg,
    recipients: Vec<u32>,
}

/// A broadcast whose range is tested on arrival (`range_test = "current"`), waiting for
/// the steps of its arrival window.
#[derive(Debug, Clone, Copy)]
struct Flight {
    msg: RadioMsg,
    sender: u32,
    sent_step: u64,
    sent_t: f64,
    /// The last step a copy of it can arrive in (`t_del` + the whole jitter).
    last_step: u64,
}

/// The medium: a timing wheel of pending deliveries and one inbox per agent.
#[derive(Debug, Clone)]
pub struct RadioMedium {
    p: RadioParams,
    rng: SimRng,
    seed: u64,
    wheel: Vec<Vec<Delivery>>,
    /// Broadcasts whose range is tested on arrival, by the next step they are tested in
    /// (same length as `wheel`; empty unless `range_at_arrival`).
    flights: Vec<Vec<Flight>>,
    /// Delivered messages, each once, stamped with its arrival; inboxes index it.
    store: Vec<RadioMsg>,
    /// The store's length at which it is next compacted.
    compact_at: usize,
    /// Per agent, indices into `store` of its unread messages in delivery order.
    inbox: Vec<Vec<u32>>,
    /// Compaction's scratch: the new index of each old one (`u32::MAX`: not kept yet).
    remap: Vec<u32>,
    listening: Vec<bool>,
    /// Grid over the true positions at `grid_built`, reused while nobody has moved more
    /// than `skin` since (queries pass the displacement as slack, so they stay exact).
    grid: SpatialGrid,
    grid_built: Vec<Vec3>,
    skin: f64,
    /// (step, displacement since the build) for the step of the last broadcast.
    slack: Option<(u64, f64)>,
    /// The last step whose deliveries were handed out: a copy due at or before it goes
    /// straight into its recipient's inbox instead of a wheel slot already emptied.
    delivered_through: Option<u64>,
    found: Vec<u32>,
    recipients: Vec<(u64, u32)>,
    /// Recipient lists of delivered copies, kept for the next broadcasts (no allocation
    /// per broadcast once warm).
    spare: Vec<Vec<u32>>,
    pub stats: RadioStats,
}

impl RadioMedium {
    pub fn new(p: RadioParams, seed: u64, agents: usize) -> Self {
        let horizon = ((p.delay + p.jitter) / p.dt).ceil() as usize + 2;
        RadioMedium {
            p,
            rng: stream(seed, Stream::Radio, 0),
            seed,
            wheel: vec![Vec::new(); horizon],
            flights: vec![Vec::new(); horizon],
            store: Vec::new(),
            compact_at: MIN_STORE,
            inbox: vec![Vec::new(); agents],
            remap: Vec::new(),
            listening: vec![true; agents],
            grid: SpatialGrid::new(),
            grid_built: Vec::new(),
            skin: (0.1 * p.range).max(1.0),
            slack: None,
            delivered_through: None,
            found: Vec::new(),
            recipients: Vec::new(),
            spare: Vec::new(),
            stats: RadioStats::default(),
        }
    }

    /// Step at which a copy sent at `step` with extra delay `extra` arrives: the first
    /// step at or after `send + t_del + extra`, and never before `step`. With zero delay
    /// that is `step` itself: the copy reaches every tick served after the send.
    fn delivery_step(&self, step: u64, now: f64, extra: f64) -> u64 {
        let t = now + self.p.delay + extra;
        ceil_u64(t / self.p.dt - 1e-9).max(step)
    }

    /// Sends `msg` from `sender` at world step `step` (time `now`); `positions` are the
    /// true positions at that step (the grid over them is built once per step).
    pub fn broadcast(
        &mut self,
        step: u64,
        now: f64,
        sender: u32,
        msg: RadioMsg,
        positions: &[Vec3],
    ) {
        if self.p.range <= 0.0 || positions.len() < 2 {
            return;
        }
        if self.p.range_at_arrival {
            self.take_off(step, now, sender, msg, positions);
            return;
        }
        self.find_in_range(step, sender, positions);
        self.address(step, now, msg);
    }

    /// Fills `found` with every agent but `sender` within r_c of `sender`'s position in
    /// `positions`, the true positions of world step `step` (the grid over them is built
    /// at most once per step).
    fn find_in_range(&mut self, step: u64, sender: u32, positions: &[Vec3]) {
        let slack = match self.slack {
            Some((s, d)) if s == step => d,
            _ => {
                let mut d = max_displacement(&self.grid_built, positions);
                if d > self.skin {
                    // Cells of r_c + skin: a query reaching r_c + slack (slack <= skin)
                    // visits the 3 x 3 (x 3) block around its cell only.
                    self.grid
                        .rebuild(positions, self.p.range + self.skin, self.p.dims);
                    self.grid_built.clear();
                    self.grid_built.extend_from_slice(positions);
                    d = 0.0;
                }
                self.slack = Some((step, d));
                d
            }
        };
        let origin = positions[sender as usize];
        self.found.clear();
        let found = &mut self.found;
        self.grid
            .for_each_within(positions, &origin, self.p.range, slack, |j, _| {
                if j as u32 != sender {
                    found.push(j as u32);
                }
            });
    }

    /// Addresses `msg`, sent at `step` (time `now`), to the agents in `found`: loss and
    /// jitter draws from the radio's stream, then into the wheel by delivery step.
    fn address(&mut self, step: u64, now: f64, msg: RadioMsg) {
        // Canonical order: loss and jitter draws are taken in recipient-id order. Without
        // draws the order changes nothing: each recipient gets one copy of this message,
        // and an inbox's order is the order of the broadcasts.
        if self.p.loss > 0.0 || self.p.jitter > 0.0 {
            self.found.sort_unstable();
        }
        self.stats.sent += self.found.len() as u64;
        if self.p.jitter > 0.0 {
            self.recipients.clear();
            for &j in &self.found {
                if self.p.loss > 0.0 && self.rng.random::<f64>() < self.p.loss {
                    self.stats.lost += 1;
                    continue;
                }
                let extra = self.rng.random::<f64>() * self.p.jitter;
                self.recipients
                    .push((self.delivery_step(step, now, extra), j));
            }
            // Group copies by delivery step.
            self.recipients.sort_unstable();
            let mut i = 0;
            while i < self.recipients.len() {
                let k = self.recipients[i].0;
                let mut group = self.spare_group(self.recipients.len() - i);
                while i < self.recipients.len() && self.recipients[i].0 == k {
                    group.push(self.recipients[i].1);
                    i += 1;
                }
                self.send(k, now, msg, group);
            }
        } else {
            // One delivery step for every copy: one group, in `found` order.
            let mut group = self.spare_group(self.found.len());
            if self.p.loss > 0.0 {
                for &j in &self.found {
                    if self.rng.random::<f64>() < self.p.loss {
                        self.stats.lost += 1;
                    } else {
                        group.push(j);
                    }
                }
            } else {
                group.extend_from_slice(&self.found);
            }
            if !group.is_empty() {
                self.send(self.delivery_step(step, now, 0.0), now, msg, group);
            } else {
                self.spare.push(group);
            }
        }
    }

    /// Range tested on arrival: puts `msg` in flight until its arrival window, or tests
    /// it at once if that window opens in a step whose deliveries are already out (zero
    /// delay).
    fn take_off(&mut self, step: u64, now: f64, sender: u32, msg: RadioMsg, positions: &[Vec3]) {
        let first = self.delivery_step(step, now, 0.0);
        let f = Flight {
            msg,
            sender,
            sent_step: step,
            sent_t: now,
            last_step: self.delivery_step(step, now, self.p.jitter),
        };
        if self.delivered_through.is_some_and(|done| first <= done) {
            self.fly(f, step, now, positions);
        } else {
            let len = self.flights.len() as u64;
            self.flights[(first % len) as usize].push(f);
        }
    }

    /// Step `step` (time `now`, true positions `positions`) of flight `f`'s arrival
    /// window: the copies due now go to the receivers within r_c of the sender now, less
    /// the lost ones; the flight waits for its next step until its window closes.
    fn fly(&mut self, f: Flight, step: u64, now: f64, positions: &[Vec3]) {
        self.find_in_range(step, f.sender, positions);
        let mut group = self.spare_group(self.found.len());
        for &j in &self.found {
            let key = [f.sender as u64, f.sent_step, j as u64];
            if self.p.jitter > 0.0 {
                let extra = keyed_uniform(self.seed, Stream::RadioCopy, key, 0) * self.p.jitter;
                if self.delivery_step(f.sent_step, f.sent_t, extra) != step {
                    continue;
                }
            }
            self.stats.sent += 1;
            if self.p.loss > 0.0
                && keyed_uniform(self.seed, Stream::RadioCopy, key, 1) < self.p.loss
            {
                self.stats.lost += 1;
            } else {
                group.push(j);
            }
        }
        let d = Delivery {
            msg: f.msg,
            recipients: group,
        };
        if !d.recipients.is_empty() {
            self.hand_out(&d, now);
        }
        self.spare.push(d.recipients);
        if step < f.last_step {
            let len = self.flights.len() as u64;
            self.flights[((step + 1) % len) as usize].push(f);
        }
    }

    /// An empty recipient list with room for `n`, recycled from delivered copies.
    fn spare_group(&mut self, n: usize) -> Vec<u32> {
        let mut group = self.spare.pop().unwrap_or_default();
        group.clear();
        group.reserve(n);
        group
    }

    /// Puts `msg` on its way to `group`, due at step `k`: into the wheel, or straight
    /// into the inboxes if step `k`'s deliveries are already out (zero delay).
    fn send(&mut self, k: u64, now: f64, msg: RadioMsg, group: Vec<u32>) {
        let d = Delivery {
            msg,
            recipients: group,
        };
        if self.delivered_through.is_some_and(|done| k <= done) {
            self.hand_out(&d, now);
            self.spare.push(d.recipients);
        } else {
            let len = self.wheel.len() as u64;
            self.wheel[(k % len) as usize].push(d);
        }
    }

    /// Puts one delivery into its listening recipients' inboxes, stamped `arrived_at`:
    /// the message once into the store, its index into each inbox.
    fn hand_out(&mut self, d: &Delivery, arrived_at: f64) {
        let at = self.store.len() as u32;
        let mut any = false;
        for &r in &d.recipients {
            if self.listening[r as usize] {
                self.inbox[r as usize].push(at);
                any = true;
                self.stats.delivered += 1;
            } else {
                self.stats.dropped_down += 1;
            }
        }
        if any {
            let mut m = d.msg;
            m.arrived_at = arrived_at;
            self.store.push(m);
        }
    }

    /// Drops the stored messages no inbox names any more, once the store has grown to
    /// `compact_at`; the next threshold is four times what is kept (at least
    /// [`MIN_STORE`]), so each stored message is moved a bounded number of times on
    /// average. Inboxes keep their order; only the indices change.
    fn compact_if_due(&mut self) {
        if self.store.len() < self.compact_at {
            return;
        }
        self.remap.clear();
        self.remap.resize(self.store.len(), u32::MAX);
        let mut kept = Vec::with_capacity(self.store.len() / 2);
        for inbox in &mut self.inbox {
            for i in inbox.iter_mut() {
                let to = &mut self.remap[*i as usize];
                if *to == u32::MAX {
                    *to = kept.len() as u32;
                    kept.push(self.store[*i as usize]);
                }
                *i = *to;
            }
        }
        self.store = kept;
        self.compact_at = (4 * self.store.len()).max(MIN_STORE);
    }

    /// Moves every copy due at `step` into its recipient's inbox, stamped with its
    /// arrival time `now`; `positions` are the true positions of `step` (the range test
    /// on arrival uses them). Called once per step, before the step's sensor ticks.
    pub fn deliver(&mut self, step: u64, now: f64, positions: &[Vec3]) {
        self.compact_if_due();
        let len = self.wheel.len() as u64;
        let mut slot = std::mem::take(&mut self.wheel[(step % len) as usize]);
        for d in &slot {
            self.hand_out(d, now);
        }
        self.spare.extend(slot.drain(..).map(|d| d.recipients));
        self.wheel[(step % len) as usize] = slot;
        if self.p.range_at_arrival {
            let mut flights = std::mem::take(&mut self.flights[(step % len) as usize]);
            for f in flights.drain(..) {
                self.fly(f, step, now, positions);
            }
            // Keep the slot's capacity (nothing was pushed to it: a flight moves on to
            // the next step's slot).
            let at = &mut self.flights[(step % len) as usize];
            flights.append(at);
            *at = flights;
        }
        self.delivered_through = Some(step);
    }

    /// Hands agent `id` everything delivered since its last tick: `buf` is cleared and
    /// filled with a copy of the inbox, which is emptied.
    pub fn take_inbox(&mut self, id: u32, buf: &mut Vec<RadioMsg>) {
        buf.clear();
        buf.extend(self.inbox(id).iter().copied());
        self.clear_inbox(id);
    }

    /// Agent `id`'s unread messages, in delivery order, without copying them.
    pub fn inbox(&self, id: u32) -> Indexed<'_> {
        Indexed::new(&self.store, &self.inbox[id as usize])
    }

    /// Empties agent `id`'s inbox (it keeps its capacity: a warm inbox never
    /// reallocates).
    pub fn clear_inbox(&mut self, id: u32) {
        self.inbox[id as usize].clear();
    }

    /// A recipient that is down neither queues nor receives messages (its inbox would
    /// only grow); a restarted one listens again.
    pub fn set_listening(&mut self, id: u32, on: bool) {
        self.listening[id as usize] = on;
        if !on {
            self.inbox[id as usize].clear();
        }
    }

    /// Copies waiting in inboxes (delivered, not yet read).
    pub fn unread(&self) -> usize {
        self.inbox.iter().map(|b| b.len()).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params(delay: f64, jitter: f64, loss: f64) -> RadioParams {
        RadioParams {
            range: 50.0,
            delay,
            jitter,
            loss,
            dt: 0.01,
            dims: 2,
            range_at_arrival: false,
        }
    }

    fn msg(sender: u32) -> RadioMsg {
        RadioMsg {
            sender,
            sent_at: 0.0,
            ..Default::default()
        }
    }

    #[test]
    fn delivers_in_range_after_delay_only() {
        let mut r = RadioMedium::new(params(1.0, 0.0, 0.0), 1, 3);
        let pos = vec![
            Vec3::zeros(),
            Vec3::new(50.0, 0.0, 0.0),
            Vec3::new(50.1, 0.0, 0.0),
        ];
        r.broadcast(0, 0.0, 0, msg(0), &pos);
        assert_eq!(r.stats.sent, 1, "only agent 1 is within 50 m (inclusive)");
        for k in 0..100 {
            r.deliver(k, k as f64 * 0.01, &pos);
        }
        let mut buf = Vec::new();
        r.take_inbox(1, &mut buf);
        assert!(buf.is_empty(), "not before t_del");
        r.deliver(100, 1.0, &pos);
        r.take_inbox(1, &mut buf);
        assert_eq!(buf.len(), 1);
        assert_eq!(buf[0].arrived_at, 1.0);
        r.take_inbox(2, &mut buf);
        assert!(buf.is_empty());
        assert_eq!(r.stats.delivered, 1);
    }

    #[test]
    fn zero_delay_arrives_in_the_same_step() {
        // The world's order: step 5's deliveries are handed out first, then agents
        // broadcast during step 5. A zero-delay copy must be readable at once, not wait
        // for the wheel slot of step 5 to come round again.
        let mut r = RadioMedium::new(params(0.0, 0.0, 0.0), 1, 2);
        let pos = vec![Vec3::zeros(), Vec3::new(1.0, 0.0, 0.0)];
        r.deliver(5, 0.05, &pos);
        r.broadcast(5, 0.05, 1, msg(1), &pos);
        let mut buf = Vec::new();
        r.take_inbox(0, &mut buf);
        assert_eq!(buf.len(), 1);
        assert_eq!(buf[0].arrived_at, 0.05);
        // Nothing is left to arrive a second time.
        for k in 6..10 {
            r.deliver(k, k as f64 * 0.01, &pos);
        }
        r.take_inbox(0, &mut buf);
        assert!(buf.is_empty());
        assert_eq!(r.stats.delivered, 1);
    }

    #[test]
    fn a_one_step_delay_sent_after_delivery_arrives_next_step() {
        let mut r = RadioMedium::new(params(0.01, 0.0, 0.0), 1, 2);
        let pos = vec![Vec3::zeros(), Vec3::new(1.0, 0.0, 0.0)];
        r.deliver(5, 0.05, &pos);
        r.broadcast(5, 0.05, 1, msg(1), &pos);
        let mut buf = Vec::new();
        r.take_inbox(0, &mut buf);
        assert!(buf.is_empty(), "not before t_del");
        r.deliver(6, 0.06, &pos);
        r.take_inbox(0, &mut buf);
        assert_eq!(buf.len(), 1);
        assert_eq!(buf[0].arrived_at, 0.06);
    }

    #[test]
    fn loss_rate_is_respected_and_counted() {
        let n = 101;
        let pos: Vec<Vec3> = (0..n)
            .map(|i| Vec3::new(i as f64 * 0.1, 0.0, 0.0))
            .collect();
        let mut r = RadioMedium::new(params(0.0, 0.0, 0.3), 7, n);
        for k in 0..100 {
            r.broadcast(k, k as f64 * 0.01, 0, msg(0), &pos);
            r.deliver(k, k as f64 * 0.01, &pos);
        }
        let s = r.stats;
        assert_eq!(s.sent, 100 * 100);
        assert_eq!(s.sent, s.lost + s.delivered);
        let rate = s.lost as f64 / s.sent as f64;
        assert!((rate - 0.3).abs() < 0.03, "loss rate {rate}");
    }

    #[test]
    fn jitter_spreads_arrivals_within_bounds() {
        let n = 200;
        let pos: Vec<Vec3> = (0..n)
            .map(|i| Vec3::new(i as f64 * 0.1, 0.0, 0.0))
            .collect();
        let mut r = RadioMedium::new(params(0.5, 0.2, 0.0), 3, n);
        r.broadcast(0, 0.0, 0, msg(0), &pos);
        let mut arrivals = Vec::new();
        let mut buf = Vec::new();
        for k in 0..100 {
            r.deliver(k, k as f64 * 0.01, &pos);
            for j in 1..n as u32 {
                r.take_inbox(j, &mut buf);
                arrivals.extend(buf.iter().map(|m| m.arrived_at));
            }
        }
        assert_eq!(arrivals.len(), n - 1);
        assert!(arrivals
            .iter()
            .all(|&t| (0.5 - 1e-9..=0.7 + 1e-9).contains(&t)));
        let distinct: std::collections::BTreeSet<u64> = arrivals
            .iter()
            .map(|t| (t * 100.0).round() as u64)
            .collect();
        assert!(
            distinct.len() > 10,
            "jitter should spread arrivals: {distinct:?}"
        );
    }

    #[test]
    fn compacting_the_store_keeps_every_unread_message_in_order() {
        // 6 agents on a line within range of each other, each broadcasting every step
        // (its sender id and the step in `pos`); agent k reads its inbox every k + 1
        // steps and agent 5 every 1 000, so the store is compacted many times
        // with inboxes of every age. Each read must equal what a plain per-recipient
        // list of copies holds: the other agents' broadcasts of the steps since, in
        // broadcast order, stamped with their arrival.
        let n = 6;
        let pos: Vec<Vec3> = (0..n).map(|i| Vec3::new(i as f64, 0.0, 0.0)).collect();
        let mut r = RadioMedium::new(params(0.02, 0.0, 0.0), 1, n);
        let mut expected: Vec<Vec<RadioMsg>> = vec![Vec::new(); n];
        let mut compactions = 0;
        let mut buf = Vec::new();
        let steps = 4000u64;
        for k in 0..steps {
            let now = k as f64 * 0.01;
            let before = r.store.len();
            r.deliver(k, now, &pos);
            if r.store.len() < before {
                compactions += 1;
            }
            if k >= 2 {
                for (to, want) in expected.iter_mut().enumerate() {
                    for from in (0..n).filter(|&f| f != to) {
                        let mut m = msg(from as u32);
                        m.pos = [from as f64, (k - 2) as f64, 0.0];
                        m.sent_at = (k - 2) as f64 * 0.01;
                        m.arrived_at = now;
                        want.push(m);
                    }
                }
            }
            for from in 0..n {
                let mut m = msg(from as u32);
                m.pos = [from as f64, k as f64, 0.0];
                m.sent_at = now;
                r.broadcast(k, now, from as u32, m, &pos);
            }
            for (id, want) in expected.iter_mut().enumerate() {
                let last = k + 1 == steps;
                let every = if id < 5 { id as u64 + 1 } else { 1000 };
                if last || k % every == every - 1 {
                    r.take_inbox(id as u32, &mut buf);
                    assert_eq!(&buf, want, "agent {id} at step {k}");
                    want.clear();
                }
            }
        }
        assert!(
            compactions >= 3,
            "the store was compacted {compactions} times"
        );
        assert_eq!(r.unread(), 0);
        assert_eq!(r.stats.delivered, (steps - 2) * (n * (n - 1)) as u64);
    }

    #[test]
    fn down_recipients_get_nothing() {
        let mut r = RadioMedium::new(params(0.0, 0.0, 0.0), 1, 2);
        let pos = vec![Vec3::zeros(), Vec3::new(1.0, 0.0, 0.0)];
        r.set_listening(1, false);
        r.broadcast(0, 0.0, 0, msg(0), &pos);
        r.deliver(0, 0.0, &pos);
        assert_eq!(r.unread(), 0);
        assert_eq!(r.stats.dropped_down, 1);
    }

    #[test]
    fn radio_jitter_is_uniform_over_its_whole_range() {
        // t_del = 0.5 s, jitter 0.2 s = 20 steps: a copy sent at step 0 arrives at the
        // first step at or after 0.5 + u·0.2 s, u uniform in [0, 1): steps 51..=70 (u = 0
        // exactly, step 50, has probability 0), each with probability 1/20.
        let n = 20_001;
        let pos: Vec<Vec3> = (0..n)
            .map(|i| Vec3::new(i as f64 * 1e-3, 0.0, 0.0))
            .collect();
        let mut r = RadioMedium::new(params(0.5, 0.2, 0.0), 11, n);
        r.broadcast(0, 0.0, 0, msg(0), &pos);
        let mut per_step = vec![0u64; 80];
        let mut buf = Vec::new();
        for k in 0..80u64 {
            r.deliver(k, k as f64 * 0.01, &pos);
            for j in 1..n as u32 {
                r.take_inbox(j, &mut buf);
                per_step[k as usize] += buf.len() as u64;
            }
        }
        assert_eq!(per_step.iter().sum::<u64>(), 20_000);
        assert!(per_step[..51].iter().all(|&c| c == 0), "{per_step:?}");
        assert!(per_step[71..].iter().all(|&c| c == 0), "{per_step:?}");
        // 1000 expected per step, standard deviation sqrt(1000 · 0.95) ≈ 31: ±12 % is
        // about 4 standard deviations, and both end steps are reached.
        for (k, &c) in per_step.iter().enumerate().take(71).skip(51) {
            assert!(
                (880..=1120).contains(&c),
                "step {k}: {c} copies, {per_step:?}"
            );
        }
    }

    #[test]
    fn loss_takes_its_rate_at_several_rates() {
        // 100 broadcasts to 400 recipients: 40 000 copies per rate. The lost fraction
        // has standard deviation sqrt(p(1 − p)/40 000) ≤ 0.0025; ±0.01 is 4 of them.
        let n = 401;
        let pos: Vec<Vec3> = (0..n)
            .map(|i| Vec3::new(i as f64 * 0.1, 0.0, 0.0))
            .collect();
        for p in [0.05, 0.5, 0.9] {
            let mut r = RadioMedium::new(params(0.0, 0.0, p), 5, n);
            for k in 0..100 {
                r.deliver(k, k as f64 * 0.01, &pos);
                r.broadcast(k, k as f64 * 0.01, 0, msg(0), &pos);
            }
            let s = r.stats;
            assert_eq!(s.sent, 40_000);
            assert_eq!(s.lost + s.delivered, s.sent);
            let rate = s.lost as f64 / s.sent as f64;
            assert!((rate - p).abs() < 0.01, "loss {p}: measured {rate}");
        }
    }

    /// Agent 0 sends at step 0 with t_del = 1 s; agent 1 starts 40 m away and agent 2
    /// 60 m away, and they swap places before the copy arrives. The inboxes of 1 and 2
    /// after step 100.
    fn swap_before_arrival(at_arrival: bool) -> (usize, usize) {
        let mut p = params(1.0, 0.0, 0.0);
        p.range_at_arrival = at_arrival;
        let mut r = RadioMedium::new(p, 1, 3);
        let start = vec![
            Vec3::zeros(),
            Vec3::new(40.0, 0.0, 0.0),
            Vec3::new(0.0, 60.0, 0.0),
        ];
        let moved = vec![
            Vec3::zeros(),
            Vec3::new(60.0, 0.0, 0.0),
            Vec3::new(0.0, 40.0, 0.0),
        ];
        r.deliver(0, 0.0, &start);
        r.broadcast(0, 0.0, 0, msg(0), &start);
        for k in 1..=100 {
            r.deliver(k, k as f64 * 0.01, &moved);
        }
        let mut buf = Vec::new();
        r.take_inbox(1, &mut buf);
        let one = buf.len();
        r.take_inbox(2, &mut buf);
        assert_eq!(r.stats.sent, 1);
        (one, buf.len())
    }

    #[test]
    fn the_range_is_tested_at_send_or_on_arrival() {
        // Send: the one in range when it was sent gets it, though it has left.
        assert_eq!(swap_before_arrival(false), (1, 0));
        // On arrival: the one in range now gets it, though it was out of range before.
        assert_eq!(swap_before_arrival(true), (0, 1));
    }

    #[test]
    fn on_arrival_zero_delay_is_tested_at_once_on_the_positions_now() {
        let mut p = params(0.0, 0.0, 0.0);
        p.range_at_arrival = true;
        let mut r = RadioMedium::new(p, 1, 3);
        let pos = vec![
            Vec3::zeros(),
            Vec3::new(50.0, 0.0, 0.0),
            Vec3::new(50.1, 0.0, 0.0),
        ];
        r.deliver(5, 0.05, &pos);
        r.broadcast(5, 0.05, 0, msg(0), &pos);
        let mut buf = Vec::new();
        r.take_inbox(1, &mut buf);
        assert_eq!(buf.len(), 1);
        assert_eq!(buf[0].arrived_at, 0.05);
        r.take_inbox(2, &mut buf);
        assert!(buf.is_empty(), "50.1 m is out of range");
        for k in 6..20 {
            r.deliver(k, k as f64 * 0.01, &pos);
        }
        assert_eq!(r.unread(), 0, "nothing arrives twice");
        assert_eq!(r.stats.delivered, 1);
    }

    #[test]
    fn on_arrival_each_copy_keeps_its_jitter_and_loss_whoever_else_is_tested() {
        // 400 receivers within range: t_del = 0.5 s, jitter 0.2 s, loss 0.3. Each copy
        // arrives once, in steps 51..=70, about 30 % are lost; and the copies of the
        // receivers 1..=200 are the same (same step, same fate) when receivers 201..=400
        // are out of range, since each copy's draws are its own.
        let run = |n: usize, far_from: usize| {
            let mut p = params(0.5, 0.2, 0.3);
            p.range_at_arrival = true;
            let pos: Vec<Vec3> = (0..n)
                .map(|i| {
                    let x = if i >= far_from {
                        1000.0
                    } else {
                        i as f64 * 0.1
                    };
                    Vec3::new(x, 0.0, 0.0)
                })
                .collect();
            let mut r = RadioMedium::new(p, 3, n);
            r.deliver(0, 0.0, &pos);
            r.broadcast(0, 0.0, 0, msg(0), &pos);
            let mut got = vec![None; n];
            let mut buf = Vec::new();
            for k in 1..100u64 {
                r.deliver(k, k as f64 * 0.01, &pos);
                for (j, g) in got.iter_mut().enumerate().skip(1) {
                    r.take_inbox(j as u32, &mut buf);
                    assert!(buf.len() <= 1);
                    if !buf.is_empty() {
                        assert!(g.is_none(), "receiver {j} got it twice");
                        *g = Some(k);
                    }
                }
            }
            (got, r.stats)
        };
        let (all, s) = run(401, 401);
        assert_eq!(s.sent, 400);
        assert_eq!(s.sent, s.lost + s.delivered);
        // Lost: binomial(400, 0.3), standard deviation 9.2: ±40 is over four.
        assert!((80..=160).contains(&s.lost), "{s:?}");
        let steps: Vec<u64> = all.iter().flatten().copied().collect();
        assert!(steps.iter().all(|k| (51..=70).contains(k)), "{steps:?}");
        assert!(
            steps
                .iter()
                .collect::<std::collections::BTreeSet<_>>()
                .len()
                > 10
        );
        let (half, s_half) = run(401, 201);
        assert_eq!(s_half.sent, 200);
        assert_eq!(&half[..201], &all[..201]);
        assert!(half[201..].iter().all(Option::is_none));
    }
}
