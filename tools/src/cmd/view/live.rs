//! The live source of `swarm view RUN_ID`: one iceoryx2 node in the run's own
//! configuration with one subscriber to the world's telemetry service, and nothing
//! else; it never publishes and never creates a service (it opens the world's). It also
//! notices the run ending (the world's last frame) or dying (its processes gone without
//! one), and then lets go of shared memory at once.
//! Not for: drawing, or deciding which run to watch (see `target`).

use super::model::{Frame, RunStatus};
use iceoryx2::node::NodeView;
use iceoryx2::port::subscriber::{Subscriber, SubscriberCreateError};
use iceoryx2::prelude::*;
use std::time::{Duration, Instant};
use swarm_ipc::{self as run_ipc, RunId, Side, VIEWER_NODE_NAME};
use swarm_model::protocol::{
    TelemetryAgent, TelemetryHeader, PROTOCOL_VERSION, TELEMETRY_FLAG_ENDED,
    TELEMETRY_FLAG_INTERRUPTED,
};

type TelemetrySub = Subscriber<ipc::Service, [TelemetryAgent], TelemetryHeader>;

/// How long `attach` waits for a starting world to create its telemetry service.
const OPEN_PATIENCE: Duration = Duration::from_secs(3);
/// How often the processes of the run are checked.
const PID_CHECK: Duration = Duration::from_millis(250);

/// Whether a run with this id is alive on this machine: its supervisor runs and its
/// shared memory is there.
pub fn is_active(run: &RunId) -> bool {
    run.supervisor_pid().is_some_and(run_ipc::process_alive) && run.root().is_dir()
}

/// A viewer attached to a live run.
pub struct Live {
    run: RunId,
    // Field order matters: the subscriber goes before its node.
    sub: Option<TelemetrySub>,
    node: Option<Node<ipc::Service>>,
    status: RunStatus,
    world_pid: Option<u32>,
    last_frame: Instant,
    last_check: Instant,
    last_seq: u64,
}

/// Removes what dead viewers (killed, say) left in the run, so that they do not hold
/// the telemetry service's subscriber slots. Only viewers' nodes: the world cleans its
/// agents itself.
fn clean_dead_viewers(iox: &iceoryx2::config::Config) {
    let _ = Node::<ipc::Service>::list(iox, |state| {
        if let NodeState::Dead(view) = state {
            let is_viewer = view
                .details()
                .as_ref()
                .is_some_and(|d| d.name().as_str() == VIEWER_NODE_NAME);
            if is_viewer {
                let _ = view.try_remove_stale_resources();
            }
        }
        CallbackProgression::Continue
    });
}

/// An iceoryx2 error as text, after what was being done.
fn err<E: std::error::Error>(what: &str) -> impl FnOnce(E) -> String + '_ {
    move |e| format!("{what}: {}", swarm_ipc::chain(&e))
}

impl Live {
    /// Attaches to run `run`, which must be active.
    pub fn attach(run: &RunId) -> Result<Live, String> {
        if !is_active(run) {
            return Err(format!("run {} is not active on this machine", run.0));
        }
        let iox = run_ipc::iceoryx_config(run).map_err(|e| run_ipc::chain(&e))?;
        iceoryx2::prelude::set_log_level(LogLevel::Fatal);
        clean_dead_viewers(&iox);
        let node = NodeBuilder::new()
            .name(&NodeName::new(VIEWER_NODE_NAME).map_err(err("bad node name"))?)
            .signal_handling_mode(SignalHandlingMode::Disabled)
            .config(&iox)
            .create::<ipc::Service>()
            .map_err(err("cannot create the viewer's iceoryx2 node"))?;
        let until = Instant::now() + OPEN_PATIENCE;
        let service = loop {
            match run_ipc::telemetry_service(&node, Side::Agent) {
                Ok(s) => break s,
                Err(e) => {
                    if Instant::now() >= until || !is_active(run) {
                        return Err(format!("run {}: {}", run.0, run_ipc::chain(&e)));
                    }
                    std::thread::sleep(Duration::from_millis(50));
                }
            }
        };
        let sub = service
            .subscriber_builder()
            .buffer_size(run_ipc::limits::TELEMETRY_BUFFER)
            .create()
            .map_err(|e| {
                let most = run_ipc::limits::TELEMETRY_SUBSCRIBERS;
                match e {
                    SubscriberCreateError::ExceedsMaxSupportedSubscribers => format!(
                        "run {} has {most} viewers already, the most that can watch a run at \
                         once: quit one of them and try again",
                        run.0
                    ),
                    e => format!(
                        "run {}: cannot subscribe to its telemetry ({most} viewers at most): {e:?}",
                        run.0
                    ),
                }
            })?;
        drop(service);
        Ok(Live {
            run: run.clone(),
            sub: Some(sub),
            node: Some(node),
            status: RunStatus::Waiting,
            world_pid: None,
            last_frame: Instant::now(),
            last_check: Instant::now(),
            last_seq: 0,
        })
    }

