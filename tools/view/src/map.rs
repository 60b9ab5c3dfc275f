//! The map of the view: the arena or the target, the trails, and each agent as a glyph
//! (an arrow along its heading, or its state: waiting, down, failsafe).
//! Not for: the figures beside it (see `panel`) or the bars (see `draw`).

use super::cells::put;
use super::model::{AgentState, Frame, Scene, Scenery};
use super::viewport::{ViewState, Viewport};
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::{Color, Modifier, Style};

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

/// The map: the scenery (arena walls, or the target with its radius), the trails and
/// the agents, flying ones first so that a marked one is never hidden.
pub(super) fn draw_map(scene: &Scene, f: &Frame, st: &ViewState, r: Rect, buf: &mut Buffer) {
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

#[cfg(test)]
mod tests {
    use super::*;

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
}
