//! Drawing the view: a pure function of (scene, view state, status, area) into a
//! ratatui buffer, so that every part of it is unit-tested with a `TestBackend` or a
//! bare `Buffer`. Also the projection (top or side view), zoom and pan, and the heading
//! glyphs.
//! Not for: input, timing or terminals (see `mod.rs`), where frames come from (see
//! `live` and `replay`).

use super::model::{AgentState, Frame, RunStatus, Scene, Scenery};
use ratatui::buffer::Buffer;
use ratatui::layout::{Position, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::widgets::{Sparkline, Widget};

/// Top view (x, y) or side view (x, z).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Projection {
    Top,
    Side,
}

impl Projection {
    /// The two screen coordinates (right, up) of a point.
    pub fn project(self, p: [f64; 3]) -> (f64, f64) {
        match self {
            Projection::Top => (p[0], p[1]),
            Projection::Side => (p[0], p[2]),
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Projection::Top => "top view x-y",
            Projection::Side => "side view x-z",
        }
    }
}

/// What the user chose with the keys.
#[derive(Debug, Clone, PartialEq)]
pub struct ViewState {
    /// 1 = everything fits; 2 = twice as close.
    pub zoom: f64,
    /// Offset of the view's centre from the fitted centre (m), in screen coordinates.
    pub pan: (f64, f64),
    /// Centre on the flock's centre of mass.
    pub follow: bool,
    pub trails: bool,
    pub projection: Projection,
    /// The display is frozen (the run goes on).
    pub paused: bool,
    /// What the title calls the source: a run id or a directory.
    pub title: String,
}

impl ViewState {
    pub fn new(title: &str) -> ViewState {
        ViewState {
            zoom: 1.0,
            pan: (0.0, 0.0),
            follow: false,
            trails: true,
            projection: Projection::Top,
            paused: false,
            title: title.to_string(),
        }
    }

    pub const MAX_ZOOM: f64 = 256.0;
    pub const MIN_ZOOM: f64 = 1.0 / 16.0;

    pub fn zoom_by(&mut self, f: f64) {
        self.zoom = (self.zoom * f).clamp(Self::MIN_ZOOM, Self::MAX_ZOOM);
    }

    /// Pans by a fraction of the visible width / height.
    pub fn pan_by(&mut self, vp: &Viewport, dx: f64, dy: f64) {
        self.pan.0 += dx * vp.m_per_col * vp.cols as f64;
        self.pan.1 += dy * vp.m_per_row() * vp.rows as f64;
    }

    /// Back to the fitted view.
    pub fn reset(&mut self) {
        self.zoom = 1.0;
        self.pan = (0.0, 0.0);
        self.follow = false;
    }
}

/// Terminal cells are about twice as tall as wide.
pub const CELL_ASPECT: f64 = 2.0;

/// The mapping from metres (screen coordinates) to cells of an area.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Viewport {
    /// The point at the area's centre (m).
    pub centre: (f64, f64),
    /// Metres per column; a row is [`CELL_ASPECT`] times that.
    pub m_per_col: f64,
    pub cols: u16,
    pub rows: u16,
}

impl Viewport {
    pub fn m_per_row(&self) -> f64 {
        self.m_per_col * CELL_ASPECT
    }

    /// The cell (column, row from the top) of a point, if it is inside.
    pub fn cell(&self, (u, v): (f64, f64)) -> Option<(u16, u16)> {
        let c = (u - self.centre.0) / self.m_per_col + self.cols as f64 / 2.0;
        let r = self.rows as f64 / 2.0 - (v - self.centre.1) / self.m_per_row();
        if c.is_finite() && r.is_finite() && c >= 0.0 && r >= 0.0 {
            let (c, r) = (c.floor(), r.floor());
            if c < self.cols as f64 && r < self.rows as f64 {
                return Some((c as u16, r as u16));
            }
        }
        None
    }

    /// The point at the centre of cell (column, row).
    pub fn point(&self, col: u16, row: u16) -> (f64, f64) {
        (
            self.centre.0 + (col as f64 + 0.5 - self.cols as f64 / 2.0) * self.m_per_col,
            self.centre.1 - (row as f64 + 0.5 - self.rows as f64 / 2.0) * self.m_per_row(),
        )
    }

