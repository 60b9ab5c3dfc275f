//! The bench's Python agent row: the lockstep per-tick cost of a Python agent on the
//! helper (`examples/python/flocking_agent.py`, `swarm.agent`) against the raw-bindings
//! one (`examples/python/raw/flocking_agent.py`) and ours, every robot running the
//! program, in the same bench run, the three interleaved run by run. It needs a Python
//! with the package (`pip install ./tools/python`) and the raw bindings
//! (`examples/python/requirements.txt`), and the examples (the bench runs from the
//! checkout); without them the row is left out with a note saying why.
//! Not for: the lockstep tables of one agent program (see `process_table`).

use super::baseline::{Baseline, Spread};
use super::{process_run, Agents, ProcessRow, PROCESS_REPEATS};
use crate::error::Result;
use serde::Serialize;
use std::path::Path;

/// The helper-based example, from the checkout.
const HELPER: &str = "examples/python/flocking_agent.py";
/// The raw-bindings example, from the checkout.
const RAW: &str = "examples/python/raw/flocking_agent.py";

/// Ours, the raw-bindings Python agent and the helper's at one N.
#[derive(Debug, Clone, Serialize)]
pub struct PythonAgentsRow {
    pub python: String,
    pub ours: ProcessRow,
    pub raw: ProcessRow,
    pub helper: ProcessRow,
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

/// The median of `runs` with their spread.
fn median_row(mut runs: Vec<ProcessRow>) -> ProcessRow {
    let spread =
        Spread::of(runs.iter().map(|r| r.us_per_agent_tick).collect()).expect("at least one run");
    runs.sort_by(|a, b| a.us_per_agent_tick.total_cmp(&b.us_per_agent_tick));
    let mut row = runs.swap_remove(runs.len() / 2);
    row.us_per_agent_tick_spread = spread;
    row
}

/// Measures and prints the row with `python` at `n` agents for `sim_s` simulated
/// seconds; `Err(note)` (printed) when it cannot run.
pub(super) fn row(
    python: &Path,
    n: u32,
    sim_s: f64,
    base: Option<&Baseline>,
) -> Result<std::result::Result<PythonAgentsRow, String>> {
    println!(
        "Python agents, every robot, lockstep at N = {n}, {sim_s} s (us/agent-tick, median of {PROCESS_REPEATS} interleaved runs, min-max):"
    );
    if let Some(note) = missing(python) {
        println!("  left out: {note}");
        return Ok(Err(note));
    }
    let cmd = |f: &str| format!("{} {f}", python.display());
    let (raw_cmd, helper_cmd) = (cmd(RAW), cmd(HELPER));
    let (mut ours, mut raw, mut helper) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..PROCESS_REPEATS {
        ours.push(process_run(n, sim_s, base, None, Agents::Local)?);
        raw.push(process_run(n, sim_s, base, Some(&raw_cmd), Agents::Local)?);
        helper.push(process_run(
            n,
            sim_s,
            base,
            Some(&helper_cmd),
            Agents::Local,
        )?);
    }
    let (ours, raw, helper) = (median_row(ours), median_row(raw), median_row(helper));
    for (name, r) in [
        ("ours (Rust)", &ours),
        ("raw bindings", &raw),
        ("helper", &helper),
    ] {
        let s = &r.us_per_agent_tick_spread;
        println!(
            "  {name:<14} {:>10.1} us  ({:.1}-{:.1})  {:>8} ticks  join {}",
            r.us_per_agent_tick,
            s.min,
            s.max,
            r.agent_ticks,
            r.join_s
                .map(|j| format!("{j:.2} s"))
                .unwrap_or_else(|| "-".into())
        );
    }
    let row = PythonAgentsRow {
        python: python.display().to_string(),
        helper_over_raw: helper.us_per_agent_tick / raw.us_per_agent_tick,
        helper_over_ours: helper.us_per_agent_tick / ours.us_per_agent_tick,
        raw_over_ours: raw.us_per_agent_tick / ours.us_per_agent_tick,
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
