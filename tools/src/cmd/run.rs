//! `swarm run`: one experiment into a run directory, in-process (`--in-process`, the
//! reference engine) or as processes under the supervisor, ending with its summary.
//! It is one front end of `swarm-launch`: its options become a `Launch`.
//! Not for: running it or its files (see `swarm-launch`).

use crate::config_args::ConfigArgs;
use crate::error::{Result, SwarmError};
use clap::{Args, ValueEnum};
use std::path::PathBuf;
use swarm_ipc::signals;
use swarm_launch::{AgentCmds, Launch, ProgressLine, RemoteAgents};
use swarm_model::Config;

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum OnOff {
    On,
    Off,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Mode {
    Lockstep,
    Realtime,
    Free,
}

#[derive(Debug, Args)]
pub struct RunArgs {
    #[command(flatten)]
    pub cfg: ConfigArgs,
    /// Time model (same as --set clock.mode=...).
    #[arg(long, value_enum)]
    pub mode: Option<Mode>,
    /// Run world and controllers in this one process (the reference engine).
    #[arg(long)]
    pub in_process: bool,
    /// Run directory (default runs/<timestamp>-<scenario>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Restart agent processes that die (multi-process runs).
    #[arg(long, value_enum, default_value = "on")]
    pub restart: OnOff,
    /// When the world process dies, restart it and every agent from the last resume
    /// point (`resume.json`) instead of stopping the run (multi-process runs).
    #[arg(long)]
    pub world_restart: bool,
    /// Start CMD (a shell command line) as the agent process of every robot, or with
    /// IDS=CMD of the robots IDS (3, 0-2, 0,4,7-9), the others running ours; repeatable.
    /// CMD gets `--run-dir DIR --run-id ID --id N --world-pid PID` appended and the same
    /// in SWARM_* variables; it must speak docs/AGENT_PROTOCOL.md. Example (a venv with
    /// examples/python/requirements.txt in .venv):
    /// --agent-cmd '0-2=.venv/bin/python examples/python/flocking_agent.py'.
    #[arg(long = "agent-cmd", value_name = "[IDS=]CMD")]
    pub agent_cmd: Vec<String>,
    /// Agents that run on other machines, over zenoh: `all`, or ids and ranges as for
    /// --agent-cmd (3, 0-2, 0,4,7-9). They are not started here: the run prints the
    /// `swarm agent --connect …` line of each and waits for their hellos (any mode).
    #[arg(long, value_name = "IDS")]
    pub remote: Option<String>,
    /// The zenoh endpoint the remote agents connect to (tcp/HOST:PORT; the default
    /// reaches nothing beyond this machine).
    #[arg(long, value_name = "ENDPOINT", default_value = swarm_ipc::DEFAULT_LISTEN)]
    pub listen: String,
    /// The run's token for --remote, from this file (its first line), instead of a
    /// fresh one written to the run directory's remote.token (mode 0600).
    #[arg(long, value_name = "FILE")]
    pub token_file: Option<PathBuf>,
    /// For --remote: a zenoh configuration file (JSON5) the bridge's session starts
    /// from, for what zenoh can do beyond a tcp endpoint (routers, scouting...); the run
    /// sets the mode (peer) and the listen endpoint (--listen) on top of it.
    #[arg(long, value_name = "FILE")]
    pub zenoh_config: Option<PathBuf>,
    /// (testing) Start this agent as a hostile process that also sends malformed commands.
    #[arg(long, hide = true)]
    pub hostile: Vec<u32>,
    /// Print nothing but errors.
    #[arg(long, short)]
    pub quiet: bool,
}

/// `swarm run`: the configuration and its checks, the run directory, the run, the
/// summary. Bad input (exit 2) is found before any file is written.
pub fn run(args: &RunArgs) -> Result<()> {
    let (cfg, cmds) = config(args)?;
    let remote = remote(args, &cfg)?;
    if let Some(w) = swarm_launch::steady_after_warning(&cfg).filter(|_| !args.quiet) {
        eprintln!("swarm: {w}");
    }
    signals::install();
    let mut progress = ProgressLine::new(cfg.duration, !args.quiet);
    let mut l = launch(args, cfg, cmds);
    if let Some(r) = remote {
        l = l.remote(r);
    }
    let finished = l.run(&mut progress)?;
    if finished.interrupted {
        return Err(SwarmError::Interrupted);
    }
    progress.finish();
    if !args.quiet {
        swarm_launch::print_summary(&finished.summary, &finished.dir);
    }
    Ok(())
}

/// The run's configuration, with `--mode` applied, and its external agent programs,
/// checked against the other options and against an impossible start.
fn config(args: &RunArgs) -> Result<(Config, AgentCmds)> {
    let mut extra = Vec::new();
    if let Some(m) = args.mode {
        let name = match m {
            Mode::Lockstep => "lockstep",
            Mode::Realtime => "realtime",
            Mode::Free => "free",
        };
        extra.push(format!("clock.mode={name}"));
    }
    let cfg = args.cfg.resolve(&extra)?;
    let cmds = check(
        &cfg,
        &args.agent_cmd,
        &args.hostile,
        args.in_process,
        args.world_restart,
    )?;
    Ok((cfg, cmds))
}

/// The checks of `swarm run` of a resolved configuration against its options (the
/// `--agent-cmd` programs, `--hostile` agents, `--in-process`, `--world-restart`) and
/// against an impossible start, all bad input found before any file is written; gives
/// the external agent programs. Also for a front end of its own (the Python package).
pub fn check(
    cfg: &Config,
    agent_cmd: &[String],
    hostile: &[u32],
    in_process: bool,
    world_restart: bool,
) -> Result<AgentCmds> {
    if let Some(&bad) = hostile.iter().find(|&&h| h >= cfg.agents) {
        return Err(SwarmError::BadInput(format!(
            "--hostile {bad}: no such agent (agents are 0..{})",
            cfg.agents
        )));
    }
    let cmds = AgentCmds::parse(agent_cmd, cfg.agents)?;
    if let Some(&both) = hostile.iter().find(|&&h| cmds.for_agent(h).is_some()) {
        return Err(SwarmError::BadInput(format!(
            "--hostile {both}: that agent runs an --agent-cmd program; only our own agents can be made hostile"
        )));
    }
    if in_process && !cmds.is_empty() {
        return Err(SwarmError::BadInput(
            "--agent-cmd starts agent processes: drop --in-process (the in-process engine runs our controllers only)".into(),
        ));
    }
    if in_process && world_restart {
        return Err(SwarmError::BadInput(
            "--world-restart restarts a world process: drop --in-process (one process has no world to restart)".into(),
        ));
    }
    if in_process {
        swarm_launch::check_in_process(cfg)
            .map_err(|e| SwarmError::BadInput(format!("{e}; drop --in-process")))?;
    }
    if !in_process {
        swarm_ipc::limits::sense_slice_override()?;
    }
    // Pre-flight: an impossible start is bad input, found before any file is written.
    swarm_world::initial_state(cfg)?;
    Ok(cmds)
}

/// The remote agents of `--remote`, `--listen` and `--token-file`, checked (the rest of
/// their checks, against the mode and the other agents, are the launch's).
fn remote(args: &RunArgs, cfg: &Config) -> Result<Option<RemoteAgents>> {
    let Some(ids) = &args.remote else {
        if args.listen != swarm_ipc::DEFAULT_LISTEN || args.token_file.is_some() {
            return Err(SwarmError::bad(
                "--listen and --token-file are for remote agents: add --remote IDS (e.g. --remote 0-2 or --remote all)",
            ));
        }
        if args.zenoh_config.is_some() {
            return Err(SwarmError::bad(
                "--zenoh-config is for remote agents: add --remote IDS (e.g. --remote 0-2 or --remote all)",
            ));
        }
        return Ok(None);
    };
    if !cfg!(feature = "remote") {
        return Err(SwarmError::bad(
            "--remote: this swarm was built without remote agents (the `remote` feature of swarm-tools, on by default); rebuild without --no-default-features",
        ));
    }
    if args.in_process {
        return Err(SwarmError::bad(
            "--remote starts agents on other machines: drop --in-process (the in-process engine runs every controller in this one process)",
        ));
    }
    let mut r = RemoteAgents::parse(ids, cfg.agents, &args.listen, args.token_file.as_deref())?;
    if let Some(f) = &args.zenoh_config {
        r = r.with_zenoh_config(f)?;
        check_zenoh_config(f)?;
    }
    Ok(Some(r))
}

/// A zenoh configuration file zenoh refuses is bad input, found before the run starts
/// (the bridge would refuse it only once the world is up).
#[cfg(feature = "remote")]
fn check_zenoh_config(path: &std::path::Path) -> Result<()> {
    swarm_remote::read_zenoh_config(path)
        .map(|_| ())
        .map_err(|e| SwarmError::BadInput(format!("--zenoh-config: {}", swarm_ipc::chain(&e))))
}

#[cfg(not(feature = "remote"))]
fn check_zenoh_config(_: &std::path::Path) -> Result<()> {
    Ok(())
}

/// The run of the experiment: by the in-process engine or as processes (in the
/// configuration's clock mode), with the external agent programs `cmds`.
fn launch(args: &RunArgs, cfg: Config, cmds: AgentCmds) -> Launch {
    let mode = if args.in_process {
        swarm_launch::Mode::InProcess
    } else {
        swarm_launch::Mode::processes(cfg.clock.mode)
    };
    let mut l = Launch::new(cfg, mode)
        .restart(args.restart == OnOff::On)
        .hostile(args.hostile.clone())
        .world_restart(args.world_restart)
        .agent_cmds(cmds);
    if let Some(out) = &args.out {
        l = l.out(out);
    }
    l
}
