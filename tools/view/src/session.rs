//! The event loop of a view: each frame, the source's new data into the scene and a
//! redraw (at most 30 a second), then the keys until the next frame is due.
//! Not for: choosing or attaching the source (see `command`), or drawing (see `draw`).

use super::draw;
use super::keys::{action_of, Action};
use super::live;
use super::model::{self, RunStatus, Scene};
use super::replay;
use super::terminal::{signalled, terminal_gone, wait_for_input};
use super::viewport::{Projection, ViewState, Viewport};
use crate::error::{Result, ViewError};
use ratatui::crossterm::event::{self, Event};
use std::path::PathBuf;
use std::time::{Duration, Instant};
use swarm_ipc::RunId;

/// The shortest time between two redraws (30 frames per second at most).
const FRAME: Duration = Duration::from_millis(33);
/// A live run without a frame for this long is shown as silent.
const SILENCE: Duration = Duration::from_secs(2);

/// What is being watched.
pub(super) enum Source {
    Live(Box<live::Live>, RunId),
    Replay(Box<replay::Recording>, PathBuf),
}

/// What the view shows and how it got there.
struct Screen {
    st: ViewState,
    scene: Scene,
    /// Replay only.
    player: Option<replay::Player>,
    /// The index of the recorded frame on display (replay).
    shown_index: Option<usize>,
    last_tick: Instant,
}

/// Runs the view of `source` on `terminal` until `q`, a signal or a terminal gone.
pub(super) fn event_loop(
    terminal: &mut ratatui::DefaultTerminal,
    source: &mut Source,
    title: &str,
    speed: f64,
) -> Result<()> {
    let mut screen = Screen {
        st: ViewState::new(title),
        scene: Scene::default(),
        player: match source {
            Source::Replay(rec, _) => Some(replay::Player::new(rec, speed)),
            Source::Live(..) => None,
        },
        shown_index: None,
        last_tick: Instant::now(),
    };
    loop {
        if signalled() {
            return Ok(());
        }
        let status = screen.refresh(source);
        screen.last_tick = Instant::now();
        terminal
            .draw(|f| draw::draw(&screen.scene, &screen.st, &status, f.area(), f.buffer_mut()))
            .map_err(io)?;
        if !screen.read_keys(terminal)? {
            return Ok(());
        }
    }
}

fn io(e: std::io::Error) -> ViewError {
    ViewError::Terminal(e)
}

impl Screen {
    /// New data: the live run's latest frame (unless paused), or the replay advanced by
    /// the wall time since the last frame. Returns how the run stands.
    fn refresh(&mut self, source: &mut Source) -> RunStatus {
        let (st, scene) = (&self.st, &mut self.scene);
        match source {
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
                let p = self.player.as_mut().expect("replay has a player");
                let now = Instant::now();
                p.advance((now - self.last_tick).as_secs_f64());
                let k = rec.index_at(p.t);
                if self.shown_index != Some(k) {
                    // Playing on: every frame in between feeds the trails and figures.
                    // Seeking: they are rebuilt up to here.
                    let from = match self.shown_index {
                        Some(s) if s < k && k - s <= model::HISTORY => s + 1,
                        _ => {
                            scene.clear();
                            k.saturating_sub(model::HISTORY)
                        }
                    };
                    for i in from..=k {
                        scene.push(rec.frame(i));
                    }
                    self.shown_index = Some(k);
                }
                RunStatus::Replay {
                    playing: p.playing,
                    speed: p.speed,
                }
            }
        }
    }

    /// Input, until the next frame is due; `false` when the view is to end. The wait is
    /// ours (on the terminal's descriptor), and crossterm is only asked without waiting,
    /// once the terminal is known to be there: crossterm 0.29 spins forever on a hung-up
    /// terminal.
    fn read_keys(&mut self, terminal: &ratatui::DefaultTerminal) -> Result<bool> {
        let until = self.last_tick + FRAME;
        'input: while let Some(left) = until.checked_duration_since(Instant::now()) {
            if terminal_gone() {
                return Ok(false);
            }
            let input = wait_for_input(left);
            if terminal_gone() {
                return Ok(false);
            }
            while event::poll(Duration::ZERO).map_err(io)? {
                match event::read().map_err(io)? {
                    Event::Key(k) => {
                        let Some(a) = action_of(&k) else { continue };
                        if a == Action::Quit {
                            return Ok(false);
                        }
                        apply(a, &mut self.st, &self.scene, terminal, self.player.as_mut());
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
        Ok(true)
    }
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
