//! The figures panel beside the map: the run's time and liveness, a scale bar, and
//! its order parameters with sparklines of their recent past.
//! Not for: the map (see `map`).

use super::cells::put_str;
use super::model::{AgentState, Figures, Frame, Scene};
use super::viewport::{ViewState, Viewport};
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::{Color, Modifier, Style};
use ratatui::widgets::{Sparkline, Widget};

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

/// The figures panel: time, speed-up and liveness, a scale bar, the marked agents,
/// then ψ_scal, ψ_vel, the minimum distance and the collisions with their sparklines.
pub(super) fn draw_panel(
    scene: &Scene,
    f: &Frame,
    st: &ViewState,
    map: Rect,
    r: Rect,
    buf: &mut Buffer,
) {
    let y = draw_status(f, st, map, r, buf);
    draw_figures(scene, f, r, y, buf);
}

/// The lines at the top of the panel; returns the row below them.
fn draw_status(f: &Frame, st: &ViewState, map: Rect, r: Rect, buf: &mut Buffer) -> u16 {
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
                format!("speed-up {speedup} {}", l.mode),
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
    y
}

/// The four figures from row `y` down, each a label line and a sparkline of the rows
/// left.
fn draw_figures(scene: &Scene, f: &Frame, r: Rect, mut y: u16, buf: &mut Buffer) {
    let x = r.x + 1;
    let w = r.width.saturating_sub(1);
    let label = Style::default().add_modifier(Modifier::BOLD);
    let remaining = r.bottom().saturating_sub(y);
    // Four figures, each a label line and a sparkline of the rows left.
    let spark_h = ((remaining / 4).saturating_sub(1)).clamp(0, 3);
    let hist = &scene.history;
    let width = w as usize;
    let window = |g: &dyn Fn(&Figures) -> f64| -> Vec<f64> {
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
    use super::*;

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
