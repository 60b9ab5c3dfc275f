//! What the bridge keeps of each remote agent's link while the run goes: the sense
//! samples forwarded to it (which earn it commands, see `flood`), the results of its
//! clock exchanges it reported, and what was dropped.
//! Not for: the figures made of it at the end (see `figures`).

use super::flood::Budget;
use crate::clock_sync::ClockSample;
use std::collections::BTreeMap;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;

/// The links of every remote agent of the run.
#[derive(Debug)]
pub(super) struct Record {
    links: BTreeMap<u32, Link>,
    /// Every agent's clock results in the order they came (for the total).
    all: Mutex<Vec<ClockSample>>,
}

/// One remote agent's link.
#[derive(Debug, Default)]
pub(super) struct Link {
    /// Sense samples (free mode: inbox samples) put on its key so far.
    pub(super) senses: AtomicU64,
    pub(super) clock: Mutex<Clock>,
    /// Commands that did not reach the world: without its session key, malformed, or
    /// beyond the flood limit.
    pub(super) dropped_commands: AtomicU64,
}

/// A link's clock exchanges.
#[derive(Debug, Default)]
pub(super) struct Clock {
    /// Every result the agent reported, in the order they came.
    pub(super) samples: Vec<ClockSample>,
    /// Queries beyond their own flood limit, not answered.
    pub(super) dropped: u64,
    pub(super) budget: Budget,
}

impl Record {
    pub(super) fn new(ids: &[u32]) -> Record {
        Record {
            links: ids.iter().map(|&id| (id, Link::default())).collect(),
            all: Mutex::new(Vec::new()),
        }
    }

    /// Takes a clock result agent `id` reported (its own record already has it).
    pub(super) fn add_to_total(&self, s: ClockSample) {
        self.all.lock().expect("no panic while held").push(s);
    }

    /// Every clock result of every agent, in the order they came.
    pub(super) fn all_samples(&self) -> Vec<ClockSample> {
        self.all.lock().expect("no panic while held").clone()
    }

    /// Remote agent `id`'s link (`None`: not a remote agent of the run).
    pub(super) fn link(&self, id: u32) -> Option<&Link> {
        self.links.get(&id)
    }

    pub(super) fn links(&self) -> impl Iterator<Item = (u32, &Link)> {
        self.links.iter().map(|(&id, l)| (id, l))
    }
}

impl Link {
    pub(super) fn sent_sense(&self) {
        self.senses.fetch_add(1, Ordering::Relaxed);
    }

    pub(super) fn dropped_command(&self) {
        self.dropped_commands.fetch_add(1, Ordering::Relaxed);
    }

    pub(super) fn clock(&self) -> std::sync::MutexGuard<'_, Clock> {
        self.clock.lock().expect("no panic while held")
    }
}
