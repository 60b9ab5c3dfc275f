//! Drawing the view: a pure function of (scene, view state, status, area) into a
//! ratatui buffer, so that every part of it is unit-tested with a `TestBackend` or a
//! bare `Buffer`: the layout of the screen, the title bar with the run's status and the
//! key help at the bottom; the map (see `map`) and the figures panel (see `panel`) in
//! between.
//! Not for: input, timing or terminals (see `session` and `terminal`), where frames
//! come from (see `live` and `replay`), or the projection, zoom and pan (see
//! `viewport`).

use super::cells::put_str;
use super::map::draw_map;
use super::model::{RunStatus, Scene};
use super::panel::draw_panel;
use super::viewport::ViewState;
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::{Color, Modifier, Style};

/// Width of the figures panel on the right.
pub const PANEL: u16 = 26;
/// The smallest area the view draws into.
pub const MIN_COLS: u16 = 40;
pub const MIN_ROWS: u16 = 12;

/// Draws the whole view into `area` of `buf`.
pub fn draw(scene: &Scene, st: &ViewState, status: &RunStatus, area: Rect, buf: &mut Buffer) {
    if area.width < MIN_COLS || area.height < MIN_ROWS {
        let msg = format!(
            "terminal {}x{} too small; need {MIN_COLS}x{MIN_ROWS} (q quits)",
            area.width, area.height
        );
        put_str(buf, area.x, area.y, &msg, area.width, Style::default());
        return;
    }
    let title = Rect::new(area.x, area.y, area.width, 1);
    let help = Rect::new(area.x, area.bottom() - 1, area.width, 1);
    let body_h = area.height - 2;
    let panel_w = PANEL.min(area.width / 2);
    let map = Rect::new(area.x, area.y + 1, area.width - panel_w, body_h);
    let panel = Rect::new(map.right(), area.y + 1, panel_w, body_h);
    draw_title(scene, st, status, title, buf);
    draw_help(scene, st, status, help, buf);
    match &scene.frame {
        Some(f) => {
            draw_map(scene, f, st, map, buf);
            draw_panel(scene, f, st, map, panel, buf);
        }
        None => {
            let msg = match status {
                RunStatus::Died(why) => format!("run died before its first frame: {why}"),
                _ => "waiting for the world's first frame ...".to_string(),
            };
            put_str(
                buf,
                map.x + 1,
                map.y + map.height / 2,
                &msg,
                map.width.saturating_sub(2),
                Style::default(),
            );
        }
    }
}

fn draw_title(scene: &Scene, st: &ViewState, status: &RunStatus, r: Rect, buf: &mut Buffer) {
    let bold = Style::default().add_modifier(Modifier::BOLD);
    let mut s = format!(" swarm view {} ", st.title);
    if let Some(f) = &scene.frame {
        s.push_str(&format!("· {} {}D ", f.scenario, f.dims));
        if f.dims == 3 {
            s.push_str(&format!("· {} ", st.projection.name()));
        }
    }
    put_str(buf, r.x, r.y, &s, r.width, bold);
    let (badge, style) = match status {
        RunStatus::Waiting => ("WAITING".to_string(), Style::default().fg(Color::Yellow)),
        RunStatus::Live => ("LIVE".to_string(), Style::default().fg(Color::Green)),
        RunStatus::Silent(secs) => (
            format!("NO FRAME FOR {secs} s"),
            Style::default().fg(Color::Black).bg(Color::Yellow),
        ),
        RunStatus::Ended { interrupted: false } => (
            "RUN ENDED (completed) - q quits".to_string(),
            Style::default().fg(Color::Black).bg(Color::Yellow),
        ),
        RunStatus::Ended { interrupted: true } => (
            "RUN ENDED (interrupted) - q quits".to_string(),
            Style::default().fg(Color::Black).bg(Color::Yellow),
        ),
        RunStatus::Died(why) => (
            format!("RUN DIED: {why} - q quits"),
            Style::default().fg(Color::White).bg(Color::Red),
        ),
        RunStatus::Replay { playing, speed } => (
            format!(
                "REPLAY {} x{}",
                if *playing { "playing" } else { "paused" },
                fmt_speed(*speed)
            ),
            Style::default().fg(Color::Cyan),
        ),
    };
    let badge = if st.paused && !matches!(status, RunStatus::Replay { .. }) {
        format!("DISPLAY PAUSED · {badge}")
    } else {
        badge
    };
    let used = s.chars().count() as u16;
    let len = badge.chars().count() as u16;
    let x = if used + len < r.width {
        r.right() - len
    } else {
        r.x + used.min(r.width)
    };
    put_str(buf, x, r.y, &badge, r.right().saturating_sub(x), style);
}

