//! The trajectories figure of a run (`trajectories.{png,svg}`): the agents' x–y paths
//! from `trajectory.csv` with their final velocities as arrows, as in the paper's
//! Fig. 2, over the arena or the target with its radii.
//! Not for: the order parameters (see `timeseries`).

use super::figure::{along, font, legend, legend_line, page, s, tick, Chart, Drawn, Figure};
use super::read::input;
use super::run_info::RunInfo;
use super::style::{colour, min_max, num, pad};
use crate::error::Result;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use std::path::Path;
use swarm_rundir::trajectory;

/// Pixel size (width, height) of `trajectories.png`.
pub const TRAJECTORIES_SIZE: (u32, u32) = (1000, 1000);
/// Most vertices kept of all agents' paths together (each path keeps at least 200).
const MAX_PATH_POINTS: usize = 400_000;

/// One agent's recorded x–y path (decimated) and its last state.
#[derive(Debug, Clone, Default)]
pub(super) struct Track {
    pts: Vec<(f64, f64)>,
    last: (f64, f64),
    last_v: (f64, f64),
    samples: u64,
    /// Samples to pass over before the next one is kept.
    skip: u64,
}

/// Reads trajectory.csv row by row (`swarm_rundir::trajectory::rows`), keeping every k-th sample of each agent so that
/// long runs of many agents stay within [`MAX_PATH_POINTS`], and each agent's last state.
/// A truncated last line (an interrupted run) is ignored.
pub(super) fn read_trajectory(path: &Path, info: &RunInfo) -> Result<(Vec<Track>, f64)> {
    let rows = trajectory::rows(path)?;
    let samples = if info.interval > 0.0 {
        (info.duration / info.interval).floor() + 1.0
    } else {
        1.0
    };
    let per_agent = (MAX_PATH_POINTS / info.agents.max(1) as usize).max(200) as f64;
    let stride = (samples / per_agent).ceil().max(1.0) as u64;
    let mut tracks: Vec<Track> = vec![Track::default(); info.agents as usize];
    let mut t_end = 0.0f64;
    for row in rows {
        let row = row?;
        let id = row.agent as usize;
        if id >= tracks.len() {
            if id > 10_000_000 {
                return input(format!("{}: agent id {id} is implausible", path.display()));
            }
            tracks.resize(id + 1, Track::default());
        }
        let (x, y) = (row.pos[0], row.pos[1]);
        let tr = &mut tracks[id];
        if tr.skip == 0 {
            tr.pts.push((x, y));
            tr.skip = stride;
        }
        tr.skip -= 1;
        tr.samples += 1;
        tr.last = (x, y);
        tr.last_v = (row.vel[0], row.vel[1]);
        t_end = t_end.max(row.t);
    }
    for tr in tracks.iter_mut() {
        if tr.samples > 0 && tr.pts.last() != Some(&tr.last) {
            tr.pts.push(tr.last);
        }
    }
    Ok((tracks, t_end))
}

/// Something drawn on the trajectory plot besides the paths, with its legend entry.
enum Feature {
    /// An outlined square (centre, side), solid or dashed.
    Square((f64, f64), f64, RGBColor, bool, String),
    /// A circle (centre, radius), dashed when `true`.
    Circle((f64, f64), f64, RGBColor, bool, String),
    /// The target point.
    Target((f64, f64), String),
    /// The path of a moving target.
    TargetPath(Vec<(f64, f64)>, String),
}

impl Feature {
    fn label(&self) -> &str {
        match self {
            Feature::Square(.., l)
            | Feature::Circle(.., l)
            | Feature::Target(_, l)
            | Feature::TargetPath(_, l) => l,
        }
    }
}

pub(super) struct TrajectoryFigure {
    title: String,
    subtitle: String,
    tracks: Vec<Track>,
    features: Vec<Feature>,
    /// Velocity arrows scale: metres drawn per m/s.
    arrow_s: f64,
}