    /// The view of `frame` in a `cols` x `rows` area under `st`: everything (scenery and
    /// agents) fits at zoom 1, with a margin.
    pub fn fit(frame: &Frame, st: &ViewState, cols: u16, rows: u16) -> Viewport {
        let pr = st.projection;
        let mut lo = (f64::INFINITY, f64::INFINITY);
        let mut hi = (f64::NEG_INFINITY, f64::NEG_INFINITY);
        let mut add = |(u, v): (f64, f64)| {
            if u.is_finite() && v.is_finite() {
                lo = (lo.0.min(u), lo.1.min(v));
                hi = (hi.0.max(u), hi.1.max(v));
            }
        };
        match frame.scenery {
            Scenery::Arena { size } => {
                let h = size / 2.0;
                add((-h, -h));
                add((h, h));
            }
            Scenery::Target { pos, r } => {
                let (u, v) = pr.project(pos);
                add((u - r, v - r));
                add((u + r, v + r));
            }
        }
        for a in &frame.agents {
            add(pr.project(a.pos));
        }
        if !lo.0.is_finite() {
            lo = (-1.0, -1.0);
            hi = (1.0, 1.0);
        }
        let (cols, rows) = (cols.max(1), rows.max(1));
        let w = (hi.0 - lo.0).max(1.0) * 1.1;
        let h = (hi.1 - lo.1).max(1.0) * 1.1;
        let m_per_col = (w / cols as f64).max(h / (rows as f64 * CELL_ASPECT)) / st.zoom;
        let fitted = ((lo.0 + hi.0) / 2.0, (lo.1 + hi.1) / 2.0);
        let base = if st.follow {
            centre_of_mass(frame, pr).unwrap_or(fitted)
        } else {
            fitted
        };
        Viewport {
            centre: (base.0 + st.pan.0, base.1 + st.pan.1),
            m_per_col,
            cols,
            rows,
        }
    }
}

/// The centre of mass of the agents in flight (all agents if none is).
pub fn centre_of_mass(frame: &Frame, pr: Projection) -> Option<(f64, f64)> {
    let pick = |only_active: bool| {
        let mut n = 0.0;
        let mut s = (0.0, 0.0);
        for a in &frame.agents {
            if !only_active || a.state == AgentState::Active {
                let (u, v) = pr.project(a.pos);
                s = (s.0 + u, s.1 + v);
                n += 1.0;
            }
        }
        (n > 0.0).then(|| (s.0 / n, s.1 / n))
    };
    pick(true).or_else(|| pick(false))
}

/// The glyph of an agent flying with screen velocity (u, v): one of eight arrows, or a
/// dot when it (nearly) stands still.
pub fn heading_glyph((u, v): (f64, f64)) -> char {
    const ARROWS: [char; 8] = ['→', '↗', '↑', '↖', '←', '↙', '↓', '↘'];
    if !(u.is_finite() && v.is_finite()) || u.hypot(v) < 0.05 {
        return '•';
    }
    let a = v.atan2(u); // (-π, π]
    let k = ((a / std::f64::consts::FRAC_PI_4).round() as i64).rem_euclid(8);
    ARROWS[k as usize]
}

/// The glyph and style of an agent.
pub fn agent_glyph(state: AgentState, screen_vel: (f64, f64)) -> (char, Style) {
    match state {
        AgentState::Active => (
            heading_glyph(screen_vel),
            Style::default()
                .fg(Color::Cyan)
                .add_modifier(Modifier::BOLD),
        ),
        AgentState::Waiting => ('·', Style::default().fg(Color::Gray)),
        AgentState::Down => (
            'X',
            Style::default().fg(Color::Red).add_modifier(Modifier::BOLD),
        ),
        AgentState::Failsafe => (
            'H',
            Style::default()
                .fg(Color::Yellow)
                .add_modifier(Modifier::BOLD),
        ),
    }
}

fn put(buf: &mut Buffer, area: Rect, (c, r): (u16, u16), ch: char, style: Style) {
    if let Some(cell) = buf.cell_mut(Position::new(area.x + c, area.y + r)) {
        cell.set_char(ch).set_style(style);
    }
}

