//! `swarm view` from start to end: what to watch, attached, the terminal set up, the
//! event loop, the terminal restored on every way out, and the closing message.
//! Not for: the loop itself (see `session`), or what to watch (see `target`).

use super::live;
use super::model::RunStatus;
use super::session::{event_loop, Source};
use super::target::{target, Target};
use super::terminal::install_signals;
use crate::error::{Result, ViewError};
use std::io::{IsTerminal, Write};

/// What `swarm view` is asked to watch, and how.
#[derive(Debug, Clone)]
pub struct ViewOptions {
    /// A run id or a recorded run directory; `None`: the only active run, or one picked.
    pub target: Option<String>,
    /// Replay speed: simulated seconds per wall second.
    pub speed: f64,
}

/// `swarm view`: what to watch, the terminal, the event loop, and on the way out the
/// terminal restored and (live) the run let go of, saying how it ended.
pub fn run(args: &ViewOptions) -> Result<()> {
    install_signals();
    let target = target(args)?;
    if !std::io::stdout().is_terminal() {
        return Err(ViewError::BadInput(
            "swarm view draws on a terminal, and standard output is not one".into(),
        ));
    }
    let mut source = match target {
        Target::Live(run) => {
            let l = live::Live::attach(&run).map_err(|e| ViewError::Failed(e))?;
            Source::Live(Box::new(l), run)
        }
        Target::Replay(rec, dir) => Source::Replay(rec, dir),
    };
    let title = match &source {
        Source::Live(_, id) => id.0.clone(),
        Source::Replay(_, dir) => dir.display().to_string(),
    };
    let mut terminal = ratatui::try_init()
        .map_err(|e| ViewError::Failed(format!("cannot set up the terminal: {e}")))?;
    let result = event_loop(&mut terminal, &mut source, &title, args.speed);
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