impl TrajectoryFigure {
    pub(super) fn new(info: &RunInfo, (tracks, t_end): (Vec<Track>, f64)) -> TrajectoryFigure {
        let features = features(info, t_end);
        let arrow_s = arrow_scale(info, &tracks);
        let dims = if info.dims == 3 {
            " (x–y projection)"
        } else {
            ""
        };
        TrajectoryFigure {
            title: format!("Trajectories{dims}, 0–{} s", num(t_end)),
            subtitle: info.describe(),
            tracks,
            features,
            arrow_s,
        }
    }

    fn bounds(&self) -> (f64, f64, f64, f64) {
        let mut xs: Vec<f64> = Vec::new();
        let mut ys: Vec<f64> = Vec::new();
        for t in &self.tracks {
            for p in &t.pts {
                xs.push(p.0);
                ys.push(p.1);
            }
            if t.samples > 0 {
                xs.push(t.last.0 + t.last_v.0 * self.arrow_s);
                ys.push(t.last.1 + t.last_v.1 * self.arrow_s);
            }
        }
        for f in &self.features {
            match f {
                Feature::Square(c, side, ..) => {
                    xs.extend([c.0 - side / 2.0, c.0 + side / 2.0]);
                    ys.extend([c.1 - side / 2.0, c.1 + side / 2.0]);
                }
                Feature::Circle(c, r, ..) => {
                    xs.extend([c.0 - r, c.0 + r]);
                    ys.extend([c.1 - r, c.1 + r]);
                }
                Feature::Target(c, _) => {
                    xs.push(c.0);
                    ys.push(c.1);
                }
                Feature::TargetPath(p, _) => {
                    xs.extend(p.iter().map(|q| q.0));
                    ys.extend(p.iter().map(|q| q.1));
                }
            }
        }
        let (x0, x1) = min_max(xs).unwrap_or((-1.0, 1.0));
        let (y0, y1) = min_max(ys).unwrap_or((-1.0, 1.0));
        (x0, x1, y0, y1)
    }
}

/// What the trajectory plot shows besides the paths: the arena and the start area, or
/// the start area, the target (at `t_end`) with its radii and its path if it moves.
fn features(info: &RunInfo, t_end: f64) -> Vec<Feature> {
    let grey = RGBColor(110, 110, 110);
    let mut features = Vec::new();
    match info.scenario.as_str() {
        "target" | "hover" => {
            let start = info.target_at(0.0);
            let end = info.target_at(t_end);
            if info.scenario == "target" {
                let c = (
                    info.target_position[0] - swarm_world::TARGET_START_DISTANCE,
                    info.target_position[1],
                );
                features.push(Feature::Square(
                    c,
                    info.init_size,
                    grey,
                    true,
                    format!("start area (init.size = {} m)", num(info.init_size)),
                ));
            }
            if info.target_moves() {
                let path = vec![start, info.target_at(info.moves_after), end];
                features.push(Feature::TargetPath(path, "target path".into()));
            }
            features.push(Feature::Circle(
                end,
                info.r_trg,
                RGBColor(200, 30, 30),
                false,
                format!("radius r_trg = {} m", num(info.r_trg)),
            ));
            features.push(Feature::Circle(
                end,
                2.0 * info.r_com,
                RGBColor(200, 30, 30),
                true,
                format!("radius 2·r_CoM = {} m", num(2.0 * info.r_com)),
            ));
            let label = if info.target_moves() {
                format!("target at t = {} s", num(t_end))
            } else {
                "target".to_string()
            };
            features.push(Feature::Target(end, label));
        }
        _ => {
            features.push(Feature::Square(
                (0.0, 0.0),
                info.arena_size,
                BLACK,
                false,
                format!("arena (R = {} m)", num(info.arena_size)),
            ));
            features.push(Feature::Square(
                (0.0, 0.0),
                info.init_size,
                grey,
                true,
                format!("start area (init.size = {} m)", num(info.init_size)),
            ));
        }
    }
    features
}