    pub fn status(&self) -> &RunStatus {
        &self.status
    }

    /// Seconds since the last frame arrived.
    pub fn silence(&self) -> Duration {
        self.last_frame.elapsed()
    }

    /// The newest frame that arrived since the last call, if any; updates the status.
    pub fn poll(&mut self) -> Option<Frame> {
        let newest = self.drain();
        if !matches!(self.status, RunStatus::Waiting | RunStatus::Live) {
            return newest;
        }
        if self.last_check.elapsed() >= PID_CHECK {
            self.last_check = Instant::now();
            let world_gone = self.world_pid.is_some_and(|p| !run_ipc::process_alive(p));
            let sup_gone = !self
                .run
                .supervisor_pid()
                .is_some_and(run_ipc::process_alive);
            if world_gone || sup_gone {
                // The last frame may have come in just now.
                let last = self.drain();
                if !matches!(self.status, RunStatus::Ended { .. }) {
                    self.status = RunStatus::Died(if world_gone {
                        format!(
                            "the world process ({}) is gone without a last frame",
                            self.world_pid.unwrap_or(0)
                        )
                    } else {
                        format!(
                            "the supervisor ({}) is gone",
                            self.run.supervisor_pid().unwrap_or(0)
                        )
                    });
                }
                self.abandon();
                return last.or(newest);
            }
        }
        newest
    }

    fn drain(&mut self) -> Option<Frame> {
        let sub = self.sub.as_ref()?;
        let mut newest = None;
        loop {
            match sub.receive() {
                Ok(Some(s)) => {
                    let h = *s.user_header();
                    if h.version != PROTOCOL_VERSION || h.seq <= self.last_seq {
                        continue;
                    }
                    self.last_seq = h.seq;
                    self.last_frame = Instant::now();
                    self.world_pid = Some(h.world_pid);
                    if h.flags & TELEMETRY_FLAG_ENDED != 0 {
                        self.status = RunStatus::Ended {
                            interrupted: h.flags & TELEMETRY_FLAG_INTERRUPTED != 0,
                        };
                    } else if self.status == RunStatus::Waiting {
                        self.status = RunStatus::Live;
                    }
                    newest = Some(Frame::from_telemetry(&h, s.payload()));
                }
                Ok(None) => break,
                Err(_) => break,
            }
        }
        if matches!(self.status, RunStatus::Ended { .. }) {
            self.detach();
        }
        newest
    }

    /// Lets go of the run's shared memory (idempotent).
    pub fn detach(&mut self) {
        self.sub = None;
        self.node = None;
    }

    /// Lets go of a run whose world died, without dropping the iceoryx2 objects: a
    /// dropped port that turns out to be the service's last user removes the service's
    /// files by name, and by then those names may belong to a restarted world's fresh
    /// service. What is left in memory goes with this process; what is left in
    /// `/dev/shm` goes with the supervisor's cleanup of the dead world (or with
    /// [`Live::clean_if_over`]).
    fn abandon(&mut self) {
        if let Some(s) = self.sub.take() {
            std::mem::forget(s);
        }
        if let Some(n) = self.node.take() {
            std::mem::forget(n);
        }
    }

    /// After the viewer is done: if the run is over (supervisor and world gone), removes
    /// whatever of it is left, as `swarm clean` would, so that a viewer that let go
    /// after the supervisor's final cleanup leaves nothing behind.
    pub fn clean_if_over(&self) {
        let sup = self
            .run
            .supervisor_pid()
            .is_some_and(run_ipc::process_alive);
        let world = self.world_pid.is_some_and(run_ipc::process_alive);
        if !sup && !world {
            let _ = run_ipc::remove_run_files(&run_ipc::files_of(&self.run));
        }
    }
}

impl Drop for Live {
    fn drop(&mut self) {
        self.detach();
    }
}
