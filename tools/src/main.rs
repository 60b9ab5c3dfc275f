//! The `swarm` command: parses the command line (docs/DESIGN.md §6) and hands each subcommand
//! to its entry point in `swarm_tools::cmd`, one module per subcommand, then turns the
//! outcome into the exit code (0, 1 failed, 2 bad input, 130 interrupted). Also the
//! hidden roles that a multi-process run re-executes this executable in.
//! Not for: what a command does (see `swarm_tools::cmd`).

use clap::{CommandFactory, Parser, Subcommand};
use std::process::ExitCode;
use swarm_tools::cmd::{bench, clean, export, manual, plot, run, soak, sweep, view};
use swarm_tools::Result;

#[derive(Debug, Parser)]
#[command(
    name = "swarm",
    version,
    about = "Emulator of a flock of autonomous flying robots (Virágh et al. 2014)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// Say more, in every process of a run and in iceoryx2: -v info, -vv debug, -vvv
    /// trace (every tick; for small runs), on stderr. The same as SWARM_LOG=info|debug|trace.
    #[arg(short = 'v', long = "verbose", action = clap::ArgAction::Count, global = true)]
    verbose: u8,
}

/// The subcommands: their doc comments are the help's list of commands.
#[derive(Debug, Subcommand)]
enum Command {
    /// Run one experiment and write its run directory.
    Run(run::RunArgs),
    /// Run a grid of experiments over config keys and seeds.
    Sweep(sweep::SweepArgs),
    /// Plot a run or a sweep directory (PNG and SVG).
    Plot(plot::PlotArgs),
    /// Write a run's or a sweep's results as Parquet (beside the CSVs, or into --out).
    Export(export::ExportArgs),
    /// Measure the engine's speed (see docs/PERFORMANCE.md).
    Bench(bench::BenchArgs),
    /// Watch a running flock (read-only), or replay a recorded run directory, in the terminal.
    View(view::ViewArgs),
    /// A realtime run that samples its health, injects faults and gives a verdict.
    Soak(soak::SoakArgs),
    /// Remove the iceoryx2 files of runs whose supervisor is gone.
    Clean,
    /// Print the shell completion script (bash, zsh, fish, elvish, powershell), e.g.
    /// `swarm completions bash > ~/.local/share/bash-completion/completions/swarm`.
    Completions {
        #[arg(value_enum)]
        shell: manual::Shell,
    },
    /// Print the manual page (roff), or write one per command with --out DIR.
    Man(manual::ManArgs),
    /// (internal) The source id of this build, which the integration tests check.
    #[command(hide = true)]
    SourceId,
    /// (internal) A busy process competing for a core (`swarm soak --hog`).
    #[command(hide = true)]
    Hog,
    /// (internal) Take the world role of a run.
    #[command(hide = true)]
    World {
        #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
        args: Vec<String>,
    },
    /// (internal) Take an agent role of a run; with --connect, our agent on another
    /// machine (`swarm agent --connect tcp/HOST:PORT --run RUN --id K --token-file F`,
    /// the line `swarm run --remote` prints).
    #[command(hide = true)]
    Agent {
        #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
        args: Vec<String>,
    },
    /// (internal) Take the bridge role of a run with remote agents.
    #[command(hide = true)]
    Bridge {
        #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
        args: Vec<String>,
    },
}

fn main() -> ExitCode {
    // A run starts this executable once per agent: the roles skip building the whole
    // command-line parser of every subcommand, which cost each agent process about a
    // tenth of its start-up (docs/PERFORMANCE.md, "Start-up").
    if let Some((role, args)) = swarm_tools::role_args(std::env::args_os()) {
        return ExitCode::from(swarm_tools::role_main(&role, &args) as u8);
    }
    let cli = Cli::parse();
    if !matches!(
        cli.command,
        Command::World { .. }
            | Command::Agent { .. }
            | Command::Bridge { .. }
            | Command::Hog
            | Command::SourceId
    ) {
        // A user's command piped into `head` ends quietly, as Unix tools do, instead of
        // panicking on a closed stdout. (The world keeps Rust's default: a write to a
        // closed control line fails, and it notices its supervisor's end on stdin.)
        swarm_ipc::sys::default_signal(swarm_ipc::sys::SIGPIPE);
        if let Err(e) = swarm_tools::log_setup(cli.verbose) {
            return exit(Err(e));
        }
    }
    let result = match &cli.command {
        Command::Run(a) => run::run(a),
        Command::Sweep(a) => sweep::run(a),
        Command::Plot(a) => plot::run(a),
        Command::Export(a) => export::run(a),
        Command::Bench(a) => bench::run(a),
        Command::View(a) => view::run(a),
        Command::Soak(a) => soak::run(a),
        Command::Clean => clean::run(),
        Command::Completions { shell } => manual::completions(*shell, Cli::command()),
        Command::Man(a) => manual::man(a, Cli::command()),
        Command::Hog => soak::hog(),
        Command::SourceId => {
            println!("{}", env!("SWARM_SOURCE_ID"));
            Ok(())
        }
        Command::World { args } => {
            return ExitCode::from(swarm_tools::role_main("world", args) as u8)
        }
        Command::Agent { args } => {
            return ExitCode::from(swarm_tools::role_main("agent", args) as u8)
        }
        Command::Bridge { args } => {
            return ExitCode::from(swarm_tools::role_main("bridge", args) as u8)
        }
    };
    exit(result)
}

/// The exit of a command: 0, or its error on stderr as one line (`swarm: <what>: …:
/// caused by <root>`) and its exit code.
fn exit(result: Result<()>) -> ExitCode {
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("swarm: {}", e.message());
            e.exit_code()
        }
    }
}