/// Metres drawn per m/s of the final-velocity arrows: a round number of seconds of
/// flight, about 10% of the picture for the fastest agent.
fn arrow_scale(info: &RunInfo, tracks: &[Track]) -> f64 {
    let extent = min_max(tracks.iter().flat_map(|t| t.pts.iter().map(|p| p.0)))
        .zip(min_max(
            tracks.iter().flat_map(|t| t.pts.iter().map(|p| p.1)),
        ))
        .map(|((x0, x1), (y0, y1))| (x1 - x0).max(y1 - y0))
        .unwrap_or(info.arena_size)
        .max(info.arena_size * 0.2)
        .max(1.0);
    let vmax = tracks
        .iter()
        .map(|t| t.last_v.0.hypot(t.last_v.1))
        .fold(0.0f64, f64::max)
        .max(info.v_flock * 0.25)
        .max(1e-6);
    nice_down(0.1 * extent / vmax)
}

/// The largest of 1, 2, 5 × 10^k not above `v` (for arrow scales).
fn nice_down(v: f64) -> f64 {
    if !(v > 0.0 && v.is_finite()) {
        return 1.0;
    }
    let p = 10f64.powf(v.log10().floor());
    let m = v / p;
    let k = if m >= 5.0 {
        5.0
    } else if m >= 2.0 {
        2.0
    } else {
        1.0
    };
    k * p
}

/// The path without vertices closer than about one pixel (`px` metres) to the last one
/// kept: sub-pixel segments draw as dotted lines in the bitmap backend.
fn simplify(p: &[(f64, f64)], px: f64) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = Vec::with_capacity(p.len());
    for (k, q) in p.iter().enumerate() {
        let keep = match out.last() {
            None => true,
            Some(l) => k + 1 == p.len() || (q.0 - l.0).hypot(q.1 - l.1) >= 1.5 * px,
        };
        if keep {
            out.push(*q);
        }
    }
    out
}

fn circle_pts(c: (f64, f64), r: f64) -> Vec<(f64, f64)> {
    (0..=180)
        .map(|i| {
            let a = i as f64 / 180.0 * std::f64::consts::TAU;
            (c.0 + r * a.cos(), c.1 + r * a.sin())
        })
        .collect()
}

fn square_pts(c: (f64, f64), side: f64) -> Vec<(f64, f64)> {
    let h = side / 2.0;
    vec![
        (c.0 - h, c.1 - h),
        (c.0 + h, c.1 - h),
        (c.0 + h, c.1 + h),
        (c.0 - h, c.1 + h),
        (c.0 - h, c.1 - h),
    ]
}

const TRAJ_MARGIN: u32 = 20;
const TRAJ_X_LABEL: u32 = 60;
const TRAJ_Y_LABEL: u32 = 80;

impl Figure for TrajectoryFigure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Drawn {
        let area = page(root, &self.title, &self.subtitle)?;
        let (mut chart, scale) = self.layout(&area)?;
        // What the legend should not cover.
        let mut avoid: Vec<(f64, f64)> = Vec::new();
        self.draw_features(&mut chart, &mut avoid)?;
        self.draw_paths(&mut chart, &mut avoid, scale)?;
        // Final velocities as arrows, drawn over every path.
        self.draw_velocities(&mut chart, &mut avoid)?;
        self.draw_target(&mut chart)?;
        self.draw_legend(&mut chart, &avoid)
    }
}

