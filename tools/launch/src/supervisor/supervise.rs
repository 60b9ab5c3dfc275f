//! The whole life of a multi-process run, as its named stages: set up (the world),
//! supervise (agents, reports, deaths; a dead world restarted from its resume point when
//! asked), tear down (every process, the shared memory), summarise (`summary.json`).
//! Not for: the stages themselves (see `setup`, `watch`, `restart`, `teardown`).

use super::run::Options;
use super::setup::{set_up, SigpipeIgnored};
use super::watch::{supervise, Watch};
use crate::error::{LaunchError, Result};
use crate::run_files::Summary;
use std::path::Path;
use swarm_ipc as ipc;
use swarm_model::config::Config;

/// Runs an experiment as processes (`dir` holds `config.toml` already), with a
/// [`Watch`] that sees the run as it goes, if any. Returns the summary and whether the
/// run was interrupted.
pub(crate) fn run_watched(
    cfg: &Config,
    dir: &Path,
    opts: &Options,
    mut watch: Option<&mut dyn Watch>,
) -> Result<(Summary, bool)> {
    let _sigpipe = SigpipeIgnored::new();
    let ns = match &opts.namespace {
        Some(ns) => ns.clone(),
        None => ipc::namespace()?,
    };
    // Children get an absolute path: they may resolve it from elsewhere.
    let abs = std::fs::canonicalize(dir).map_err(|source| LaunchError::ResolveDir {
        dir: dir.to_path_buf(),
        source,
    })?;
    let (mut run, mut world) = set_up(cfg, &abs, opts, &ns)?;
    let result = loop {
        let r = supervise(&mut run, &mut world, &mut watch);
        if !(r.is_err() && run.world_died && opts.world_restart) {
            break r;
        }
        match run.restart_world() {
            Ok(Some(w)) => world = w,
            Ok(None) => break r,
            Err(e) => break Err(e),
        }
    };
    // Whatever happened: every child stops, the run's shared memory goes.
    run.tear_down(&mut world);
    run.summarise(result)
}
