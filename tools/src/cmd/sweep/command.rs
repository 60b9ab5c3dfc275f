//! `swarm sweep` as a run of named stages: plan, prepare the directory, execute,
//! write the results, report.
//! Not for: the stages themselves (see `plan`, `sweep_dir`, `execute`, `results`).

use super::args::SweepArgs;
use super::execute::{execute, Execution, Outcome};
use super::list::list;
use super::plan::{plan, Plan};
use super::results::write_results;
use super::sweep_dir::prepare_dir;
use crate::error::{Result, SwarmError};
use anyhow::anyhow;
use std::path::PathBuf;
use std::time::Instant;
use swarm_ipc::signals;
use swarm_launch::Interrupt;

/// Runs the sweep (see the module documentation). Exit codes: 2 for a bad grid, bad
/// values or a `--out` holding another sweep (found before anything runs), 1 when any
/// run failed (after all others ran), 130 on Ctrl-C (after writing the CSVs of the runs
/// that finished).
pub fn run(args: &SweepArgs) -> Result<()> {
    signals::install();
    run_with(args, &Interrupt::new()).map(|_| ())
}

/// Runs the sweep as [`run`] does, without installing the SIGINT handler: it stops as at
/// Ctrl-C when `stop` is set (or SIGINT arrives, once a handler is installed), for a
/// front end of its own (the Python package). Gives the sweep directory.
pub fn run_with(args: &SweepArgs, stop: &Interrupt) -> Result<PathBuf> {
    let started = Instant::now();
    let plan = plan(args)?;
    prepare_dir(&plan.dir, &plan.file)?;
    if args.list {
        list(&plan, args)?;
        return Ok(plan.dir);
    }
    let done = execute(&plan, args, stop);
    // A part of a sharded sweep leaves the tables to the merge: another part may be
    // writing runs into the same directory right now.
    if args.shard.is_none() {
        write_results(&plan, &done.outcomes)?;
    }
    report(args, &plan, &done, started)?;
    Ok(plan.dir)
}

/// Says what ran (unless `--quiet`), and ends as the runs did: interrupted, failed or
/// done.
fn report(args: &SweepArgs, plan: &Plan, done: &Execution, started: Instant) -> Result<()> {
    let (dir, outcomes) = (&plan.dir, &done.outcomes);
    let (skipped, failed) = (done.skipped, done.failed);
    let mine = || done.mine.iter().map(|&i| &outcomes[i]);
    let ran = mine().filter(|o| o.is_some()).count() - skipped;
    let ran = ran
        - mine()
            .filter(|o| matches!(o, Some(Outcome::Interrupted)))
            .count();
    let not_run = done.mine.len() - skipped - ran;
    let interrupted = not_run > 0;
    if !args.quiet {
        let stop = if interrupted {
            format!(", interrupted with {not_run} not run (rerun the same command to resume)")
        } else {
            String::new()
        };
        let wall = started.elapsed().as_secs_f64();
        match args.shard {
            None => println!(
                "sweep of {} runs: {ran} run, {skipped} skipped (already completed), {failed} failed{stop}, in {wall:.1} s wall; results in {} and {}",
                plan.runs.len(),
                dir.join(swarm_rundir::files::SWEEP_CSV).display(),
                dir.join(swarm_rundir::files::SWEEP_SUMMARY_CSV).display()
            ),
            Some(s) => println!(
                "part {s} of a sweep of {} runs: {} runs in this part: {ran} run, {skipped} skipped (already completed), {failed} failed{stop}, in {wall:.1} s wall; when every part is done, the same command without --shard writes {} and {}",
                plan.runs.len(),
                done.mine.len(),
                dir.join(swarm_rundir::files::SWEEP_CSV).display(),
                dir.join(swarm_rundir::files::SWEEP_SUMMARY_CSV).display()
            ),
        }
    }
    if interrupted {
        return Err(SwarmError::Interrupted);
    }
    if failed > 0 {
        return Err(SwarmError::Failed(anyhow!(
            "{failed} of {} runs failed (see {})",
            done.mine.len(),
            if args.shard.is_some() {
                "the stderr above and the runs' stderr.log".to_string()
            } else {
                dir.join(swarm_rundir::files::SWEEP_CSV)
                    .display()
                    .to_string()
            }
        )));
    }
    Ok(())
}