/// The stages of drawing the trajectories, in order.
impl TrajectoryFigure {
    /// The chart with its axes: equal scaling, the shorter data range widened to the
    /// plot area's aspect. Returns it with its metres per pixel.
    fn layout<'a, DB: DrawingBackend + 'a>(
        &self,
        area: &'a DrawingArea<DB, Shift>,
    ) -> Drawn<(Chart<'a, DB>, f64)> {
        let (w, h) = area.dim_in_pixel();
        let pw = w.saturating_sub(2 * TRAJ_MARGIN + TRAJ_Y_LABEL).max(10) as f64;
        let ph = h.saturating_sub(2 * TRAJ_MARGIN + TRAJ_X_LABEL).max(10) as f64;
        let (x0, x1, y0, y1) = self.bounds();
        let (x0, x1) = pad(x0, x1, 0.04);
        let (y0, y1) = pad(y0, y1, 0.04);
        let scale = ((x1 - x0) / pw).max((y1 - y0) / ph);
        let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
        let (hx, hy) = (scale * pw / 2.0, scale * ph / 2.0);
        let mut chart = ChartBuilder::on(area)
            .margin(TRAJ_MARGIN)
            .x_label_area_size(TRAJ_X_LABEL)
            .y_label_area_size(TRAJ_Y_LABEL)
            .build_cartesian_2d((cx - hx)..(cx + hx), (cy - hy)..(cy + hy))
            .map_err(s)?;
        chart
            .configure_mesh()
            .x_desc("x (m)")
            .y_desc("y (m)")
            .x_label_formatter(&tick)
            .y_label_formatter(&tick)
            .label_style(font(18))
            .axis_desc_style(font(22))
            .bold_line_style(BLACK.mix(0.12))
            .light_line_style(BLACK.mix(0.04))
            .draw()
            .map_err(s)?;
        Ok((chart, scale))
    }

    /// Line width of the paths: thinner for many agents.
    fn line_width(&self) -> u32 {
        if self.tracks.len() <= 30 {
            2
        } else {
            1
        }
    }

    /// The scenery (arena, start area, target radii and path) as outlines.
    fn draw_features<'a, DB: DrawingBackend + 'a>(
        &self,
        chart: &mut Chart<'a, DB>,
        avoid: &mut Vec<(f64, f64)>,
    ) -> Drawn {
        for f in &self.features {
            match f {
                Feature::Square(c, _, col, dashed, label)
                | Feature::Circle(c, _, col, dashed, label) => {
                    // A square outline is sampled along its edges for the legend placement,
                    // a circle by its own points; both are drawn the same way.
                    let (pts, dash, sampled) = if let Feature::Square(_, side, ..) = f {
                        let pts = square_pts(*c, *side);
                        let sampled = along(&pts, 40);
                        (pts, 10, sampled)
                    } else if let Feature::Circle(_, r, ..) = f {
                        let pts = circle_pts(*c, *r);
                        (pts.clone(), 8, pts)
                    } else {
                        continue;
                    };
                    avoid.extend(sampled);
                    let style = col.stroke_width(2);
                    if *dashed {
                        chart
                            .draw_series(DashedLineSeries::new(pts, dash, 6, style))
                            .map_err(s)?
                            .label(label)
                            .legend(move |(x, y)| {
                                DashedPathElement::new(vec![(x, y), (x + 24, y)], 8, 4, style)
                            });
                    } else {
                        chart
                            .draw_series(LineSeries::new(pts, style))
                            .map_err(s)?
                            .label(label)
                            .legend(legend_line(style));
                    }
                }
                Feature::TargetPath(p, label) => {
                    let style = RGBColor(200, 30, 30).mix(0.6).stroke_width(2);
                    chart
                        .draw_series(DashedLineSeries::new(p.clone(), 4, 4, style))
                        .map_err(s)?
                        .label(label)
                        .legend(move |(x, y)| {
                            DashedPathElement::new(vec![(x, y), (x + 24, y)], 4, 4, style)
                        });
                }
                Feature::Target(..) => {}
            }
        }
        Ok(())
    }

    /// Each agent's path, with an open circle at its start.
    fn draw_paths<'a, DB: DrawingBackend + 'a>(
        &self,
        chart: &mut Chart<'a, DB>,
        avoid: &mut Vec<(f64, f64)>,
        scale: f64,
    ) -> Drawn {
        let (n, width) = (self.tracks.len(), self.line_width());
        for (i, t) in self.tracks.iter().enumerate() {
            if t.samples == 0 {
                continue;
            }
            let col = colour(i, n);
            let path = simplify(&t.pts, scale);
            avoid.extend(along(&path, 4));
            chart
                .draw_series(LineSeries::new(path, col.stroke_width(width)))
                .map_err(s)?;
            // Start: a small open circle.
            chart
                .draw_series(std::iter::once(Circle::new(
                    t.pts[0],
                    3,
                    col.stroke_width(1),
                )))
                .map_err(s)?;
        }
        Ok(())
    }

