//! The results of a sweep: `sweep.csv` (one row per finished run) and
//! `sweep-summary.csv` (per grid point: runs, failures, mean and sample standard
//! deviation of each metric), both in grid order then seed, each written through a
//! temporary file so that a reader never sees half of it.
//! Not for: reading a run's figures (`swarm_rundir::Summary`) or plotting (see `cmd::plot`).

use super::execute::Outcome;
use super::plan::Plan;
use crate::error::{Result, SwarmError};
use std::path::Path;
use swarm_rundir::sweep::{self, runs_header, summary_header};
use swarm_rundir::METRICS;

fn opt(x: Option<f64>) -> String {
    x.map(|v| v.to_string()).unwrap_or_default()
}

/// Mean and sample standard deviation (empty with fewer than two values).
fn mean_std(xs: &[f64]) -> (Option<f64>, Option<f64>) {
    if xs.is_empty() {
        return (None, None);
    }
    let n = xs.len() as f64;
    let mean = xs.iter().sum::<f64>() / n;
    let std = (xs.len() >= 2)
        .then(|| (xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt());
    (Some(mean), std)
}

/// Writes a table through a temporary file (`swarm_rundir::sweep::write_table`).
fn write_csv(path: &Path, header: &[String], rows: &[Vec<String>]) -> Result<()> {
    sweep::write_table(path, header, rows)
        .map_err(|e| SwarmError::Failed(anyhow::anyhow!("cannot write {e}")))
}

/// Writes `sweep.csv` and `sweep-summary.csv` of `plan` from the outcomes of its runs
/// (`None`: not run).
pub(super) fn write_results(plan: &Plan, outcomes: &[Option<Outcome>]) -> Result<()> {
    let (dir, keys, points, runs) = (&plan.dir, &plan.keys, &plan.points, &plan.runs);
    let mut rows = Vec::new();
    // Per point: finished runs, failed runs, values of each metric.
    let mut per_point: Vec<(u64, u64, Vec<Vec<f64>>)> = points
        .iter()
        .map(|_| (0, 0, vec![Vec::new(); METRICS.len()]))
        .collect();
    for (run, outcome) in runs.iter().zip(outcomes) {
        let values = points[run.point].iter().map(|(_, v)| v.clone());
        let acc = &mut per_point[run.point];
        let tail: Vec<String> = match outcome {
            Some(Outcome::Completed(f)) => {
                acc.0 += 1;
                for (i, vals) in acc.2.iter_mut().enumerate() {
                    if let Some(x) = f.metric(i) {
                        vals.push(x);
                    }
                }
                vec![
                    "completed".into(),
                    String::new(),
                    opt(f.order.psi_scal_mean),
                    opt(f.order.psi_vel_mean),
                    opt(f.order.mean_nn_dist_mean),
                    opt(f.order.min_dist_min),
                    f.collisions.to_string(),
                    opt(f.more.target_reached_s),
                    f.sim_s.to_string(),
                    f.wall_s.to_string(),
                    opt(f.more.psi_scal_flocking_mean),
                    opt(f.more.psi_vel_flocking_mean),
                    opt(f.more.age_of_information_s.map(|a| a.mean)),
                    opt(f.more.age_of_information_s.map(|a| a.p99)),
                ]
                .into_iter()
                .chain(sweep::later_metrics().map(|i| opt(f.metric(i))))
                .collect()
            }
            Some(Outcome::Failed(e, wall)) => {
                acc.0 += 1;
                acc.1 += 1;
                let mut t = vec!["failed".to_string(), e.clone()];
                t.extend(std::iter::repeat_n(String::new(), 7));
                t.push(wall.to_string());
                t.extend(std::iter::repeat_n(String::new(), 4));
                t.extend(sweep::later_metrics().map(|_| String::new()));
                t
            }
            Some(Outcome::Interrupted) | None => continue,
        };
        let mut row: Vec<String> = values.collect();
        row.push(run.seed.to_string());
        row.extend(tail);
        rows.push(row);
    }
    write_csv(
        &dir.join(swarm_rundir::files::SWEEP_CSV),
        &runs_header(keys),
        &rows,
    )?;
    let summary: Vec<Vec<String>> = points
        .iter()
        .zip(&per_point)
        .map(|(p, (n, failed, vals))| {
            let mut row: Vec<String> = p.iter().map(|(_, v)| v.clone()).collect();
            row.push(n.to_string());
            row.push(failed.to_string());
            for v in vals {
                let (m, s) = mean_std(v);
                row.push(opt(m));
                row.push(opt(s));
            }
            row
        })
        .collect();
    write_csv(
        &dir.join(swarm_rundir::files::SWEEP_SUMMARY_CSV),
        &summary_header(keys),
        &summary,
    )
}
