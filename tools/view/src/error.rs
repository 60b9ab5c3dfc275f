//! How a view fails: what to watch given wrong (bad input), a recording that cannot be
//! replayed, a live run that cannot be attached to, or the terminal.
//! Not for: how a view ends without an error (`q`, a signal, the run's end; see
//! `command`).

use iceoryx2::node::NodeCreationFailure;
use iceoryx2::port::subscriber::SubscriberCreateError;
use iceoryx2::prelude::SemanticStringError;
use std::path::PathBuf;
use swarm_ipc::IpcError;

/// Why a view could not start, or stopped with an error.
#[derive(Debug, thiserror::Error)]
pub enum ViewError {
    /// What to watch was given wrong, or is not there: the message says what to give.
    #[error("{0}")]
    BadInput(String),
    /// The pick among several active runs could not be read from standard input.
    #[error("cannot read the choice")]
    Choice(#[source] std::io::Error),
    /// The recorded run directory cannot be replayed.
    #[error(transparent)]
    Recording(#[from] RecordingError),
    /// The run's shared-memory namespace (`SWARM_NAMESPACE`) or configuration.
    #[error(transparent)]
    Ipc(#[from] IpcError),
    /// The live run could not be attached to.
    #[error(transparent)]
    Attach(#[from] AttachError),
    /// The terminal could not be put in raw mode and the alternate screen.
    #[error("cannot set up the terminal")]
    TerminalSetup(#[source] std::io::Error),
    /// Drawing on the terminal, or reading its keys, failed.
    #[error("terminal")]
    Terminal(#[source] std::io::Error),
}

impl ViewError {
    /// Whether the user asked for something that cannot be watched (the `swarm` command
    /// exits with 2), not a failure while watching it.
    pub fn is_bad_input(&self) -> bool {
        match self {
            ViewError::BadInput(_) | ViewError::Choice(_) | ViewError::Recording(_) => true,
            ViewError::Ipc(e) => e.is_bad_input(),
            ViewError::Attach(_) | ViewError::TerminalSetup(_) | ViewError::Terminal(_) => false,
        }
    }
}

/// Why a recorded run directory cannot be replayed.
#[derive(Debug, thiserror::Error)]
pub enum RecordingError {
    /// One of its files could not be read.
    #[error("cannot read {}", path.display())]
    Read {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// Its `config.toml` is not a valid configuration.
    #[error("{}", path.display())]
    Config {
        path: PathBuf,
        #[source]
        source: Box<swarm_model::config::ConfigError>,
    },
    /// It has no `trajectory.csv`: the run recorded no positions.
    #[error(
        "{} has no trajectory.csv (recorded with record.interval = 0?): nothing to replay",
        dir.display()
    )]
    NoTrajectory { dir: PathBuf },
    /// Its `trajectory.csv` holds no replayable frames.
    #[error("{}", dir.display())]
    Trajectory {
        dir: PathBuf,
        #[source]
        source: TrajectoryError,
    },
    /// Its `metrics.csv` does not parse.
    #[error("{}", dir.display())]
    Metrics {
        dir: PathBuf,
        #[source]
        source: swarm_rundir::RunDirError,
    },
}

/// What is wrong with a `trajectory.csv` as a sequence of frames (line numbers are the
/// file's, the header being line 1).
#[derive(Debug, thiserror::Error)]
pub enum TrajectoryError {
    /// A row does not parse.
    #[error(transparent)]
    Rows(#[from] swarm_rundir::RunDirError),
    /// A frame before this line has fewer agents than the first.
    #[error("line {line}: the frame at t = {t} is incomplete")]
    Incomplete { line: usize, t: f64 },
    /// A new frame's time is not after the previous one's.
    #[error("line {line}: t = {t} does not increase")]
    NotIncreasing { line: usize, t: f64 },
    /// An agent's row is not where the agents' order puts it.
    #[error("line {line}: agent {agent} at t = {t} is out of order (expected agent {expected})")]
    OutOfOrder {
        line: usize,
        agent: usize,
        t: f64,
        expected: usize,
    },
    /// An agent id the first frame did not have.
    #[error("line {line}: agent {agent} is beyond the first frame's")]
    BeyondFirst { line: usize, agent: usize },
    /// No row at all.
    #[error("no recorded frame")]
    NoFrame,
    /// Only a frame cut short.
    #[error("no complete recorded frame")]
    NoCompleteFrame,
}

/// Why a viewer could not attach to a live run.
#[derive(Debug, thiserror::Error)]
pub enum AttachError {
    /// The run's supervisor or its shared memory is gone.
    #[error("run {run} is not active on this machine")]
    NotActive { run: String },
    /// The run's iceoryx2 configuration could not be made.
    #[error(transparent)]
    Ipc(#[from] IpcError),
    /// The viewer's node name is not one iceoryx2 takes.
    #[error("bad node name")]
    NodeName(#[source] SemanticStringError),
    /// The viewer's iceoryx2 node could not be created.
    #[error("cannot create the viewer's iceoryx2 node")]
    Node(#[source] NodeCreationFailure),
    /// The world's telemetry service did not open in time (or the run ended first).
    #[error("run {run}")]
    Telemetry {
        run: String,
        #[source]
        source: IpcError,
    },
    /// As many viewers as the telemetry service takes watch the run already.
    #[error(
        "run {run} has {most} viewers already, the most that can watch a run at once: \
         quit one of them and try again"
    )]
    TooManyViewers { run: String, most: usize },
    /// The subscriber to the world's telemetry could not be created.
    #[error("run {run}: cannot subscribe to its telemetry ({most} viewers at most)")]
    Subscribe {
        run: String,
        most: usize,
        #[source]
        source: SubscriberCreateError,
    },
}

pub type Result<T> = std::result::Result<T, ViewError>;
