//! The time-series figure of a run (`timeseries.{png,svg}`): ψ_scal, ψ_vel, the
//! minimum and mean nearest-neighbour distances and the collisions against time, from
//! `metrics.csv`, one panel each.
//! Not for: the paths (see `trajectory`).

use super::figure::{along, font, legend, legend_line, page, panel, s, Drawn, Figure};
use super::run_info::RunInfo;
use super::style::{decimate, min_max, num};
use crate::error::Result;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use std::path::Path;
use swarm_rundir::metrics;

/// Pixel size of `timeseries.png`.
pub const TIMESERIES_SIZE: (u32, u32) = (1200, 1400);
/// Most vertices drawn per time series (min/max decimation keeps spikes).
const MAX_SERIES_POINTS: usize = 4000;

/// The order parameters of metrics.csv, each as (t, value) points with the empty fields
/// left out.
#[derive(Debug, Clone, Default)]
pub(super) struct Metrics {
    psi_scal: Vec<(f64, f64)>,
    psi_vel: Vec<(f64, f64)>,
    min_dist: Vec<(f64, f64)>,
    mean_nn: Vec<(f64, f64)>,
    collisions: Vec<(f64, f64)>,
    t_end: f64,
}

pub(super) fn read_metrics(path: &Path) -> Result<Metrics> {
    let rows = metrics::read(path)?;
    let mut m = Metrics::default();
    for r in rows {
        let v = [
            Some(r.psi_scal),
            Some(r.psi_vel),
            r.min_dist,
            r.mean_nn_dist,
            Some(r.collisions as f64),
        ];
        let series = [
            &mut m.psi_scal,
            &mut m.psi_vel,
            &mut m.min_dist,
            &mut m.mean_nn,
            &mut m.collisions,
        ];
        for (s, x) in series.into_iter().zip(v) {
            if let Some(x) = x {
                s.push((r.t, x));
            }
        }
        m.t_end = m.t_end.max(r.t);
    }
    Ok(m)
}

pub(super) struct TimeseriesFigure {
    pub(super) info: RunInfo,
    pub(super) m: Metrics,
}

impl Figure for TimeseriesFigure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Drawn {
        let title = format!("Order parameters against time, 0–{} s", num(self.m.t_end));
        let area = page(root, &title, &self.info.describe())?;
        let panels = area.split_evenly((4, 1));
        let t_end = self.t_end();
        self.draw_psi_scal(&panels[0], t_end)?;
        self.draw_psi_vel(&panels[1], t_end)?;
        self.draw_distances(&panels[2], t_end)?;
        self.draw_collisions(&panels[3], t_end)
    }
}

const BLUE: RGBColor = RGBColor(31, 119, 180);
const ORANGE: RGBColor = RGBColor(255, 127, 14);
const GREY: RGBColor = RGBColor(120, 120, 120);
const RED: RGBColor = RGBColor(214, 39, 40);

/// The panels of the time series, top to bottom.
impl TimeseriesFigure {
    /// The end of the time axis: the last record, or the run's duration if none.
    fn t_end(&self) -> f64 {
        if self.m.t_end > 0.0 {
            self.m.t_end
        } else {
            self.info.duration.max(1.0)
        }
    }

    /// Whether `record.steady_after` falls within the time axis.
    fn shows_steady(&self, t_end: f64) -> bool {
        let steady = self.info.steady_after;
        steady > 0.0 && steady < t_end
    }

    /// The dashed vertical line at `record.steady_after`, from `y0` to `y1`.
    fn steady_line(
        &self,
        y0: f64,
        y1: f64,
    ) -> DashedLineSeries<std::vec::IntoIter<(f64, f64)>, i32> {
        let steady = self.info.steady_after;
        DashedLineSeries::new(vec![(steady, y0), (steady, y1)], 6, 5, GREY.stroke_width(1))
    }

