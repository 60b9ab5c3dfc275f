//! The bench's Python row: `swarm.run` of the reference run (in-process, 100 agents at
//! the paper's density, 600 s; 60 s with `--quick`) against `swarm run --in-process` of
//! the same config.toml, alternated, [`REPEATS`] times each: the wall time of the
//! `swarm run` process against that of the `swarm.run` call (timed in Python: the
//! interpreter's start and `import swarm`, about 0.1 s, are not the run's). The Python is `--python`, else `$SWARM_PYTHON`,
//! else `.venv/bin/python`, else the tests' venv (`target/py-venv-0.10.0`, which the README's test command makes);
//! without one that imports `swarm` the row is skipped with a note saying how to get it.
//! Not for: the package (see tools/python).

use super::baseline::Spread;
use crate::error::Result;
use anyhow::{anyhow, Context};
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;
use swarm_model::Config;

/// Runs of each side.
const REPEATS: usize = 3;

/// `swarm.run` against `swarm run --in-process`.
#[derive(Debug, Clone, Serialize)]
pub struct PythonRow {
    pub agents: u32,
    pub sim_s: f64,
    pub python: String,
    /// Wall seconds of `swarm run --in-process`, min / median / max.
    pub cli_wall_s: Spread,
    /// Wall seconds of the call `swarm.run(...)`.
    pub python_wall_s: Spread,
    /// Median over median; the target is within 5 % (<= 1.05).
    pub ratio: f64,
}

/// The Python to run `swarm.run` with, if one imports the package.
pub fn python(given: Option<&Path>) -> PathBuf {
    if let Some(p) = given {
        return p.to_path_buf();
    }
    if let Some(p) = std::env::var_os("SWARM_PYTHON") {
        return PathBuf::from(p);
    }
    let local = PathBuf::from(".venv/bin/python");
    let tests = std::env::current_exe()
        .ok()
        .and_then(|exe| Some(exe.parent()?.parent()?.join("py-venv-0.10.0/bin/python")));
    match tests {
        Some(t) if !local.exists() && t.exists() => t,
        _ => local,
    }
}

/// Whether `p` runs and imports the package.
fn has_package(p: &Path) -> bool {
    Command::new(p)
        .args(["-c", "import swarm"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// The row, or `None` (said on stdout) without a Python that has the package.
pub fn python_row(py: &Path, quick: bool) -> Result<Option<PythonRow>> {
    if !has_package(py) {
        println!(
            "python: skipped: {} cannot import swarm (python3 -m venv .venv && \
             .venv/bin/pip install ./tools/python, or give --python PY / SWARM_PYTHON; the \
             README's test command makes target/py-venv-0.10.0)",
            py.display()
        );
        return Ok(None);
    }
    let mut cfg = Config::default();
    cfg.agents = 100;
    cfg.init.size = 35.0 * 10f64.sqrt();
    cfg.flocking.arena_size = 100.0 * 10f64.sqrt();
    if quick {
        cfg.duration = 60.0;
    }
    let dir = std::env::temp_dir().join(format!("swarm-bench-{}-python", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let file = dir.join("config.toml");
    std::fs::write(&file, cfg.to_toml())
        .with_context(|| format!("cannot write {}", file.display()))?;
    let swarm = std::env::current_exe().context("cannot find my own executable")?;
    let (mut cli, mut pyw) = (Vec::new(), Vec::new());
    for k in 0..REPEATS {
        let out = dir.join(format!("cli-{k}"));
        let mut c = Command::new(&swarm);
        c.arg("run")
            .arg("--in-process")
            .arg(&file)
            .arg("--out")
            .arg(&out)
            .arg("-q");
        cli.push(timed(&mut c)?);
        let out = dir.join(format!("py-{k}"));
        let script = format!(
            "import time, swarm\nc = swarm.Config.load({:?})\nt = time.perf_counter()\nswarm.run(c, out={:?}, quiet=True)\nprint(time.perf_counter() - t)\n",
            file.display().to_string(),
            out.display().to_string()
        );
        let mut c = Command::new(py);
        c.arg("-c").arg(script);
        pyw.push(printed(&mut c)?);
    }
    let _ = std::fs::remove_dir_all(&dir);
    let (cli_wall_s, python_wall_s) = (
        Spread::of(cli).expect("repeated"),
        Spread::of(pyw).expect("repeated"),
    );
    let ratio = python_wall_s.median / cli_wall_s.median;
    println!(
        "python: swarm.run of {} agents x {} s in-process: {:.2} s wall (min {:.2}, max {:.2}) against swarm run --in-process {:.2} s (min {:.2}, max {:.2}): {:.3}x ({})",
        cfg.agents,
        cfg.duration,
        python_wall_s.median,
        python_wall_s.min,
        python_wall_s.max,
        cli_wall_s.median,
        cli_wall_s.min,
        cli_wall_s.max,
        ratio,
        if ratio <= 1.05 { "within 5 %" } else { "NOT within 5 %" }
    );
    Ok(Some(PythonRow {
        agents: cfg.agents,
        sim_s: cfg.duration,
        python: py.display().to_string(),
        cli_wall_s,
        python_wall_s,
        ratio,
    }))
}

/// The wall seconds of `c`, which must succeed.
fn timed(c: &mut Command) -> Result<f64> {
    let t = Instant::now();
    output(c)?;
    Ok(t.elapsed().as_secs_f64())
}

/// The seconds `c`, which must succeed, prints on its last line.
fn printed(c: &mut Command) -> Result<f64> {
    let out = output(c)?;
    let text = String::from_utf8_lossy(&out);
    let last = text.lines().last().unwrap_or("").trim();
    last.parse()
        .map_err(|_| anyhow!("{c:?} printed {last:?}, not its seconds").into())
}

/// The stdout of `c`, which must succeed.
fn output(c: &mut Command) -> Result<Vec<u8>> {
    let out = c
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .output()
        .with_context(|| format!("cannot start {c:?}"))?;
    if !out.status.success() {
        return Err(anyhow!(
            "{c:?} failed ({}): {}",
            out.status,
            String::from_utf8_lossy(&out.stderr).trim()
        )
        .into());
    }
    Ok(out.stdout)
}
