//! `swarm view` from start to end: what to watch, attached, the terminal set up, the
//! event loop, the terminal restored on every way out, and the closing message; and
//! the same for a recording or a live run named by a caller.
//! Not for: the loop itself (see `session`), or what to watch (see `target`).

use super::live;
use super::model::RunStatus;
use super::replay::Recording;
use super::session::{event_loop, Source};
use super::target::{check_speed, target, Target, ViewOptions};
use super::terminal::install_signals;
use crate::error::{Result, ViewError};
use std::io::{IsTerminal, Write};
use std::path::Path;
use swarm_ipc::RunId;

/// `swarm view`: what to watch, the terminal, the event loop, and on the way out the
/// terminal restored and (live) the run let go of, saying how it ended.
pub fn run(args: &ViewOptions) -> Result<()> {
    install_signals();
    let target = target(args)?;
    show(target, args.speed)
}

/// Replays the recorded run directory `dir` at `speed` (simulated seconds per wall
/// second), as `swarm view DIR --speed SPEED` does.
pub fn replay(dir: &Path, speed: f64) -> Result<()> {
    install_signals();
    check_speed(speed)?;
    let rec = Recording::load(dir)?;
    show(Target::Replay(Box::new(rec), dir.to_path_buf()), speed)
}

/// Watches the live run `run` of this machine, as `swarm view RUN_ID` does.
pub fn watch(run: &RunId) -> Result<()> {
    install_signals();
    show(Target::Live(run.clone()), 1.0)
}

/// The view of `target` on this terminal, from attaching to the closing message.
fn show(target: Target, speed: f64) -> Result<()> {
    if !std::io::stdout().is_terminal() {
        return Err(ViewError::BadInput(
            "swarm view draws on a terminal, and standard output is not one".into(),
        ));
    }
    let mut source = match target {
        Target::Live(run) => {
            let l = live::Live::attach(&run)?;
            Source::Live(Box::new(l), run)
        }
        Target::Replay(rec, dir) => Source::Replay(rec, dir),
    };
    let title = match &source {
        Source::Live(_, id) => id.0.clone(),
        Source::Replay(_, dir) => dir.display().to_string(),
    };
    let mut terminal = ratatui::try_init().map_err(ViewError::TerminalSetup)?;
    let result = event_loop(&mut terminal, &mut source, &title, speed);
    // Not `restore()`: it reports a failure on stderr, which panics on a hung-up
    // terminal. Nothing is left to restore there anyway.
    let _ = ratatui::try_restore();
    if let Some(c) = closing(&mut source) {
        let _ = writeln!(std::io::stderr(), "swarm view: {c}");
    }
    result
}

/// After the view: a live run is let go of (and its files removed if it is over); how
/// it ended, if it did.
fn closing(source: &mut Source) -> Option<String> {
    match source {
        Source::Live(l, id) => {
            let s = l.status().clone();
            l.detach();
            l.clean_if_over();
            match s {
                RunStatus::Ended { interrupted } => Some(format!(
                    "run {} ended ({})",
                    id.0,
                    if interrupted {
                        "interrupted"
                    } else {
                        "completed"
                    }
                )),
                RunStatus::Died(why) => Some(format!("run {} died: {why}", id.0)),
                _ => None,
            }
        }
        Source::Replay(..) => None,
    }
}
