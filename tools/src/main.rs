//! The `swarm` command: a thin shell over `swarm-tools`.

use clap::Parser;
use std::process::ExitCode;
use swarm_tools::cli::{Cli, Command, Mode, OnOff, RunArgs};
use swarm_tools::error::{Result, SwarmError};
use swarm_tools::launch::{engine, supervisor};
use swarm_tools::{bench, rundir, signals};

fn run(args: &RunArgs) -> Result<()> {
    let mut extra = Vec::new();
    if let Some(m) = args.mode {
        extra.push(format!(
            "clock.mode={}",
            if m == Mode::Lockstep {
                "lockstep"
            } else {
                "realtime"
            }
        ));
    }
    let cfg = args.cfg.resolve(&extra)?;
    if let Some(&bad) = args.hostile.iter().find(|&&h| h >= cfg.agents) {
        return Err(SwarmError::BadInput(format!(
            "--hostile {bad}: no such agent (agents are 0..{})",
            cfg.agents
        )));
    }
    if args.in_process && args.world_restart {
        return Err(SwarmError::BadInput(
            "--world-restart restarts a world process: drop --in-process (one process has no world to restart)".into(),
        ));
    }
    if args.in_process {
        engine::check_in_process(&cfg)
            .map_err(|e| SwarmError::BadInput(format!("{e}; drop --in-process")))?;
    }
    // Pre-flight: an impossible start is bad input, found before any file is written.
    swarm_world::init::initial_state(&cfg)?;
    signals::install();
    let dir = rundir::create(args.out.as_deref(), &cfg)?;
    let summary = if args.in_process {
        engine::run(&cfg, &dir)?
    } else {
        let opts = supervisor::Options {
            restart: args.restart == OnOff::On,
            hostile: args.hostile.clone(),
            quiet: args.quiet,
            world_restart: args.world_restart,
        };
        supervisor::run(&cfg, &dir, &opts)?
    };
    if !args.quiet {
        summary.print(&dir);
    }
    Ok(())
}

fn clean() -> Result<()> {
    let ns = swarm_common::ipc::namespace().map_err(SwarmError::BadInput)?;
    let (runs, files) = supervisor::clean_stale(&ns)
        .map_err(|e| anyhow::anyhow!("cannot remove stale iceoryx2 files: {e}"))?;
    println!("removed {files} stale iceoryx2 file(s) of {runs} dead run(s) in namespace {ns:?}");
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    if !matches!(
        cli.command,
        Command::World { .. } | Command::Agent { .. } | Command::Hog
    ) {
        // A user's command piped into `head` ends quietly, as Unix tools do, instead of
        // panicking on a closed stdout. (The world keeps Rust's default: a write to a
        // closed control line fails, and it notices its supervisor's end on stdin.)
        // SAFETY: restoring the default disposition of a signal.
        unsafe { libc::signal(libc::SIGPIPE, libc::SIG_DFL) };
    }
    let result = match &cli.command {
        Command::Run(a) => run(a),
        Command::Sweep(a) => {
            signals::install();
            swarm_tools::sweep::run(a)
        }
        Command::Plot(a) => swarm_tools::plot::run(a),
        Command::Bench(a) => bench::run(a),
        Command::View(a) => swarm_tools::view::run(a),
        Command::Soak(a) => swarm_tools::soak::run(a),
        Command::Clean => clean(),
        Command::Hog => swarm_tools::soak::hog(),
        Command::World { args } => match swarm_world::process::WorldArgs::parse(args) {
            Ok(a) => return ExitCode::from(swarm_world::process::main(a) as u8),
            Err(e) => Err(SwarmError::BadInput(e)),
        },
        Command::Agent { args } => match swarm_agent::process::AgentArgs::parse(args) {
            Ok(a) => return ExitCode::from(swarm_agent::process::main(a) as u8),
            Err(e) => Err(SwarmError::BadInput(e)),
        },
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("swarm: {e}");
            e.exit_code()
        }
    }
}
