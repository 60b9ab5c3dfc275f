//! `swarm view [RUN_ID | DIR]`: a terminal view of a running flock (read-only, through
//! the world's telemetry service) or of a recorded run directory (replay with seek).
//!
//! This module picks what to watch, owns the terminal (raw mode and the alternate
//! screen, restored on every way out: `q`, Ctrl-C, SIGTERM/SIGHUP, a panic), maps keys
//! to actions and paces redraws to at most 30 per second.
//! Not for: drawing (see `draw`, a pure function), shared memory (see `live`), files
//! (see `replay`).

pub mod draw;
pub mod live;
pub mod model;
pub mod replay;

use crate::error::{Result, SwarmError};
use clap::Args;
use draw::{Projection, ViewState, Viewport};
use model::{RunStatus, Scene};
use ratatui::crossterm::event::{self, Event, KeyCode, KeyEvent, KeyEventKind, KeyModifiers};
use std::io::{BufRead, IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};
use swarm_common::ipc::{self as run_ipc, RunId};

#[derive(Debug, Args)]
pub struct ViewArgs {
    /// A run id (see `swarm view` with no argument) or a recorded run directory.
    pub target: Option<String>,
    /// Replay speed: simulated seconds per wall second.
    #[arg(long, default_value_t = 1.0)]
    pub speed: f64,
}

/// The shortest time between two redraws (30 frames per second at most).
const FRAME: Duration = Duration::from_millis(33);
/// A live run without a frame for this long is shown as silent.
const SILENCE: Duration = Duration::from_secs(2);

/// What to watch, before anything is attached.
enum Target {
    Live(RunId),
    Replay(Box<replay::Recording>, PathBuf),
}

/// What is being watched.
enum Source {
    Live(Box<live::Live>, RunId),
    Replay(Box<replay::Recording>, PathBuf),
}

/// An active run as the listing shows it.
fn describe(run: &RunId) -> String {
    match run_dir_of(run) {
        Some(d) => format!("{}  (run directory {})", run.0, d),
        None => run.0.clone(),
    }
}

/// The run directory of a run, from its world's command line.
fn run_dir_of(run: &RunId) -> Option<String> {
    for e in std::fs::read_dir("/proc").ok()?.flatten() {
        let Ok(raw) = std::fs::read(e.path().join("cmdline")) else {
            continue;
        };
        let args: Vec<String> = raw
            .split(|&b| b == 0)
            .map(|a| String::from_utf8_lossy(a).into_owned())
            .collect();
        let has_id = args.windows(2).any(|w| w[0] == "--run-id" && w[1] == run.0);
        if has_id && args.iter().any(|a| a == "world") {
            if let Some(w) = args.windows(2).find(|w| w[0] == "--run-dir") {
                return Some(w[1].clone());
            }
        }
    }
    None
}

fn listing(runs: &[RunId]) -> String {
    runs.iter()
        .enumerate()
        .map(|(i, r)| format!("  {}. {}", i + 1, describe(r)))
        .collect::<Vec<_>>()
        .join("\n")
}

fn no_run_here(ns: &str, runs: &[RunId]) -> String {
    if runs.is_empty() {
        format!(
            "no run is active on this machine (namespace {ns:?}); start one with `swarm run`, \
             or give a recorded run directory"
        )
    } else {
        format!(
            "active runs (namespace {ns:?}):\n{}\nor give a recorded run directory",
            listing(runs)
        )
    }
}

/// Asks on the terminal which of several runs to watch.
fn choose(runs: &[RunId]) -> Result<RunId> {
    let mut out = std::io::stderr();
    let _ = writeln!(out, "active runs:\n{}", listing(runs));
    let _ = write!(out, "which one (1-{})? ", runs.len());
    let _ = out.flush();
    let mut line = String::new();
    std::io::stdin()
        .lock()
        .read_line(&mut line)
        .map_err(|e| SwarmError::BadInput(format!("cannot read the choice: {e}")))?;
    let pick = line.trim();
    pick.parse::<usize>()
        .ok()
        .filter(|&k| (1..=runs.len()).contains(&k))
        .map(|k| runs[k - 1].clone())
        .or_else(|| runs.iter().find(|r| r.0 == pick).cloned())
        .ok_or_else(|| {
            SwarmError::BadInput(format!(
                "{pick:?} is none of the runs: give a number from 1 to {}",
                runs.len()
            ))
        })
}

