//! The bench's Python agent row: the lockstep per-tick cost of a Python agent on the
//! helper (`examples/python/flocking_agent.py`, `swarm.agent`) against the raw-bindings
//! one (`examples/python/raw/flocking_agent.py`) and ours, every robot running the
//! program, in the same bench run, the three interleaved run by run. It needs a Python
//! with the package (`pip install ./tools/python`) and the raw bindings
//! (`examples/python/requirements.txt`), and the examples (the bench runs from the
//! checkout); without them the row is left out with a note saying why. The bench gives
//! it the way to measure one lockstep run ([`TickCost`]).
//! Not for: the lockstep tables of one agent program (see `process_table`).

use crate::error::Result;
use serde::Serialize;
use std::path::Path;

/// The helper-based example, from the checkout.
const HELPER: &str = "examples/python/flocking_agent.py";
/// The raw-bindings example, from the checkout.
const RAW: &str = "examples/python/raw/flocking_agent.py";

/// What the row needs of a measured lockstep run (the bench's `ProcessRow`).
pub trait TickCost {
    /// The median run's wall time per agent tick (us).
    fn us_per_agent_tick(&self) -> f64;
    /// Its figures on one line: the tick, the spread, the ticks, the join.
    fn line(&self) -> String;
}

/// Ours, the raw-bindings Python agent and the helper's at one N.
#[derive(Debug, Clone, Serialize)]
pub struct PythonAgentsRow<R> {
    pub python: String,
    pub ours: R,
    pub raw: R,
    pub helper: R,
    /// The helper's tick over the raw agent's, and over ours (medians).
    pub helper_over_raw: f64,
    pub helper_over_ours: f64,
    pub raw_over_ours: f64,
}

/// Why the row cannot run with `python` (`None`: it can).
fn missing(python: &Path) -> Option<String> {
    if !python.exists() {
        return Some(format!(
            "{} not found (make it: python3 -m venv .venv && .venv/bin/pip install ./tools/python -r examples/python/requirements.txt, or give --python PY)",
            python.display()
        ));
    }
    if let Some(f) = [HELPER, RAW].iter().find(|f| !Path::new(f).exists()) {
        return Some(format!("{f} not found: run the bench from the checkout"));
    }
    let ok = std::process::Command::new(python)
        .args(["-c", "import swarm.agent, iceoryx2"])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    (!ok).then(|| {
        format!(
            "{} cannot import swarm.agent and iceoryx2 (pip install ./tools/python -r examples/python/requirements.txt)",
            python.display()
        )
    })
}

/// Measures and prints the row with `python` at `n` agents for `sim_s` simulated
/// seconds, `repeats` runs of each program interleaved: `measure(agent_cmd)` runs one,
/// `median` takes the median run with the spread. `Err(note)` (printed) when it cannot
/// run.
pub(super) fn row<R: TickCost>(
    python: &Path,
    (n, sim_s, repeats): (u32, f64, usize),
    mut measure: impl FnMut(Option<&str>) -> Result<R>,
    median: impl Fn(Vec<R>) -> R,
) -> Result<std::result::Result<PythonAgentsRow<R>, String>> {
    println!(
        "Python agents, every robot, lockstep at N = {n}, {sim_s} s (us/agent-tick, median of {repeats} interleaved runs, min-max):"
    );
    if let Some(note) = missing(python) {
        println!("  left out: {note}");
        return Ok(Err(note));
    }
    let cmd = |f: &str| format!("{} {f}", python.display());
    let (raw_cmd, helper_cmd) = (cmd(RAW), cmd(HELPER));
    let (mut ours, mut raw, mut helper) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..repeats.max(1) {
        ours.push(measure(None)?);
        raw.push(measure(Some(&raw_cmd))?);
        helper.push(measure(Some(&helper_cmd))?);
    }
    let (ours, raw, helper) = (median(ours), median(raw), median(helper));
    for (name, r) in [
        ("ours (Rust)", &ours),
        ("raw bindings", &raw),
        ("helper", &helper),
    ] {
        println!("  {name:<14} {}", r.line());
    }
    let us = |r: &R| r.us_per_agent_tick();
    let row = PythonAgentsRow {
        python: python.display().to_string(),
        helper_over_raw: us(&helper) / us(&raw),
        helper_over_ours: us(&helper) / us(&ours),
        raw_over_ours: us(&raw) / us(&ours),
        ours,
        raw,
        helper,
    };
    println!(
        "  the helper's tick is {:.2}x the raw agent's and {:.1}x ours (the raw agent's {:.1}x ours)",
        row.helper_over_raw, row.helper_over_ours, row.raw_over_ours
    );
    Ok(Ok(row))
}