fn put_str(buf: &mut Buffer, x: u16, y: u16, s: &str, max: u16, style: Style) {
    buf.set_stringn(x, y, s, max as usize, style);
}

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

fn draw_map(scene: &Scene, f: &Frame, st: &ViewState, r: Rect, buf: &mut Buffer) {
    let vp = Viewport::fit(f, st, r.width, r.height);
    let pr = st.projection;
    let wall = Style::default().fg(Color::DarkGray);
    match f.scenery {
        Scenery::Arena { size } => {
            let h = size / 2.0;
            draw_rect(buf, r, &vp, (-h, -h), (h, h), wall);
        }
        Scenery::Target { pos, r: radius } => {
            let c = pr.project(pos);
            let steps = 96;
            for k in 0..steps {
                let a = k as f64 / steps as f64 * std::f64::consts::TAU;
                if let Some(cell) = vp.cell((c.0 + radius * a.cos(), c.1 + radius * a.sin())) {
                    put(buf, r, cell, 'o', Style::default().fg(Color::Magenta));
                }
            }
            if let Some(cell) = vp.cell(c) {
                put(buf, r, cell, '+', Style::default().fg(Color::Magenta));
            }
        }
    }
    if st.trails {
        let trail = Style::default().fg(Color::Blue);
        // The newest trail point is the frame itself.
        let n = scene.trails.len().saturating_sub(1);
        for past in scene.trails.iter().take(n) {
            for p in past {
                if let Some(cell) = vp.cell(pr.project(*p)) {
                    put(buf, r, cell, '·', trail);
                }
            }
        }
    }
    // Flying agents first, so that a marked (down, failsafe) agent is never hidden.
    for pass in [true, false] {
        for a in &f.agents {
            if (a.state == AgentState::Active) != pass {
                continue;
            }
            if let Some(cell) = vp.cell(pr.project(a.pos)) {
                let (ch, style) = agent_glyph(a.state, pr.project(a.vel));
                put(buf, r, cell, ch, style);
            }
        }
    }
}

/// A scale bar of at most `max_cells` columns: "├──┤ 20 m".
pub fn scale_bar(m_per_col: f64, max_cells: u16) -> String {
    let scale = nice_length(m_per_col * max_cells.max(2) as f64);
    let cells = ((scale / m_per_col).round() as usize).clamp(2, max_cells.max(2) as usize);
    format!("├{}┤ {}", "─".repeat(cells - 2), fmt_len(scale))
}

/// A length of the form 1, 2 or 5 × 10^k not above `x` (or `x` when that fails).
pub fn nice_length(x: f64) -> f64 {
    if !(x.is_finite() && x > 0.0) {
        return 1.0;
    }
    let p = 10f64.powf(x.log10().floor());
    for m in [5.0, 2.0, 1.0] {
        if m * p <= x {
            return m * p;
        }
    }
    p
}

fn fmt_len(m: f64) -> String {
    if m >= 1000.0 {
        format!("{} km", m / 1000.0)
    } else if m >= 1.0 {
        format!("{m} m")
    } else {
        format!("{} cm", (m * 100.0).round())
    }
}

fn draw_rect(
    buf: &mut Buffer,
    r: Rect,
    vp: &Viewport,
    lo: (f64, f64),
    hi: (f64, f64),
    style: Style,
) {
    // Walk the edges cell by cell (half a cell at a time so no cell is skipped).
    let mut edge = |from: (f64, f64), to: (f64, f64), ch: char| {
        let len_cells = ((to.0 - from.0) / vp.m_per_col)
            .abs()
            .max(((to.1 - from.1) / vp.m_per_row()).abs());
        if !len_cells.is_finite() {
            return;
        }
        let n = (len_cells * 2.0).ceil().clamp(1.0, 20_000.0) as usize;
        for k in 0..=n {
            let s = k as f64 / n as f64;
            let p = (from.0 + (to.0 - from.0) * s, from.1 + (to.1 - from.1) * s);
            if let Some(cell) = vp.cell(p) {
                put(buf, r, cell, ch, style);
            }
        }
    };
    edge((lo.0, hi.1), (hi.0, hi.1), '─');
    edge((lo.0, lo.1), (hi.0, lo.1), '─');
    edge((lo.0, lo.1), (lo.0, hi.1), '│');
    edge((hi.0, lo.1), (hi.0, hi.1), '│');
    for (p, ch) in [
        ((lo.0, hi.1), '┌'),
        ((hi.0, hi.1), '┐'),
        ((lo.0, lo.1), '└'),
        ((hi.0, lo.1), '┘'),
    ] {
        if let Some(cell) = vp.cell(p) {
            put(buf, r, cell, ch, style);
        }
    }
}