fn resolve(args: &ViewArgs) -> Result<Target> {
    if !(args.speed.is_finite() && args.speed > 0.0 && args.speed <= 1000.0) {
        return Err(SwarmError::BadInput(format!(
            "--speed {}: must be a number in (0, 1000]",
            args.speed
        )));
    }
    let ns = run_ipc::namespace().map_err(SwarmError::BadInput)?;
    let runs = run_ipc::active_runs(&ns);
    let run = match &args.target {
        None => match runs.len() {
            0 => return Err(SwarmError::BadInput(no_run_here(&ns, &runs))),
            1 => runs[0].clone(),
            _ if std::io::stdin().is_terminal() => choose(&runs)?,
            _ => {
                return Err(SwarmError::BadInput(format!(
                    "several runs are active; name one: swarm view RUN_ID\n{}",
                    listing(&runs)
                )))
            }
        },
        Some(t) => {
            let p = Path::new(t);
            if p.is_dir() {
                if !replay::is_run_dir(p) {
                    return Err(SwarmError::BadInput(format!(
                        "{t} is a directory but not a run directory (no config.toml and metrics.csv)"
                    )));
                }
                let rec = replay::Recording::load(p).map_err(SwarmError::BadInput)?;
                return Ok(Target::Replay(Box::new(rec), p.to_path_buf()));
            }
            match RunId::parse(t) {
                Ok(id) if live::is_active(&id) => id,
                Ok(id) => {
                    return Err(SwarmError::BadInput(format!(
                        "run {} is not active on this machine; {}",
                        id.0,
                        no_run_here(&ns, &runs)
                    )))
                }
                Err(_) => {
                    return Err(SwarmError::BadInput(format!(
                    "{t:?} is neither a run directory nor a run id (<namespace><pid>x<hex>); {}",
                    no_run_here(&ns, &runs)
                )))
                }
            }
        }
    };
    Ok(Target::Live(run))
}

/// A user's wish, from a key.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Action {
    Quit,
    /// Live: freeze the display. Replay: play / pause.
    Pause,
    Zoom(f64),
    /// By a fraction of the visible width / height (right, up).
    Pan(f64, f64),
    Follow,
    Trails,
    Projection,
    Fit,
    /// Replay: seek by simulated seconds.
    Seek(f64),
    SeekStart,
    SeekEnd,
    Faster,
    Slower,
}

/// The action of a key, if any.
pub fn action_of(k: &KeyEvent) -> Option<Action> {
    if k.kind == KeyEventKind::Release {
        return None;
    }
    let ctrl = k.modifiers.contains(KeyModifiers::CONTROL);
    let shift = k.modifiers.contains(KeyModifiers::SHIFT);
    Some(match k.code {
        KeyCode::Char('c') | KeyCode::Char('d') if ctrl => Action::Quit,
        KeyCode::Char('q') | KeyCode::Char('Q') | KeyCode::Esc => Action::Quit,
        KeyCode::Char(' ') | KeyCode::Char('p') => Action::Pause,
        KeyCode::Char('+') | KeyCode::Char('=') => Action::Zoom(1.5),
        KeyCode::Char('-') | KeyCode::Char('_') => Action::Zoom(1.0 / 1.5),
        KeyCode::Char('h') => Action::Pan(-0.2, 0.0),
        KeyCode::Char('l') => Action::Pan(0.2, 0.0),
        KeyCode::Char('k') => Action::Pan(0.0, 0.2),
        KeyCode::Char('j') => Action::Pan(0.0, -0.2),
        KeyCode::Left if shift => Action::Pan(-0.2, 0.0),
        KeyCode::Right if shift => Action::Pan(0.2, 0.0),
        KeyCode::Up => Action::Pan(0.0, 0.2),
        KeyCode::Down => Action::Pan(0.0, -0.2),
        KeyCode::Left => Action::Seek(-5.0),
        KeyCode::Right => Action::Seek(5.0),
        KeyCode::PageUp => Action::Seek(-60.0),
        KeyCode::PageDown => Action::Seek(60.0),
        KeyCode::Home => Action::SeekStart,
        KeyCode::End => Action::SeekEnd,
        KeyCode::Char('c') | KeyCode::Char('f') => Action::Follow,
        KeyCode::Char('t') => Action::Trails,
        KeyCode::Char('v') => Action::Projection,
        KeyCode::Char('0') => Action::Fit,
        KeyCode::Char(']') => Action::Faster,
        KeyCode::Char('[') => Action::Slower,
        _ => return None,
    })
}

static HANGUP: AtomicBool = AtomicBool::new(false);

extern "C" fn on_hangup(_: libc::c_int) {
    HANGUP.store(true, Ordering::SeqCst);
}

