//! `swarm sweep` as a run of named stages: plan, prepare the directory, execute,
//! write the results, report.
//! Not for: the stages themselves (see `plan`, `sweep_dir`, `execute`, `results`).

use super::args::SweepArgs;
use super::execute::{execute, Execution, Outcome};
use super::plan::{plan, Plan};
use super::results::write_results;
use super::sweep_dir::prepare_dir;
use crate::error::{Result, SwarmError};
use anyhow::anyhow;
use std::time::Instant;
use swarm_ipc::signals;

/// Runs the sweep (see the module documentation). Exit codes: 2 for a bad grid, bad
/// values or a `--out` holding another sweep (found before anything runs), 1 when any
/// run failed (after all others ran), 130 on Ctrl-C (after writing the CSVs of the runs
/// that finished).
pub fn run(args: &SweepArgs) -> Result<()> {
    signals::install();
    let started = Instant::now();
    let plan = plan(args)?;
    prepare_dir(&plan.dir, &plan.file)?;
    let done = execute(&plan, args);
    write_results(&plan, &done.outcomes)?;
    report(args, &plan, &done, started)
}

/// Says what ran (unless `--quiet`), and ends as the runs did: interrupted, failed or
/// done.
fn report(args: &SweepArgs, plan: &Plan, done: &Execution, started: Instant) -> Result<()> {
    let (runs, dir, outcomes) = (&plan.runs, &plan.dir, &done.outcomes);
    let (skipped, failed) = (done.skipped, done.failed);
    let ran = outcomes.iter().filter(|o| o.is_some()).count() - skipped;
    let ran = ran
        - outcomes
            .iter()
            .filter(|o| matches!(o, Some(Outcome::Interrupted)))
            .count();
    let not_run = runs.len() - skipped - ran;
    let interrupted = not_run > 0;
    if !args.quiet {
        let stop = if interrupted {
            format!(", interrupted with {not_run} not run (rerun the same command to resume)")
        } else {
            String::new()
        };
        println!(
            "sweep of {} runs: {ran} run, {skipped} skipped (already completed), {failed} failed{stop}, in {:.1} s wall; results in {} and {}",
            runs.len(),
            started.elapsed().as_secs_f64(),
            dir.join(swarm_rundir::files::SWEEP_CSV).display(),
            dir.join(swarm_rundir::files::SWEEP_SUMMARY_CSV).display()
        );
    }
    if interrupted {
        return Err(SwarmError::Interrupted);
    }
    if failed > 0 {
        return Err(SwarmError::Failed(anyhow!(
            "{failed} of {} runs failed (see {})",
            runs.len(),
            dir.join(swarm_rundir::files::SWEEP_CSV).display()
        )));
    }
    Ok(())
}