    /// Each agent's last position and final velocity as an outlined arrow.
    fn draw_velocities<'a, DB: DrawingBackend + 'a>(
        &self,
        chart: &mut Chart<'a, DB>,
        avoid: &mut Vec<(f64, f64)>,
    ) -> Drawn {
        let (n, width) = (self.tracks.len(), self.line_width());
        let mut arrow_legend = false;
        for (i, t) in self.tracks.iter().enumerate() {
            if t.samples == 0 {
                continue;
            }
            let col = colour(i, n);
            let style = col.stroke_width(width + 1);
            let outline = RGBColor(30, 30, 30).stroke_width(2 * width + 2);
            let p = t.last;
            let tip = (
                p.0 + t.last_v.0 * self.arrow_s,
                p.1 + t.last_v.1 * self.arrow_s,
            );
            let len = (tip.0 - p.0).hypot(tip.1 - p.1);
            avoid.extend(along(&[p, tip], 10));
            chart
                .draw_series(std::iter::once(Circle::new(p, 4, col.filled())))
                .map_err(s)?;
            if len <= 0.0 {
                continue;
            }
            let (ux, uy) = ((tip.0 - p.0) / len, (tip.1 - p.1) / len);
            let hl = 0.35 * len;
            let (ca, sa) = (0.45f64.cos(), 0.45f64.sin());
            let wing = |sgn: f64| {
                let (rx, ry) = (ux * ca - sgn * uy * sa, sgn * ux * sa + uy * ca);
                (tip.0 - hl * rx, tip.1 - hl * ry)
            };
            // A coloured arrow with a dark outline, so it stands out from its own path.
            let segments = [vec![p, tip], vec![wing(1.0), tip, wing(-1.0)]];
            for seg in &segments {
                chart
                    .draw_series(std::iter::once(PathElement::new(seg.clone(), outline)))
                    .map_err(s)?;
            }
            for seg in &segments {
                let series = chart
                    .draw_series(std::iter::once(PathElement::new(seg.clone(), style)))
                    .map_err(s)?;
                if !arrow_legend {
                    arrow_legend = true;
                    series
                        .label(format!(
                            "final velocity (arrow = v × {} s)",
                            num(self.arrow_s)
                        ))
                        .legend(move |(x, y)| {
                            EmptyElement::at((x, y))
                                + PathElement::new(vec![(2, 0), (20, 0)], outline)
                                + PathElement::new(vec![(2, 0), (20, 0)], style)
                                + PathElement::new(vec![(14, -5), (20, 0), (14, 5)], style)
                        });
                }
            }
        }
        Ok(())
    }

    /// The target point, over everything else.
    fn draw_target<'a, DB: DrawingBackend + 'a>(&self, chart: &mut Chart<'a, DB>) -> Drawn {
        for f in &self.features {
            if let Feature::Target(c, label) = f {
                let style = RGBColor(200, 30, 30).stroke_width(3);
                chart
                    .draw_series(std::iter::once(Cross::new(*c, 8, style)))
                    .map_err(s)?
                    .label(label)
                    .legend(move |(x, y)| Cross::new((x + 12, y), 6, style));
            }
        }
        Ok(())
    }

    /// The legend, in the corner that covers the fewest of `avoid`.
    fn draw_legend<'a, DB: DrawingBackend + 'a>(
        &self,
        chart: &mut Chart<'a, DB>,
        avoid: &[(f64, f64)],
    ) -> Drawn {
        let chars = self
            .features
            .iter()
            .map(|f| f.label().chars().count())
            .max()
            .unwrap_or(0);
        legend(chart, avoid, self.features.len() + 1, chars.max(36))
    }
}
