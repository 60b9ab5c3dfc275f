//! The world process's end of its link to the supervisor: the control messages it reads
//! (stop, sample, an agent down), whether it was asked to stop, the clean-up of a dead
//! agent's iceoryx2 nodes, and the reports it sends at a bounded rate (progress at most
//! every 500 ms, the first rejections of each agent).
//! Not for: the messages' wire form (see `run::control`) or what a health sample holds
//! (see `run::exchange`).

use crate::run::control::{emit, ToSupervisor, ToWorld};
use crate::run::ports::clean_dead_nodes;
use crate::sim::rejection::Rejection;
use crate::sim::step::World;
use crossbeam_channel::Receiver;
use std::time::{Duration, Instant};

/// Rejections logged per agent before the world only counts them.
const REJECTIONS_LOGGED_PER_AGENT: u32 = 20;

/// How often the world tells the supervisor how far it is.
const PROGRESS_EVERY: Duration = Duration::from_millis(500);

/// The world's end of the supervisor link.
pub(super) struct SupervisorLink {
    control: Receiver<ToWorld>,
    iox: iceoryx2::config::Config,
    stop: bool,
    /// Per agent: rejections reported so far.
    rejected_reported: Vec<u32>,
    last_progress: Instant,
}

impl SupervisorLink {
    /// The link of a run of `agents` agents, reading `control`; `iox` is the run's
    /// iceoryx2 configuration, for cleaning up after dead agents.
    pub(super) fn new(
        control: Receiver<ToWorld>,
        iox: iceoryx2::config::Config,
        agents: usize,
    ) -> SupervisorLink {
        SupervisorLink {
            control,
            iox,
            stop: false,
            rejected_reported: vec![0; agents],
            last_progress: Instant::now(),
        }
    }

    /// The next control message that has arrived, if any; a stop is noted here.
    #[inline]
    pub(super) fn next(&mut self) -> Option<ToWorld> {
        let m = self.control.try_recv().ok()?;
        if matches!(m, ToWorld::Stop) {
            self.stop = true;
        }
        Some(m)
    }

    /// Whether the supervisor asked the world to stop.
    #[inline]
    pub(super) fn stop_requested(&self) -> bool {
        self.stop
    }

    /// Removes the iceoryx2 nodes of dead processes; how many.
    pub(super) fn clean_dead_nodes(&self) -> u32 {
        clean_dead_nodes(&self.iox)
    }

    /// Reports agent `id`'s rejected command, for its first
    /// [`REJECTIONS_LOGGED_PER_AGENT`] rejections.
    pub(super) fn report_rejection(&mut self, world: &World, id: u32, r: &Rejection) {
        let n = &mut self.rejected_reported[id as usize];
        *n += 1;
        if *n <= REJECTIONS_LOGGED_PER_AGENT {
            let mut reason = r.to_string();
            if *n == REJECTIONS_LOGGED_PER_AGENT {
                reason.push_str(" (further rejections of this agent are only counted)");
            }
            emit(&ToSupervisor::Rejected {
                agent: id,
                t: world.time(),
                reason,
            });
        }
    }

    /// Tells the supervisor the world's time, at most every [`PROGRESS_EVERY`].
    #[inline]
    pub(super) fn progress(&mut self, world: &World) {
        if self.last_progress.elapsed() >= PROGRESS_EVERY {
            self.last_progress = Instant::now();
            emit(&ToSupervisor::Progress { t: world.time() });
        }
    }
}