/// The top of a sparkline's scale.
pub const SPARK_MAX: u64 = 1000;

/// Sparkline heights of `v` on the fixed scale `[lo, hi]` (clamped; NaN is 0).
pub fn spark_fixed(v: &[f64], lo: f64, hi: f64) -> Vec<u64> {
    v.iter()
        .map(|&x| {
            let s = ((x - lo) / (hi - lo)).clamp(0.0, 1.0);
            if s.is_finite() {
                (s * SPARK_MAX as f64).round() as u64
            } else {
                0
            }
        })
        .collect()
}

/// Sparkline heights of `v` scaled to its own range, so that changes show: the lowest
/// value gets a sliver, the highest the full height, a constant series half of it.
pub fn spark_auto(v: &[f64]) -> Vec<u64> {
    let finite = v.iter().copied().filter(|x| x.is_finite());
    let lo = finite.clone().fold(f64::INFINITY, f64::min);
    let hi = finite.fold(f64::NEG_INFINITY, f64::max);
    if lo >= hi {
        return v
            .iter()
            .map(|x| if x.is_finite() { SPARK_MAX / 2 } else { 0 })
            .collect();
    }
    v.iter()
        .map(|&x| {
            if x.is_finite() {
                1 + ((x - lo) / (hi - lo) * (SPARK_MAX - 1) as f64).round() as u64
            } else {
                0
            }
        })
        .collect()
}

fn fmt_opt(x: Option<f64>, unit: &str) -> String {
    x.map_or("-".to_string(), |v| format!("{v:.2}{unit}"))
}