    /// ψ_scal, with the start of the averages.
    fn draw_psi_scal<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        t_end: f64,
    ) -> Drawn {
        let psi = decimate(&self.m.psi_scal, MAX_SERIES_POINTS);
        let mut c = panel(area, t_end, (-1.0, 1.0), "ψ_scal", false, false)?;
        c.draw_series(LineSeries::new(psi.iter().copied(), BLUE.stroke_width(2)))
            .map_err(s)?
            .label("ψ_scal (Eq. 11)")
            .legend(legend_line(BLUE.stroke_width(2)));
        if self.shows_steady(t_end) {
            c.draw_series(self.steady_line(-1.0, 1.0))
                .map_err(s)?
                .label(format!(
                    "averages from t = {} s (record.steady_after)",
                    num(self.info.steady_after)
                ))
                .legend(move |(x, y)| {
                    DashedPathElement::new(vec![(x, y), (x + 24, y)], 6, 4, GREY)
                });
        }
        legend(&mut c, &psi, 2, 48)
    }

    /// ψ_vel, with v_flock.
    fn draw_psi_vel<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>, t_end: f64) -> Drawn {
        let hi = min_max(self.m.psi_vel.iter().map(|p| p.1))
            .map_or(1.0, |r| r.1)
            .max(self.info.v_flock);
        let vel = decimate(&self.m.psi_vel, MAX_SERIES_POINTS);
        let mut c = panel(area, t_end, (0.0, hi * 1.08), "ψ_vel (m/s)", false, false)?;
        c.draw_series(LineSeries::new(vel.iter().copied(), BLUE.stroke_width(2)))
            .map_err(s)?
            .label("ψ_vel (Eq. 12)")
            .legend(legend_line(BLUE.stroke_width(2)));
        c.draw_series(DashedLineSeries::new(
            vec![(0.0, self.info.v_flock), (t_end, self.info.v_flock)],
            6,
            5,
            GREY.stroke_width(1),
        ))
        .map_err(s)?
        .label(format!("v_flock = {} m/s", num(self.info.v_flock)))
        .legend(move |(x, y)| DashedPathElement::new(vec![(x, y), (x + 24, y)], 6, 4, GREY));
        if self.shows_steady(t_end) {
            c.draw_series(self.steady_line(0.0, hi * 1.08)).map_err(s)?;
        }
        legend(&mut c, &vel, 2, 18)
    }

    /// The minimum and the mean nearest-neighbour distance, with the collision distance.
    fn draw_distances<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        t_end: f64,
    ) -> Drawn {
        let hi = min_max(
            self.m
                .min_dist
                .iter()
                .chain(self.m.mean_nn.iter())
                .map(|p| p.1)
                .chain([self.info.collision_distance]),
        )
        .map_or(1.0, |r| r.1)
        .max(1.0);
        let mut c = panel(
            area,
            t_end,
            (0.0, hi * 1.08),
            "minimum distance (m)",
            false,
            false,
        )?;
        if self.m.min_dist.is_empty() {
            c.draw_series(std::iter::once(Text::new(
                "no pairs (one agent)",
                (t_end * 0.4, hi * 0.5),
                font(20),
            )))
            .map_err(s)?;
        }
        let mind = decimate(&self.m.min_dist, MAX_SERIES_POINTS);
        let nn = decimate(&self.m.mean_nn, MAX_SERIES_POINTS);
        c.draw_series(LineSeries::new(mind.iter().copied(), BLUE.stroke_width(2)))
            .map_err(s)?
            .label("minimum pair distance")
            .legend(legend_line(BLUE.stroke_width(2)));
        c.draw_series(LineSeries::new(nn.iter().copied(), ORANGE.stroke_width(1)))
            .map_err(s)?
            .label("mean nearest-neighbour distance")
            .legend(legend_line(ORANGE.stroke_width(2)));
        c.draw_series(DashedLineSeries::new(
            vec![
                (0.0, self.info.collision_distance),
                (t_end, self.info.collision_distance),
            ],
            6,
            5,
            RED.stroke_width(1),
        ))
        .map_err(s)?
        .label(format!(
            "collision distance {} m (metrics.collision_distance)",
            num(self.info.collision_distance)
        ))
        .legend(move |(x, y)| DashedPathElement::new(vec![(x, y), (x + 24, y)], 6, 4, RED));
        let mut avoid = mind;
        avoid.extend(nn);
        avoid.extend(along(
            &[
                (0.0, self.info.collision_distance),
                (t_end, self.info.collision_distance),
            ],
            100,
        ));
        legend(&mut c, &avoid, 3, 50)
    }

    /// The collisions so far, as a step curve.
    fn draw_collisions<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        t_end: f64,
    ) -> Drawn {
        let hi = min_max(self.m.collisions.iter().map(|p| p.1)).map_or(0.0, |r| r.1);
        let hi = (hi * 1.1).max(hi + 1.0);
        let mut c = panel(area, t_end, (0.0, hi), "collisions (count)", true, true)?;
        let pts = decimate(&self.m.collisions, MAX_SERIES_POINTS);
        let mut steps = Vec::with_capacity(pts.len() * 2);
        for (k, p) in pts.iter().enumerate() {
            if k > 0 {
                steps.push((p.0, pts[k - 1].1));
            }
            steps.push(*p);
        }
        let avoid = along(&steps, 4);
        c.draw_series(LineSeries::new(steps, RED.stroke_width(2)))
            .map_err(s)?
            .label("collisions so far")
            .legend(legend_line(RED.stroke_width(2)));
        legend(&mut c, &avoid, 1, 18)
    }
}
