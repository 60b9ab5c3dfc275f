//! Executing a sweep: every run that has not completed before, `--jobs` at a time
//! (in-process by the engine on worker threads, or as `swarm run` children with
//! `--processes`), each into a fresh run directory, with a progress bar and Ctrl-C
//! passed on. Fresh and earlier runs are both read back from their `summary.json`.
//! Not for: what to run (see `plan`) or the result CSVs (see `results`).

use super::args::SweepArgs;
use super::plan::{Plan, RunSpec};
use crate::error::SwarmError;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::path::Path;
use std::process::{Command, ExitStatus, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::{Duration, Instant};
use swarm_launch::{Interrupt, Launch, Mode};
use swarm_rundir::Summary;

/// How one run ended.
#[derive(Debug, Clone)]
pub(super) enum Outcome {
    Completed(Box<Summary>),
    /// The error, and the wall time of the attempt.
    Failed(String, f64),
    /// Stopped by Ctrl-C: left out of the CSVs, run again on resume.
    Interrupted,
}

/// How the runs of a sweep went.
pub(super) struct Execution {
    /// Per run of the plan, in its order; `None`: not run (interrupted before, or in
    /// another `--shard` and not completed yet).
    pub(super) outcomes: Vec<Option<Outcome>>,
    /// The runs this invocation is for, in plan order: all, or those of its `--shard`.
    pub(super) mine: Vec<usize>,
    /// Runs that had completed before, and were not run again.
    pub(super) skipped: usize,
    /// Runs that failed now.
    pub(super) failed: usize,
}

/// Runs every run of `plan` (of its `--shard`) that has not completed before, `--jobs`
/// at a time, until all are done or Ctrl-C; failures are reported on stderr as they
/// come.
pub(super) fn execute(plan: &Plan, args: &SweepArgs, stop: &Interrupt) -> Execution {
    let (runs, dir) = (&plan.runs, &plan.dir);
    let mut outcomes = completed_before(plan);
    let mine = mine(plan, args);
    let skipped = mine.iter().filter(|&&i| outcomes[i].is_some()).count();
    let pending = pending(&outcomes, &mine);
    let default_jobs = if args.processes {
        1
    } else {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    };
    let jobs = args.jobs.unwrap_or(default_jobs).min(pending.len()).max(1);
    let pb = progress_bar(pending.len() as u64, args.quiet);
    let next = AtomicUsize::new(0);
    let mut failed = 0usize;
    std::thread::scope(|scope| {
        let (tx, rx) = mpsc::channel::<(usize, Outcome)>();
        for _ in 0..jobs {
            let tx = tx.clone();
            let (next, pending) = (&next, &pending);
            let processes = args.processes;
            let agent_cmd = &args.agent_cmd;
            scope.spawn(move || loop {
                if stop.is_set() {
                    break;
                }
                let Some(&i) = pending.get(next.fetch_add(1, Ordering::SeqCst)) else {
                    break;
                };
                let outcome = run_one(&runs[i], processes, agent_cmd, stop);
                if tx.send((i, outcome)).is_err() {
                    break;
                }
            });
        }
        drop(tx);
        for (i, outcome) in rx {
            if let Outcome::Failed(e, _) = &outcome {
                failed += 1;
                let name = runs[i]
                    .dir
                    .strip_prefix(dir)
                    .unwrap_or(&runs[i].dir)
                    .display()
                    .to_string();
                pb.suspend(|| eprintln!("swarm: run {name} failed: {e}"));
                pb.set_message(format!("({failed} failed)"));
            }
            if !matches!(outcome, Outcome::Interrupted) {
                pb.inc(1);
            }
            outcomes[i] = Some(outcome);
        }
    });
    pb.finish_and_clear();
    Execution {
        outcomes,
        mine,
        skipped,
        failed,
    }
}

/// Per run of the plan, its figures if it completed before.
pub(super) fn completed_before(plan: &Plan) -> Vec<Option<Outcome>> {
    plan.runs
        .iter()
        .map(|r| already_completed(r).map(|s| Outcome::Completed(Box::new(s))))
        .collect()
}

/// The runs of the plan an invocation is for: all of them, or its `--shard`'s.
pub(super) fn mine(plan: &Plan, args: &SweepArgs) -> Vec<usize> {
    (0..plan.runs.len())
        .filter(|&i| args.shard.is_none_or(|s| s.owns(i)))
        .collect()
}

/// Which of `mine` have not completed before.
pub(super) fn pending(outcomes: &[Option<Outcome>], mine: &[usize]) -> Vec<usize> {
    mine.iter()
        .copied()
        .filter(|&i| outcomes[i].is_none())
        .collect()
}

/// The figures of a run that completed earlier, if its directory says so and holds this
/// run's configuration.
pub(super) fn already_completed(run: &RunSpec) -> Option<Summary> {
    let f = read_summary(&run.dir).ok()?;
    let cfg = std::fs::read_to_string(run.dir.join(swarm_rundir::files::CONFIG)).ok()?;
    (f.status == "completed" && cfg == run.cfg.to_toml()).then_some(f)
}

/// Why one run of a sweep failed before or after its experiment: its text (with every
/// cause, see [`RunFailure::text`]) is the run's error in the result CSVs.
#[derive(Debug, thiserror::Error)]
enum RunFailure {
    /// The run's `summary.json` could not be read back (named inline, as the CSVs have
    /// always said it).
    #[error("cannot read {0}")]
    Summary(swarm_rundir::RunDirError),
    /// This executable's path, to start `swarm run` with.
    #[error("cannot find my own executable")]
    Exe(#[source] std::io::Error),
    /// The child's `stderr.log` could not be created.
    #[error("cannot create {}", path.display())]
    Log {
        path: std::path::PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// `swarm run` could not be started.
    #[error("cannot start `swarm run`")]
    Spawn(#[source] std::io::Error),
    /// `swarm run` could not be waited for.
    #[error("cannot wait for `swarm run`")]
    Wait(#[source] std::io::Error),
    /// `swarm run` failed: how it ended, and the last line of its `stderr.log`.
    #[error("`swarm run` failed ({status}): {why}")]
    Child { status: String, why: String },
}

impl RunFailure {
    /// The error and its causes, `what: why: ...`, as the result CSVs record it.
    fn text(self) -> String {
        format!("{:#}", anyhow::Error::new(self))
    }
}

/// The `summary.json` of the run in `dir`.
fn read_summary(dir: &std::path::Path) -> std::result::Result<Summary, RunFailure> {
    Summary::read(dir).map_err(RunFailure::Summary)
}

fn panic_message(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".to_string())
}

fn describe(status: ExitStatus) -> String {
    use std::os::unix::process::ExitStatusExt;
    match (status.code(), status.signal()) {
        (Some(c), _) => format!("exit code {c}"),
        (None, Some(s)) => format!("killed by signal {s}"),
        _ => format!("{status}"),
    }
}

/// The last line a failed child wrote to its `stderr.log`, without the `swarm: ` prefix.
fn last_error_line(log: &Path) -> Option<String> {
    let text = std::fs::read_to_string(log).ok()?;
    let line = text.lines().rev().find(|l| !l.trim().is_empty())?;
    Some(line.trim().trim_start_matches("swarm: ").to_string())
}

/// Runs one experiment as a multi-process `swarm run` child (its stderr goes to the run
/// directory's `stderr.log`, removed when empty); Ctrl-C is passed on to it.
fn run_child(
    run: &RunSpec,
    agent_cmd: &[String],
    stop: &Interrupt,
) -> std::result::Result<Outcome, RunFailure> {
    let exe = std::env::current_exe().map_err(RunFailure::Exe)?;
    let log_path = run.dir.join("stderr.log");
    let log = std::fs::File::create(&log_path).map_err(|source| RunFailure::Log {
        path: log_path.clone(),
        source,
    })?;
    let mut child = Command::new(exe)
        .arg("run")
        .arg(run.dir.join(swarm_rundir::files::CONFIG))
        .arg("--out")
        .arg(&run.dir)
        .arg("-q")
        .args(agent_cmd.iter().flat_map(|c| ["--agent-cmd", c.as_str()]))
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(log)
        .spawn()
        .map_err(RunFailure::Spawn)?;
    let mut told = false;
    let status = loop {
        match child.try_wait() {
            Ok(Some(s)) => break s,
            Ok(None) => {
                if stop.is_set() && !told {
                    // Our own child's pid, which we have not reaped.
                    let _ = swarm_ipc::sys::signal_process(child.id(), swarm_ipc::sys::SIGINT);
                    told = true;
                }
                std::thread::sleep(Duration::from_millis(20));
            }
            Err(e) => return Err(RunFailure::Wait(e)),
        }
    };
    if std::fs::metadata(&log_path).is_ok_and(|m| m.len() == 0) {
        let _ = std::fs::remove_file(&log_path);
    }
    if status.success() {
        return read_summary(&run.dir).map(|s| Outcome::Completed(Box::new(s)));
    }
    if stop.is_set() {
        return Ok(Outcome::Interrupted);
    }
    let why = last_error_line(&log_path).unwrap_or_else(|| "no message".to_string());
    Err(RunFailure::Child {
        status: describe(status),
        why,
    })
}

/// Runs one experiment into its (fresh) directory.
fn run_one(run: &RunSpec, processes: bool, agent_cmd: &[String], stop: &Interrupt) -> Outcome {
    let start = Instant::now();
    let failed = |e: String| Outcome::Failed(e, start.elapsed().as_secs_f64());
    if run.dir.exists() {
        if let Err(e) = std::fs::remove_dir_all(&run.dir) {
            return failed(format!(
                "cannot remove the partial run directory {}: {e}",
                run.dir.display()
            ));
        }
    }
    if processes {
        if let Err(e) = swarm_launch::create_run_dir(Some(&run.dir), &run.cfg) {
            return failed(SwarmError::from(e).to_string());
        }
        return run_child(run, agent_cmd, stop).unwrap_or_else(|e| failed(e.text()));
    }
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        Launch::new(run.cfg.clone(), Mode::InProcess)
            .out(&run.dir)
            .interrupt_with(stop.clone())
            .run(&mut ())
    }));
    match result {
        Ok(Ok(f)) if f.interrupted => Outcome::Interrupted,
        // Read back what was written, so that fresh and resumed runs give equal rows.
        Ok(Ok(_)) => read_summary(&run.dir)
            .map(|s| Outcome::Completed(Box::new(s)))
            .unwrap_or_else(|e| failed(e.text())),
        Ok(Err(e)) if e.is_interrupted() => Outcome::Interrupted,
        Ok(Err(e)) => failed(SwarmError::from(e).to_string()),
        Err(p) => failed(format!(
            "the engine panicked: {}",
            panic_message(p.as_ref())
        )),
    }
}

/// The progress bar on a terminal (hidden otherwise, or with `--quiet`).
fn progress_bar(n: u64, quiet: bool) -> ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let pb = ProgressBar::with_draw_target(Some(n), ProgressDrawTarget::stderr());
    let style = ProgressStyle::with_template(
        "{elapsed_precise} [{bar:40}] {pos}/{len} runs, ETA {eta} {msg}",
    )
    .map(|s| s.progress_chars("=> "))
    .unwrap_or_else(|_| ProgressStyle::default_bar());
    pb.set_style(style);
    pb.enable_steady_tick(Duration::from_millis(500));
    pb
}
