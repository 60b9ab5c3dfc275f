//! Whom the world process waits for, and since when: per agent, when its outstanding
//! sense sample was sent and whether its answer is still awaited, with the count of the
//! awaited (lockstep's step ends when it is zero) and the throttle of the scan for agents
//! that went silent past `clock.agent_timeout` (realtime).
//! Not for: free mode's silence (see `run::free_state`) or what a timeout does (see
//! `run::exchange`).

use std::time::{Duration, Instant};

/// How often a realtime world looks for agents that stopped answering.
const STALL_SCAN: Duration = Duration::from_millis(100);

/// The agents whose answers the world awaits.
pub(super) struct Awaited {
    /// When the outstanding sample of each agent was sent.
    sent_at: Vec<Option<Instant>>,
    waiting: Vec<bool>,
    n_waiting: usize,
    last_stall_scan: Instant,
}

impl Awaited {
    /// Nobody awaited, for `agents` agents.
    pub(super) fn new(agents: usize) -> Awaited {
        Awaited {
            sent_at: vec![None; agents],
            waiting: vec![false; agents],
            n_waiting: 0,
            last_stall_scan: Instant::now(),
        }
    }

    /// Agent `id`'s sample went out at `now`: its answer is awaited.
    #[inline]
    pub(super) fn sent(&mut self, id: u32, now: Instant) {
        self.sent_at[id as usize] = Some(now);
        if !self.waiting[id as usize] {
            self.waiting[id as usize] = true;
            self.n_waiting += 1;
        }
    }

    /// When agent `id`'s outstanding sample was sent, if one is.
    #[inline]
    pub(super) fn sent_at(&self, id: u32) -> Option<Instant> {
        self.sent_at[id as usize]
    }

    /// Agent `id` answered, joined, or was given up on: nothing of it is awaited.
    #[inline]
    pub(super) fn forget(&mut self, id: u32) {
        if self.waiting[id as usize] {
            self.waiting[id as usize] = false;
            self.n_waiting -= 1;
        }
        self.sent_at[id as usize] = None;
    }

    /// How many agents' answers are awaited.
    #[inline]
    pub(super) fn n_waiting(&self) -> usize {
        self.n_waiting
    }

    /// The agents tracked (awaited or not).
    #[inline]
    pub(super) fn agents(&self) -> u32 {
        self.waiting.len() as u32
    }

    /// Whether agent `id`'s answer is awaited.
    #[inline]
    pub(super) fn is_waiting(&self, id: u32) -> bool {
        self.waiting[id as usize]
    }

    /// The awaited agents, in id order.
    #[inline]
    pub(super) fn waiting_ids(&self) -> impl Iterator<Item = u32> + '_ {
        self.waiting
            .iter()
            .enumerate()
            .filter(|(_, w)| **w)
            .map(|(id, _)| id as u32)
    }

    /// At most every [`STALL_SCAN`]: the agents whose outstanding sample is older than
    /// `timeout`; `None` between scans.
    pub(super) fn stalled(&mut self, timeout: Duration) -> Option<Vec<u32>> {
        if self.last_stall_scan.elapsed() < STALL_SCAN {
            return None;
        }
        self.last_stall_scan = Instant::now();
        Some(
            (0..self.sent_at.len() as u32)
                .filter(|&i| self.sent_at[i as usize].is_some_and(|t| t.elapsed() >= timeout))
                .collect(),
        )
    }
}