fn draw_panel(scene: &Scene, f: &Frame, st: &ViewState, map: Rect, r: Rect, buf: &mut Buffer) {
    let x = r.x + 1;
    let w = r.width.saturating_sub(1);
    let mut y = r.y;
    let label = Style::default().add_modifier(Modifier::BOLD);
    let mut line = |y: &mut u16, s: String, style: Style| {
        if *y < r.bottom() {
            put_str(buf, x, *y, &s, w, style);
            *y += 1;
        }
    };
    let end = if f.duration > 0.0 {
        format!(" / {:.0}", f.duration)
    } else {
        String::new()
    };
    line(&mut y, format!("t {:.1}{end} s", f.t), label);
    let n = f.agents.len();
    match &f.live {
        Some(l) => {
            let speedup = if l.wall_s > 0.0 {
                format!("x{:.1}", f.t / l.wall_s)
            } else {
                "-".to_string()
            };
            line(
                &mut y,
                format!(
                    "speed-up {speedup} {}",
                    if l.realtime { "realtime" } else { "lockstep" }
                ),
                Style::default(),
            );
            line(
                &mut y,
                if l.joining {
                    format!("joining {}/{n}", l.alive)
                } else {
                    format!("alive {}/{n}", l.alive)
                },
                Style::default(),
            );
            line(
                &mut y,
                format!("restarts {} (down {})", l.rejoins, l.downs),
                Style::default(),
            );
            line(
                &mut y,
                format!("late ticks {}", l.late_ticks),
                Style::default(),
            );
        }
        None => {
            line(&mut y, format!("agents {n}"), Style::default());
        }
    }
    let vp = Viewport::fit(f, st, map.width, map.height);
    line(
        &mut y,
        scale_bar(vp.m_per_col, 12),
        Style::default().fg(Color::Gray),
    );
    let count = |s: AgentState| f.agents.iter().filter(|a| a.state == s).count();
    let (down, failsafe) = (count(AgentState::Down), count(AgentState::Failsafe));
    if down + failsafe > 0 {
        line(
            &mut y,
            format!("X down {down}  H failsafe {failsafe}"),
            Style::default().fg(Color::Yellow),
        );
    }
    let remaining = r.bottom().saturating_sub(y);
    // Four figures, each a label line and a sparkline of the rows left.
    let spark_h = ((remaining / 4).saturating_sub(1)).clamp(0, 3);
    let hist = &scene.history;
    let width = w as usize;
    let window = |g: &dyn Fn(&super::model::Figures) -> f64| -> Vec<f64> {
        let start = hist.len().saturating_sub(width);
        hist.iter().skip(start).map(g).collect()
    };
    let figs: [(String, Vec<u64>, Color); 4] = [
        (
            format!("ψ_scal {:.3}", f.psi_scal),
            spark_fixed(&window(&|h| h.psi_scal), 0.0, 1.0),
            Color::Green,
        ),
        (
            format!("ψ_vel {:.2} m/s", f.psi_vel),
            spark_auto(&window(&|h| h.psi_vel)),
            Color::Cyan,
        ),
        (
            format!("min dist {}", fmt_opt(f.min_dist, " m")),
            spark_auto(&window(&|h| h.min_dist.unwrap_or(f64::NAN))),
            Color::Yellow,
        ),
        (
            format!("collisions {}", f.collisions),
            spark_auto(&window(&|h| h.collisions as f64)),
            Color::Red,
        ),
    ];
    for (title, data, color) in figs {
        if y >= r.bottom() {
            break;
        }
        put_str(buf, x, y, &title, w, label);
        y += 1;
        if spark_h > 0 && y + spark_h <= r.bottom() {
            let sp = Sparkline::default()
                .data(&data)
                .max(SPARK_MAX)
                .style(Style::default().fg(color));
            sp.render(Rect::new(x, y, w, spark_h), buf);
            y += spark_h;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::model::{Agent, LiveFigures};
    use super::*;

    fn frame(agents: Vec<Agent>) -> Frame {
        Frame {
            t: 12.5,
            duration: 60.0,
            dims: 2,
            agents,
            scenery: Scenery::Arena { size: 100.0 },
            scenario: "flocking",
            psi_scal: 0.9,
            psi_vel: 1.8,
            min_dist: Some(4.25),
            collisions: 3,
            live: Some(LiveFigures {
                alive: 2,
                downs: 1,
                rejoins: 1,
                late_ticks: 7,
                wall_s: 2.5,
                realtime: false,
                joining: false,
            }),
        }
    }

    fn agent(pos: [f64; 3], vel: [f64; 3], state: AgentState) -> Agent {
        Agent { pos, vel, state }
    }

    fn text(buf: &Buffer) -> String {
        let a = buf.area;
        let mut s = String::new();
        for y in a.top()..a.bottom() {
            for x in a.left()..a.right() {
                s.push_str(buf[(x, y)].symbol());
            }
            s.push('\n');
        }
        s
    }

    #[test]
    fn heading_glyphs_point_where_the_agent_flies() {
        assert_eq!(heading_glyph((1.0, 0.0)), '→');
        assert_eq!(heading_glyph((0.0, 1.0)), '↑');
        assert_eq!(heading_glyph((-1.0, 0.0)), '←');
        assert_eq!(heading_glyph((0.0, -1.0)), '↓');
        assert_eq!(heading_glyph((1.0, 1.0)), '↗');
        assert_eq!(heading_glyph((-1.0, 1.0)), '↖');
        assert_eq!(heading_glyph((-1.0, -1.0)), '↙');
        assert_eq!(heading_glyph((1.0, -1.0)), '↘');
        // The boundary between two glyphs lies at 22.5°.
        let d = |deg: f64| (deg.to_radians().cos(), deg.to_radians().sin());
        assert_eq!(heading_glyph(d(20.0)), '→');
        assert_eq!(heading_glyph(d(25.0)), '↗');
        assert_eq!(heading_glyph(d(-170.0)), '←');
        assert_eq!(heading_glyph((0.0, 0.0)), '•');
        assert_eq!(heading_glyph((f64::NAN, 1.0)), '•');
    }

    #[test]
    fn projection_picks_the_axes() {
        let p = [1.0, 2.0, 3.0];
        assert_eq!(Projection::Top.project(p), (1.0, 2.0));
        assert_eq!(Projection::Side.project(p), (1.0, 3.0));
    }

    #[test]
    fn viewport_maps_points_to_cells_and_back() {
        let vp = Viewport {
            centre: (0.0, 0.0),
            m_per_col: 1.0,
            cols: 40,
            rows: 20,
        };
        assert_eq!(vp.cell((0.0, 0.0)), Some((20, 10)));
        // Up is a smaller row; a row is 2 m.
        assert_eq!(vp.cell((0.0, 2.5)), Some((20, 8)));
        assert_eq!(vp.cell((-20.0, 19.9)), Some((0, 0)));
        assert_eq!(vp.cell((20.0, 0.0)), None);
        assert_eq!(vp.cell((0.0, -20.1)), None);
        assert_eq!(vp.cell((f64::NAN, 0.0)), None);
        for (c, r) in [(0, 0), (39, 19), (7, 13)] {
            assert_eq!(vp.cell(vp.point(c, r)), Some((c, r)));
        }
    }

    #[test]
    fn fit_zoom_pan_and_follow() {
        let f = frame(vec![
            agent([10.0, 0.0, 0.0], [1.0, 0.0, 0.0], AgentState::Active),
            agent([30.0, 10.0, 0.0], [1.0, 0.0, 0.0], AgentState::Active),
        ]);
        let mut st = ViewState::new("t");
        let vp = Viewport::fit(&f, &st, 60, 20);
        // The 100 m arena fits: its corners are inside, the centre is the origin.
        assert_eq!(vp.centre, (0.0, 0.0));
        assert!(vp.cell((-50.0, -50.0)).is_some() && vp.cell((50.0, 50.0)).is_some());
        // 110 m over 20 rows of 2 cells' height: the height decides.
        assert!(
            (vp.m_per_col - 110.0 / 40.0).abs() < 1e-9,
            "{}",
            vp.m_per_col
        );
        st.zoom_by(2.0);
        let z = Viewport::fit(&f, &st, 60, 20);
        assert!((z.m_per_col - vp.m_per_col / 2.0).abs() < 1e-12);
        assert!(
            z.cell((-50.0, -50.0)).is_none(),
            "zoomed in, the corner is out"
        );
        st.pan_by(&z, 0.5, 0.0);
        let p = Viewport::fit(&f, &st, 60, 20);
        assert!((p.centre.0 - z.m_per_col * 30.0).abs() < 1e-9);
        st.reset();
        st.follow = true;
        let c = Viewport::fit(&f, &st, 60, 20);
        assert_eq!(c.centre, (20.0, 5.0));
        // Followed without active agents: centre of all of them.
        let mut g = f.clone();
        g.agents[0].state = AgentState::Down;
        assert_eq!(centre_of_mass(&g, Projection::Top), Some((30.0, 10.0)));
        st.zoom_by(1e9);
        assert_eq!(st.zoom, ViewState::MAX_ZOOM);
    }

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

    #[test]
    fn scale_bars_match_the_zoom() {
        assert_eq!(scale_bar(2.0, 12), "├────────┤ 20 m");
        assert_eq!(scale_bar(0.5, 12), "├────────┤ 5 m");
        assert!(scale_bar(1e-3, 12).ends_with("1 cm"));
    }

    #[test]
    fn sparklines_scale_to_show_change() {
        assert_eq!(
            spark_fixed(&[0.0, 0.5, 1.0, 2.0, -1.0, f64::NAN], 0.0, 1.0),
            vec![0, 500, 1000, 1000, 0, 0]
        );
        assert_eq!(spark_auto(&[2.0, 3.0, 4.0]), vec![1, 501, 1000]);
        assert_eq!(spark_auto(&[7.0, 7.0]), vec![500, 500]);
        assert_eq!(spark_auto(&[f64::NAN, 1.0, 2.0]), vec![0, 1, 1000]);
        assert_eq!(spark_auto(&[]), Vec::<u64>::new());
    }

    #[test]
    fn nice_lengths() {
        assert_eq!(nice_length(7.3), 5.0);
        assert_eq!(nice_length(23.0), 20.0);
        assert_eq!(nice_length(100.0), 100.0);
        assert_eq!(nice_length(0.3), 0.2);
    }
}
