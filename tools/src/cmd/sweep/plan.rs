//! Planning a sweep before anything is written: the arguments checked, the grid parsed
//! and each of its values checked on its own, and every run (grid point × seed) resolved
//! into its configuration and run directory. Every error here is bad input (exit 2).
//! Not for: the grid syntax (see `grid`) or running anything (see `execute`).

use super::args::SweepArgs;
use super::grid::{keys, parse_all, point_names, product, Axis, Point};
use super::sweep_dir::{sweep_dir, SweepFile};
use crate::error::{Result, SwarmError};
use std::path::{Path, PathBuf};
use swarm_launch::AgentCmds;
use swarm_model::Config;

/// One run of the sweep.
pub(super) struct RunSpec {
    pub(super) point: usize,
    pub(super) seed: u64,
    pub(super) cfg: Config,
    pub(super) dir: PathBuf,
}

/// What a sweep does: where, over which keys and grid points, every run, and the
/// `sweep.toml` that describes it.
pub(super) struct Plan {
    pub(super) dir: PathBuf,
    /// The varied keys, in `--vary` order.
    pub(super) keys: Vec<String>,
    pub(super) points: Vec<Point>,
    /// In grid order, then seed.
    pub(super) runs: Vec<RunSpec>,
    pub(super) file: SweepFile,
}

/// Plans the sweep of `args` (see the module documentation).
pub(super) fn plan(args: &SweepArgs) -> Result<Plan> {
    check_counts(args)?;
    if args.processes {
        swarm_ipc::limits::sense_slice_override()?;
    }
    let base = args.cfg.resolve(&[])?;
    let axes = axes(args)?;
    let points = product(&axes);
    let keys = keys(&axes);
    let dir = sweep_dir(args.out.as_deref());
    let runs = runs(args, &base, &points, &dir)?;
    if let Some(w) = runs
        .iter()
        .find_map(|r| swarm_launch::steady_after_warning(&r.cfg))
    {
        if !args.list && !args.quiet {
            eprintln!("swarm: {w} (in at least one run of the sweep)");
        }
    }
    let file = SweepFile {
        seeds: args.seeds,
        vary: axes,
        base,
        agent_cmd: Some(args.agent_cmd.clone()),
        provenance: Some(swarm_launch::provenance_now()),
    };
    Ok(Plan {
        dir,
        keys,
        points,
        runs,
        file,
    })
}

/// `--seeds` and `--jobs` are at least 1.
fn check_counts(args: &SweepArgs) -> Result<()> {
    if args.seeds == 0 {
        return Err(SwarmError::bad(
            "--seeds 0: need at least 1 run per grid point",
        ));
    }
    if args.jobs == Some(0) {
        return Err(SwarmError::bad("--jobs 0: need at least 1 job"));
    }
    Ok(())
}

/// The axes of `--vary`, each value checked against the base configuration on its own
/// first, so that an error names exactly the bad one.
fn axes(args: &SweepArgs) -> Result<Vec<Axis>> {
    let axes = parse_all(&args.vary)?;
    for Axis { keys, values } in &axes {
        for tuple in values {
            for (key, v) in keys.iter().zip(tuple) {
                args.cfg
                    .resolve(&[format!("{key}={v}")])
                    .map_err(|e| SwarmError::bad(format!("--vary {key}={v}: {e}")))?;
            }
        }
    }
    Ok(axes)
}

/// Every run: the configuration of each grid point (which the in-process engine must
/// be able to run, unless `--processes`) with each seed, in `dir/<point>/seed=<seed>`.
fn runs(args: &SweepArgs, base: &Config, points: &[Point], dir: &Path) -> Result<Vec<RunSpec>> {
    let names = point_names(points);
    let mut runs = Vec::new();
    for (i, p) in points.iter().enumerate() {
        let overrides: Vec<String> = p.iter().map(|(k, v)| format!("{k}={v}")).collect();
        let cfg = args
            .cfg
            .resolve(&overrides)
            .map_err(|e| SwarmError::bad(format!("grid point {}: {e}", overrides.join(", "))))?;
        AgentCmds::parse(&args.agent_cmd, cfg.agents)
            .map_err(|e| SwarmError::bad(format!("grid point {}: {e}", overrides.join(", "))))?;
        if !args.processes {
            swarm_launch::check_in_process(&cfg).map_err(|e| {
                SwarmError::bad(format!(
                    "grid point {}: {e}; add --processes",
                    overrides.join(", ")
                ))
            })?;
        }
        for s in 0..args.seeds {
            let mut c = cfg.clone();
            c.seed = base.seed.saturating_add(u64::from(s));
            c.validate().map_err(|e| {
                SwarmError::bad(format!(
                    "--seeds {}: run {s} would use {e}; lower --seed or --seeds",
                    args.seeds
                ))
            })?;
            runs.push(RunSpec {
                point: i,
                seed: c.seed,
                dir: dir.join(&names[i]).join(format!("seed={}", c.seed)),
                cfg: c,
            });
        }
    }
    Ok(runs)
}