/// SIGINT/SIGTERM through the shared flag, SIGHUP (the terminal went away) through
/// ours: the loop sees them and leaves cleanly, letting go of the run's shared memory.
fn install_signals() {
    swarm_common::signals::install();
    // SAFETY: the handler only stores to an atomic, which is async-signal-safe.
    unsafe {
        libc::signal(libc::SIGHUP, on_hangup as *const () as libc::sighandler_t);
    }
}

fn signalled() -> bool {
    swarm_common::signals::interrupted() || HANGUP.load(Ordering::SeqCst) || terminal_gone()
}

/// Whether the terminal hung up (its emulator or tmux server went away). Not every
/// such end sends this process a SIGHUP, and crossterm then only reads end-of-file.
fn terminal_gone() -> bool {
    let mut fds = [libc::pollfd {
        fd: 0,
        events: 0,
        revents: 0,
    }];
    // SAFETY: poll on a local array of one descriptor, without waiting.
    let n = unsafe { libc::poll(fds.as_mut_ptr(), 1, 0) };
    n > 0 && fds[0].revents & (libc::POLLHUP | libc::POLLERR | libc::POLLNVAL) != 0
}

/// Entry point of `swarm view`.
pub fn run(args: &ViewArgs) -> Result<()> {
    install_signals();
    let target = resolve(args)?;
    if !std::io::stdout().is_terminal() {
        return Err(SwarmError::BadInput(
            "swarm view draws on a terminal, and standard output is not one".into(),
        ));
    }
    let mut source = match target {
        Target::Live(run) => {
            let l = live::Live::attach(&run).map_err(|e| SwarmError::Failed(anyhow::anyhow!(e)))?;
            Source::Live(Box::new(l), run)
        }
        Target::Replay(rec, dir) => Source::Replay(rec, dir),
    };
    let title = match &source {
        Source::Live(_, id) => id.0.clone(),
        Source::Replay(_, dir) => dir.display().to_string(),
    };
    let mut terminal = ratatui::try_init()
        .map_err(|e| SwarmError::Failed(anyhow::anyhow!("cannot set up the terminal: {e}")))?;
    let result = event_loop(&mut terminal, &mut source, &title, args.speed);
    // Not `restore()`: it reports a failure on stderr, which panics on a hung-up
    // terminal. Nothing is left to restore there anyway.
    let _ = ratatui::try_restore();
    let closing = match &mut source {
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
    };
    if let Some(c) = closing {
        let _ = writeln!(std::io::stderr(), "swarm view: {c}");
    }
    result
}

fn event_loop(
    terminal: &mut ratatui::DefaultTerminal,
    source: &mut Source,
    title: &str,
    speed: f64,
) -> Result<()> {
    let mut st = ViewState::new(title);
    let mut scene = Scene::default();
    let mut player = match source {
        Source::Replay(rec, _) => Some(replay::Player::new(rec, speed)),
        Source::Live(..) => None,
    };
    let mut shown_index = None;
    let mut last_tick = Instant::now();
    let io = |e: std::io::Error| SwarmError::Failed(anyhow::anyhow!("terminal: {e}"));
    loop {
        if signalled() {
            return Ok(());
        }
        // New data.
        let status = match source {
            Source::Live(l, _) => {
                if let Some(f) = l.poll() {
                    if !st.paused {
                        scene.push(f);
                    }
                }
                match l.status() {
                    RunStatus::Live if l.silence() >= SILENCE => {
                        RunStatus::Silent(l.silence().as_secs())
                    }
                    s => s.clone(),
                }
            }
            Source::Replay(rec, _) => {
                let p = player.as_mut().expect("replay has a player");
                let now = Instant::now();
                p.advance((now - last_tick).as_secs_f64());
                let k = rec.index_at(p.t);
                if shown_index != Some(k) {
                    // Playing on: every frame in between feeds the trails and figures.
                    // Seeking: they are rebuilt up to here.
                    let from = match shown_index {
                        Some(s) if s < k && k - s <= model::HISTORY => s + 1,
                        _ => {
                            scene.clear();
                            k.saturating_sub(model::HISTORY)
                        }
                    };
                    for i in from..=k {
                        scene.push(rec.frame(i));
                    }
                    shown_index = Some(k);
                }
                RunStatus::Replay {
                    playing: p.playing,
                    speed: p.speed,
                }
            }
        };
        last_tick = Instant::now();
        terminal
            .draw(|f| draw::draw(&scene, &st, &status, f.area(), f.buffer_mut()))
            .map_err(io)?;
        // Input, until the next frame is due. The wait is ours (on the terminal's
        // descriptor), and crossterm is only asked without waiting, once the terminal
        // is known to be there: crossterm 0.29 spins forever on a hung-up terminal.
        let until = last_tick + FRAME;
        'input: while let Some(left) = until.checked_duration_since(Instant::now()) {
            if terminal_gone() {
                return Ok(());
            }
            let input = wait_for_input(left);
            if terminal_gone() {
                return Ok(());
            }
            while event::poll(Duration::ZERO).map_err(io)? {
                match event::read().map_err(io)? {
                    Event::Key(k) => {
                        let Some(a) = action_of(&k) else { continue };
                        if a == Action::Quit {
                            return Ok(());
                        }
                        apply(a, &mut st, &scene, terminal, player.as_mut());
                        break 'input;
                    }
                    Event::Resize(..) => break 'input,
                    _ => {}
                }
            }
            if !input {
                break;
            }
        }
    }
}

