//! The `swarm` command: a thin shell over `swarm-tools`.

use clap::Parser;
use std::process::ExitCode;
use swarm_tools::cli::{Cli, Command, Mode, RunArgs};
use swarm_tools::error::Result;
use swarm_tools::{bench, engine, resolve, rundir, signals};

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
    let cfg = resolve::resolve(&args.cfg, &extra)?;
    if !args.in_process {
        return Err(swarm_tools::error::SwarmError::BadInput(
            "the multi-process emulator is not built yet; add --in-process to run the in-process engine".into(),
        ));
    }
    // Pre-flight: an impossible start is bad input, found before any file is written.
    swarm_world::init::initial_state(&cfg)?;
    signals::install();
    let dir = rundir::create(args.out.as_deref(), &cfg)?;
    let summary = engine::run(&cfg, &dir)?;
    if !args.quiet {
        summary.print(&dir);
    }
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Run(a) => run(a),
        Command::Bench(a) => bench::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("swarm: {e}");
            e.exit_code()
        }
    }
}
