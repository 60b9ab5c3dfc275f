//! [`LaunchError`]: why a run could not be built, started or finished, with the kind a
//! front end acts on: bad input ([`LaunchError::is_bad_input`], exit 2 of `swarm`),
//! interrupted ([`LaunchError::is_interrupted`], 130), or a failure (1). A variant says
//! what the launch layer was doing; its source, when there is one, says why. Also
//! [`AgentCmdError`], a wrong `--agent-cmd` argument.
//! Not for: the exit codes themselves (the `swarm` command's, see `swarm-tools`).

use std::path::PathBuf;

/// Why a run could not be built, started or finished.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum LaunchError {
    /// The run directory given already holds a run (bad input).
    #[error("{} already holds a run; choose another --out or remove it", .0.display())]
    RunDirTaken(PathBuf),
    /// The run directory cannot be created (bad input: the path the user gave).
    #[error("cannot create run directory {}", .dir.display())]
    CreateDir {
        dir: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A file an earlier run left in the `--out` directory cannot be removed (bad input:
    /// the path the user gave).
    #[error("cannot remove {} that an earlier run left there", .path.display())]
    RemoveStale {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// `config.toml` cannot be written into the run directory.
    #[error("cannot write {}/config.toml", .dir.display())]
    WriteConfig {
        dir: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// `events.log` cannot be opened.
    #[error("cannot open {}", .path.display())]
    OpenEvents {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The run directory's absolute path cannot be found (the processes need it).
    #[error("cannot resolve {}", .dir.display())]
    ResolveDir {
        dir: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The executable to re-execute in the roles of a run cannot be found.
    #[error("cannot find my own executable")]
    OwnExecutable(#[source] std::io::Error),
    /// The world process cannot be started.
    #[error("cannot start the world process")]
    SpawnWorld(#[source] std::io::Error),
    /// An agent process cannot be started (`agent` names it, and its program if external).
    #[error("cannot start {agent} (process or file-descriptor limit?)")]
    SpawnAgent {
        agent: String,
        #[source]
        source: std::io::Error,
    },
    /// The thread of a started run cannot be made.
    #[error("cannot start the thread of the run")]
    SpawnThread(#[source] std::io::Error),
    /// What only a multi-process run can do was asked of an in-process one (bad input).
    #[error("{0} needs processes: the in-process engine runs our controllers in this one process")]
    ProcessesOnly(&'static str),
    /// The world did not report its services created in time.
    #[error("the world did not create its services within 60 s")]
    WorldNotReady,
    /// The world process ended before it had created its services (`how` it ended).
    #[error("the world process ended before it was ready ({how})")]
    WorldEndedEarly { how: String },
    /// The world process died during the run; what it recorded is kept in `dir`.
    #[error("the world process died ({how}); what it recorded so far is in {}", .dir.display())]
    WorldDied { how: String, dir: PathBuf },
    /// The world reported a failure of its own on its control line.
    #[error("the world failed: {0}")]
    WorldFailed(String),
    /// Agents did not join within the join timeout: how many, which (the first 20), and
    /// why each did not, as the supervisor saw it (one line each).
    #[error("{missing} of {agents} agents did not join within {waited_s:.0} s: agents {ids}; see their errors above\n  {why}")]
    NotJoined {
        missing: usize,
        agents: u32,
        waited_s: f64,
        ids: String,
        why: String,
    },
    /// An agent kept dying before the run started: `times` exits of its processes, of
    /// which `restarts` were restarted (`last`: how its last process ended).
    #[error("{agent} died {times} times ({restarts} restarts) before the run started (the last: {last}); see its errors above")]
    AgentKeepsDying {
        agent: String,
        times: usize,
        restarts: usize,
        last: String,
    },
    /// The in-process engine cannot run this clock mode (bad input).
    #[error("clock.mode = \"{0}\" needs the multi-process emulator: the in-process engine runs in simulated time only (clock.mode = \"lockstep\")")]
    NeedsProcesses(&'static str),
    /// An `--agent-cmd` is wrong (bad input).
    #[error(transparent)]
    AgentCmd(#[from] AgentCmdError),
    /// The world cannot start from this configuration (bad input).
    #[error(transparent)]
    Init(#[from] swarm_world::InitError),
    /// Shared memory or the run's identity (bad input when the namespace is).
    #[error(transparent)]
    Ipc(#[from] swarm_ipc::IpcError),
    /// The recorder of the in-process engine failed.
    #[error(transparent)]
    Record(#[from] swarm_world::RecordError),
    /// The in-process world loop failed.
    #[error(transparent)]
    Loop(#[from] swarm_world::driver::LoopError<std::convert::Infallible>),
    /// `summary.json` cannot be written.
    #[error(transparent)]
    RunDir(#[from] swarm_rundir::RunDirError),
    /// A `--remote` id list is wrong (bad input).
    #[error("--remote {spec:?}: {problem}")]
    RemoteIds { spec: String, problem: Problem },
    /// The `--listen` endpoint is not one (bad input).
    #[error("--listen")]
    Listen(#[source] swarm_ipc::EndpointError),
    /// The `--token-file` cannot be read, or resolved (bad input: the path the user gave).
    #[error("--token-file {}", .path.display())]
    TokenFile {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The `--token-file` holds no token (bad input).
    #[error("--token-file {}: the file is empty; put the run's token on its first line", .0.display())]
    EmptyToken(PathBuf),
    /// The zenoh configuration file (`--zenoh-config`) cannot be found (bad input).
    #[error("--zenoh-config {}", .path.display())]
    ZenohConfigFile {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// Remote agents with what they cannot go with (bad input): `what` says what, and
    /// what to do.
    #[error("--remote {0}")]
    RemoteWith(String),
    /// The run's token cannot be written into the run directory.
    #[error("cannot write the run's token to {}", .path.display())]
    WriteToken {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The bridge of the remote agents cannot be started.
    #[error("cannot start the bridge of the remote agents")]
    SpawnBridge(#[source] std::io::Error),
    /// The bridge of the remote agents died during the run: a world failure.
    #[error("the bridge of the remote agents died ({how}); what the world recorded so far is in {}", .dir.display())]
    BridgeDied { how: String, dir: PathBuf },
    /// Stopped by SIGINT/SIGTERM or by an [`Interrupt`](crate::Interrupt) before the run
    /// had a summary.
    #[error("interrupted")]
    Interrupted,
}

impl LaunchError {
    /// Whether the user's input is wrong (a front end's exit 2): found before anything
    /// runs.
    pub fn is_bad_input(&self) -> bool {
        match self {
            LaunchError::RunDirTaken(_)
            | LaunchError::CreateDir { .. }
            | LaunchError::RemoveStale { .. }
            | LaunchError::NeedsProcesses(_)
            | LaunchError::ProcessesOnly(_)
            | LaunchError::AgentCmd(_)
            | LaunchError::RemoteIds { .. }
            | LaunchError::Listen(_)
            | LaunchError::TokenFile { .. }
            | LaunchError::EmptyToken(_)
            | LaunchError::ZenohConfigFile { .. }
            | LaunchError::RemoteWith(_)
            | LaunchError::Init(_) => true,
            LaunchError::Ipc(e) => e.is_bad_input(),
            _ => false,
        }
    }

    /// Whether the run was interrupted (a front end's exit 130).
    pub fn is_interrupted(&self) -> bool {
        matches!(self, LaunchError::Interrupted)
    }
}

/// An `--agent-cmd` argument that is wrong: the argument, and what is wrong with it
/// (bad input, found before the run).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("--agent-cmd {spec:?}: {problem}")]
pub struct AgentCmdError {
    /// The argument as given.
    pub spec: String,
    /// What is wrong with it.
    pub problem: Problem,
}

/// What is wrong with an `--agent-cmd` argument.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Problem {
    /// `IDS=` with nothing after it.
    #[error("the command is empty; give 'CMD' or 'IDS=CMD', e.g. '0-2=python3 my_agent.py'")]
    Empty,
    /// Two commands without ids.
    #[error(
        "a second command for every agent; give one 'CMD' and name the others' ids ('IDS=CMD')"
    )]
    SecondDefault,
    /// One id in two lists.
    #[error("agent {0} already has a command; name each agent once")]
    NamedTwice(u32),
    /// A word of an id list that is no id.
    #[error("{text:?} is not an agent id (agents are 0..{agents}; write ids and ranges like 3, 0-2 or 0,4,7-9)")]
    NotAnId { text: String, agents: u32 },
    /// A range whose end is below its start.
    #[error("the range {lo}-{hi} is empty (agents are 0..{agents}; write ids and ranges like 3, 0-2 or 0,4,7-9)")]
    EmptyRange { lo: u32, hi: u32, agents: u32 },
    /// An id not below the number of agents.
    #[error("no agent {id} (agents are 0..{agents}; write ids and ranges like 3, 0-2 or 0,4,7-9)")]
    NoSuchAgent { id: u32, agents: u32 },
    /// The program of a simple command, given as a path, cannot be run.
    #[error("the program {0} does not exist or is not executable (a path is relative to this directory)")]
    NotExecutable(String),
    /// The program of a simple command is not found in `PATH`.
    #[error("the program {0} is not in PATH")]
    NotInPath(String),
    /// A command of variable assignments only (`FOO=1`): no program to start.
    #[error("the command {0} only sets variables; give the program after them, e.g. 'FOO=1 python3 my_agent.py'")]
    OnlyAssignments(String),
}

pub type Result<T> = std::result::Result<T, LaunchError>;