/// Waits up to `d` for input on the terminal (or its hang-up, or a signal such as
/// SIGWINCH); returns whether the terminal has something to read.
fn wait_for_input(d: Duration) -> bool {
    let mut fds = [libc::pollfd {
        fd: 0,
        events: libc::POLLIN,
        revents: 0,
    }];
    let ms = d.as_millis().clamp(1, 1000) as libc::c_int;
    // SAFETY: poll on a local array of one descriptor.
    let n = unsafe { libc::poll(fds.as_mut_ptr(), 1, ms) };
    n > 0 && fds[0].revents & libc::POLLIN != 0
}

fn apply(
    a: Action,
    st: &mut ViewState,
    scene: &Scene,
    terminal: &ratatui::DefaultTerminal,
    player: Option<&mut replay::Player>,
) {
    match (a, player) {
        (Action::Pause, Some(p)) => p.toggle(),
        (Action::Pause, None) => st.paused = !st.paused,
        (Action::Seek(dt), Some(p)) => p.seek_by(dt),
        (Action::SeekStart, Some(p)) => p.seek_to(f64::NEG_INFINITY),
        (Action::SeekEnd, Some(p)) => p.seek_to(f64::INFINITY),
        (Action::Faster, Some(p)) => p.step_speed(true),
        (Action::Slower, Some(p)) => p.step_speed(false),
        (Action::Zoom(f), _) => st.zoom_by(f),
        (Action::Pan(dx, dy), _) => {
            if let (Some(f), Ok(size)) = (&scene.frame, terminal.size()) {
                let cols = size.width.saturating_sub(draw::PANEL.min(size.width / 2));
                let vp = Viewport::fit(f, st, cols, size.height.saturating_sub(2));
                st.pan_by(&vp, dx, dy);
            }
        }
        (Action::Follow, _) => {
            st.follow = !st.follow;
            st.pan = (0.0, 0.0);
        }
        (Action::Trails, _) => st.trails = !st.trails,
        (Action::Projection, _) if scene.frame.as_ref().is_some_and(|f| f.dims == 3) => {
            st.projection = match st.projection {
                Projection::Top => Projection::Side,
                Projection::Side => Projection::Top,
            };
        }
        (Action::Fit, _) => st.reset(),
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn key(code: KeyCode, m: KeyModifiers) -> KeyEvent {
        KeyEvent::new(code, m)
    }

    #[test]
    fn keys_map_to_actions() {
        let none = KeyModifiers::NONE;
        assert_eq!(
            action_of(&key(KeyCode::Char('q'), none)),
            Some(Action::Quit)
        );
        assert_eq!(
            action_of(&key(KeyCode::Char('c'), KeyModifiers::CONTROL)),
            Some(Action::Quit)
        );
        assert_eq!(
            action_of(&key(KeyCode::Char('c'), none)),
            Some(Action::Follow)
        );
        assert_eq!(
            action_of(&key(KeyCode::Char(' '), none)),
            Some(Action::Pause)
        );
        assert_eq!(
            action_of(&key(KeyCode::Char('+'), none)),
            Some(Action::Zoom(1.5))
        );
        assert_eq!(
            action_of(&key(KeyCode::Left, none)),
            Some(Action::Seek(-5.0))
        );
        assert_eq!(
            action_of(&key(KeyCode::Left, KeyModifiers::SHIFT)),
            Some(Action::Pan(-0.2, 0.0))
        );
        assert_eq!(
            action_of(&key(KeyCode::Char('v'), none)),
            Some(Action::Projection)
        );
        assert_eq!(action_of(&key(KeyCode::Char('z'), none)), None);
        let mut release = key(KeyCode::Char('q'), none);
        release.kind = KeyEventKind::Release;
        assert_eq!(action_of(&release), None);
    }
}