fn fmt_speed(s: f64) -> String {
    if s >= 1.0 {
        format!("{s:.0}")
    } else {
        format!("{s}")
    }
}

/// The key help of the status bar, as (keys, what) pairs.
pub fn help_items(replay: bool, dims3: bool) -> Vec<(&'static str, &'static str)> {
    let mut v = vec![("q", "quit")];
    if replay {
        v.extend([("space", "play"), ("←→", "seek"), ("[]", "speed")]);
    } else {
        v.push(("p", "pause"));
    }
    v.extend([
        ("+-", "zoom"),
        ("hjkl", "pan"),
        ("c", "follow"),
        ("t", "trails"),
    ]);
    if dims3 {
        v.push(("v", "top/side"));
    }
    v.push(("0", "fit"));
    v
}

fn draw_help(scene: &Scene, _st: &ViewState, status: &RunStatus, r: Rect, buf: &mut Buffer) {
    let replay = matches!(status, RunStatus::Replay { .. });
    let dims3 = scene.frame.as_ref().is_some_and(|f| f.dims == 3);
    let mut x = r.x;
    let key = Style::default().fg(Color::Black).bg(Color::Gray);
    for (k, what) in help_items(replay, dims3) {
        let need = (k.chars().count() + what.len() + 2) as u16;
        if x + need > r.right() {
            break;
        }
        put_str(buf, x, r.y, k, r.right() - x, key);
        x += k.chars().count() as u16;
        put_str(
            buf,
            x,
            r.y,
            &format!(" {what} "),
            r.right() - x,
            Style::default(),
        );
        x += what.len() as u16 + 2;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures::{agent, frame, text};
    use crate::model::{AgentState, Scenery};
    use crate::viewport::{Projection, Viewport};

    #[test]
    fn the_view_shows_agents_walls_figures_and_help() {
        let mut scene = Scene::default();
        scene.push(frame(vec![
            agent([-20.0, 0.0, 0.0], [2.0, 0.0, 0.0], AgentState::Active),
            agent([20.0, 20.0, 0.0], [0.0, -2.0, 0.0], AgentState::Down),
            agent([20.0, -20.0, 0.0], [0.0, 0.0, 0.0], AgentState::Failsafe),
        ]));
        let st = ViewState::new("etoe1x1");
        let area = Rect::new(0, 0, 80, 24);
        let mut buf = Buffer::empty(area);
        draw(&scene, &st, &RunStatus::Live, area, &mut buf);
        let s = text(&buf);
        let map: String = s
            .lines()
            .map(|l| l.chars().take((80 - PANEL) as usize).collect::<String>())
            .collect();
        assert!(s.contains("swarm view etoe1x1"), "{s}");
        assert!(s.contains("LIVE"), "{s}");
        assert_eq!(map.matches('→').count(), 1, "{s}");
        assert_eq!(map.matches('X').count(), 1, "{s}");
        assert_eq!(map.matches('H').count(), 1, "{s}");
        assert!(s.contains("X down 1  H failsafe 1"), "{s}");
        for needle in [
            "ψ_scal 0.900",
            "ψ_vel 1.80",
            "min dist 4.25 m",
            "collisions 3",
            "t 12.5 / 60 s",
            "speed-up x5.0",
            "alive 2/3",
            "restarts 1",
            "late ticks 7",
            "q quit",
            "p pause",
            "┌",
            "┘",
        ] {
            assert!(s.contains(needle), "{needle:?} missing:\n{s}");
        }
        // The agent flying right is left of the centre, on the middle row of the map.
        let vp = Viewport::fit(scene.frame.as_ref().unwrap(), &st, 80 - PANEL, 22);
        let (c, r) = vp.cell((-20.0, 0.0)).unwrap();
        assert_eq!(buf[(c, r + 1)].symbol(), "→");
    }

    #[test]
    fn status_banners_and_small_terminals() {
        let mut scene = Scene::default();
        scene.push(frame(vec![agent(
            [0.0; 3],
            [1.0, 0.0, 0.0],
            AgentState::Active,
        )]));
        let st = ViewState::new("x");
        let area = Rect::new(0, 0, 80, 24);
        for (status, needle) in [
            (
                RunStatus::Ended { interrupted: false },
                "RUN ENDED (completed)",
            ),
            (RunStatus::Died("world gone".into()), "RUN DIED: world gone"),
            (RunStatus::Silent(4), "NO FRAME FOR 4 s"),
            (
                RunStatus::Replay {
                    playing: true,
                    speed: 4.0,
                },
                "REPLAY playing x4",
            ),
        ] {
            let mut buf = Buffer::empty(area);
            draw(&scene, &st, &status, area, &mut buf);
            assert!(text(&buf).contains(needle), "{needle}");
        }
        let small = Rect::new(0, 0, 30, 8);
        let mut buf = Buffer::empty(small);
        draw(&scene, &st, &RunStatus::Live, small, &mut buf);
        assert!(text(&buf).contains("too small"));
        // A large terminal works as well.
        let big = Rect::new(0, 0, 250, 70);
        let mut buf = Buffer::empty(big);
        draw(&scene, &st, &RunStatus::Live, big, &mut buf);
        assert!(text(&buf).contains("ψ_scal"));
    }

    #[test]
    fn trails_can_be_switched_off_and_a_side_view_shows_z() {
        let mut scene = Scene::default();
        let mut f = frame(vec![agent(
            [0.0, 0.0, 30.0],
            [1.0, 0.0, 1.0],
            AgentState::Active,
        )]);
        f.dims = 3;
        for k in 0..5 {
            let mut g = f.clone();
            g.t = k as f64;
            g.agents[0].pos[0] = -40.0 + 10.0 * k as f64;
            scene.push(g);
        }
        let mut st = ViewState::new("x");
        let area = Rect::new(0, 0, 80, 24);
        let mut buf = Buffer::empty(area);
        draw(&scene, &st, &RunStatus::Live, area, &mut buf);
        let map_dots = |b: &Buffer| {
            (1..23)
                .map(|y| {
                    (0..80 - PANEL)
                        .filter(|&x| b[(x, y)].symbol() == "·")
                        .count()
                })
                .sum::<usize>()
        };
        assert_eq!(map_dots(&buf), 4, "{}", text(&buf));
        st.trails = false;
        let mut buf = Buffer::empty(area);
        draw(&scene, &st, &RunStatus::Live, area, &mut buf);
        assert_eq!(map_dots(&buf), 0);
        assert!(text(&buf).contains("v top/side"));
        // Top view: flying right; side view: flying right and up at z = 30 (above 0).
        let vp = Viewport::fit(scene.frame.as_ref().unwrap(), &st, 80 - PANEL, 22);
        let (c, r) = vp.cell((0.0, 0.0)).unwrap();
        assert_eq!(buf[(c, r + 1)].symbol(), "→");
        st.projection = Projection::Side;
        let mut buf = Buffer::empty(area);
        draw(&scene, &st, &RunStatus::Live, area, &mut buf);
        let vp = Viewport::fit(scene.frame.as_ref().unwrap(), &st, 80 - PANEL, 22);
        let (c, r) = vp.cell((0.0, 30.0)).unwrap();
        assert_eq!(buf[(c, r + 1)].symbol(), "↗", "{}", text(&buf));
        assert!(text(&buf).contains("side view x-z"));
    }

    #[test]
    fn a_target_is_drawn_to_scale_with_its_centre() {
        let mut f = frame(vec![agent(
            [-100.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            AgentState::Active,
        )]);
        f.scenery = Scenery::Target {
            pos: [0.0, 0.0, 0.0],
            r: 6.5,
        };
        let mut scene = Scene::default();
        scene.push(f);
        let st = ViewState::new("x");
        let area = Rect::new(0, 0, 80, 24);
        let mut buf = Buffer::empty(area);
        draw(&scene, &st, &RunStatus::Live, area, &mut buf);
        let vp = Viewport::fit(scene.frame.as_ref().unwrap(), &st, 80 - PANEL, 22);
        let (c, r) = vp.cell((0.0, 0.0)).unwrap();
        assert_eq!(buf[(c, r + 1)].symbol(), "+");
        let (c, r) = vp.cell((6.4, 0.0)).unwrap();
        assert_eq!(buf[(c, r + 1)].symbol(), "o", "{}", text(&buf));
        let (c, r) = vp.cell((-100.0, 0.0)).unwrap();
        assert_eq!(buf[(c, r + 1)].symbol(), "→");
        assert!(!text(&buf).contains('┌'), "no arena in a target run");
    }
}
