//! The figures of a sweep directory (`<metric>.{png,svg}`): every metric of
//! `sweep-summary.csv`, mean ± std, against a varied key, one line per value of another,
//! one figure per combination of the remaining varied keys (as in the paper's Figs. 1, 3
//! and 4).
//! Not for: running the sweep (see `cmd::sweep`).

use super::figure::{along, font, legend, page, s, tick, write_figure, Chart, Drawn, Figure};
use super::read::input;
use super::style::{colour, min_max, num, pad};
use crate::error::{PlotError, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use swarm_rundir::sweep::{SweepSummary, SweepSummaryRow};

/// Pixel size of each sweep figure `<metric>.png`.
pub const SWEEP_SIZE: (u32, u32) = (1100, 750);

/// `(symbol, unit)` of a configuration key, for axis labels and legends.
fn key_symbol(key: &str) -> (&'static str, &'static str) {
    match key {
        "agents" => ("N", ""),
        "duration" => ("duration", "s"),
        "seed" => ("seed", ""),
        "robot.tau_ctrl" => ("τ_CTRL", "s"),
        "robot.a_max" => ("a_max", "m/s²"),
        "robot.v_max" => ("v_max", "m/s"),
        "robot.sensor_period" => ("t_s", "s"),
        "robot.gps_sigma" => ("σ_s", "m²/s²"),
        "robot.outer_noise" => ("σ", "m²/s³"),
        "radio.range" => ("r_c", "m"),
        "radio.delay" => ("t_del", "s"),
        "radio.jitter" => ("radio jitter", "s"),
        "radio.loss" => ("radio loss", ""),
        "radio.neighbour_timeout" => ("neighbour timeout", "s"),
        "flocking.v_flock" => ("v_flock", "m/s"),
        "flocking.repulsion" => ("D", "1/s"),
        "flocking.r0" => ("r_0", "m"),
        "flocking.friction" => ("C_frict", "m²"),
        "flocking.r_min" => ("r_min", "m"),
        "flocking.arena_size" => ("R", "m"),
        "flocking.shill" => ("C_shill", ""),
        "flocking.wall_width" => ("d", "m"),
        "vasarhelyi.v_flock" => ("v_flock (2018)", "m/s"),
        "vasarhelyi.r0_rep" => ("r_0^rep", "m"),
        "vasarhelyi.p_rep" => ("p^rep", "1/s"),
        "vasarhelyi.r0_frict" => ("r_0^frict", "m"),
        "vasarhelyi.c_frict" => ("C^frict", ""),
        "vasarhelyi.v_frict" => ("v^frict", "m/s"),
        "vasarhelyi.p_frict" => ("p^frict", "1/s"),
        "vasarhelyi.a_frict" => ("a^frict", "m/s²"),
        "vasarhelyi.r0_shill" => ("r_0^shill", "m"),
        "vasarhelyi.v_shill" => ("v^shill", "m/s"),
        "vasarhelyi.p_shill" => ("p^shill", "1/s"),
        "vasarhelyi.a_shill" => ("a^shill", "m/s²"),
        "target.v0" => ("v_0", "m/s"),
        "target.r_com" => ("r_CoM", "m"),
        "target.r_trg" => ("r_trg", "m"),
        "target.transition" => ("d_trg", "m"),
        "target.moves_after" => ("target moves after", "s"),
        "clock.dt" => ("dt", "s"),
        "clock.speed" => ("clock speed", ""),
        "clock.drift_ppm" => ("clock drift", "ppm"),
        "clock.jitter" => ("clock jitter", "s"),
        "record.interval" => ("record interval", "s"),
        "record.steady_after" => ("steady after", "s"),
        "space.dims" => ("dims", ""),
        "init.size" => ("init.size", "m"),
        "metrics.collision_distance" => ("collision distance", "m"),
        _ => ("", ""),
    }
}

/// "C_frict (m²) [flocking.friction]" for an axis.
fn key_axis(key: &str) -> String {
    match key_symbol(key) {
        ("", _) => key.to_string(),
        (sym, "") if sym == key => key.to_string(),
        (sym, "") => format!("{sym}  [{key}]"),
        (sym, unit) if sym == key => format!("{key} ({unit})"),
        (sym, unit) => format!("{sym} ({unit})  [{key}]"),
    }
}

/// "t_del = 0.5 s" for a legend or a title.
fn key_value(key: &str, value: &str) -> String {
    match key_symbol(key) {
        ("", _) => format!("{key} = {value}"),
        (sym, "") => format!("{sym} = {value}"),
        (sym, unit) if value.parse::<f64>().is_ok() => format!("{sym} = {value} {unit}"),
        (sym, _) => format!("{sym} = {value}"),
    }
}

/// `sweep-summary.csv` as `swarm_rundir` reads it.
type Summary = SweepSummary;
type SummaryRow = SweepSummaryRow;

/// The distinct values of a key of the summary.
trait Distinct {
    fn distinct(&self, k: usize) -> Vec<String>;
}

impl Distinct for SweepSummary {
    /// The distinct values of key `k`, in numeric order when all are numbers.
    fn distinct(&self, k: usize) -> Vec<String> {
        let mut v: Vec<String> = Vec::new();
        for r in &self.rows {
            if !v.contains(&r.values[k]) {
                v.push(r.values[k].clone());
            }
        }
        if v.iter().all(|x| x.parse::<f64>().is_ok()) {
            v.sort_by(|a, b| {
                a.parse::<f64>()
                    .unwrap()
                    .total_cmp(&b.parse::<f64>().unwrap())
            });
        }
        v
    }
}

/// Writes `<metric>.{png,svg}` (one per combination of the remaining varied keys) for
/// every metric of `dir/sweep-summary.csv` that has a value; `x` and `lines` name varied
/// keys as in `PlotArgs`.
pub(super) fn sweep_figures(
    dir: &Path,
    x: Option<&str>,
    lines: Option<&str>,
) -> Result<Vec<PathBuf>> {
    let path = dir.join(swarm_rundir::files::SWEEP_SUMMARY_CSV);
    let sum = read_summary(&path)?;
    let layout = Layout::new(&sum, &path, x, lines)?;
    let mut out = Vec::new();
    for m in swarm_rundir::METRICS {
        let (metric, ylabel) = (m.key, m.label);
        for g in &layout.groups {
            if let Some(fig) = layout.figure(metric, ylabel, g) {
                let stem = layout.stem(metric, g);
                out.extend(write_figure(&fig, dir, &stem, SWEEP_SIZE)?);
            }
        }
    }
    if out.is_empty() {
        return input(format!(
            "{}: no metric has a value: nothing to plot",
            path.display()
        ));
    }
    Ok(out)
}

/// `sweep-summary.csv`, with at least one varied key and one grid point.
fn read_summary(path: &Path) -> Result<Summary> {
    let sum = Summary::read(path)?;
    if sum.keys.is_empty() {
        return input(format!(
            "{}: no varied key (no column before `runs`): nothing to plot against",
            path.display()
        ));
    }
    if sum.rows.is_empty() {
        return input(format!(
            "{}: no grid point (only the header)",
            path.display()
        ));
    }
    Ok(sum)
}

/// How the figures of a sweep are laid out: the key on the x axis, the key drawn as
/// one line per value, the remaining varied keys (one figure per combination of their
/// values present in the data, a group) and the keys with one value (named in the
/// subtitle).
struct Layout<'a> {
    sum: &'a Summary,
    /// The distinct values of each key.
    distinct: Vec<Vec<String>>,
    xk: usize,
    lk: Option<usize>,
    rest: Vec<usize>,
    fixed: Vec<String>,
    groups: Vec<Vec<String>>,
    x_numeric: bool,
    line_values: Vec<Option<String>>,
}

impl<'a> Layout<'a> {
    /// The layout of `sum` (read from `path`) with `--x` and `--lines` if given; by
    /// default the first varied key is x and the next one the lines.
    fn new(
        sum: &'a Summary,
        path: &Path,
        x: Option<&str>,
        lines: Option<&str>,
    ) -> Result<Layout<'a>> {
        let find = |name: &str, opt: &str| -> Result<usize> {
            sum.keys.iter().position(|k| k == name).ok_or_else(|| {
                PlotError::BadInput(format!(
                    "{opt} {name}: not a varied key of {}; the varied keys are: {}",
                    path.display(),
                    sum.keys.join(", ")
                ))
            })
        };
        let distinct: Vec<Vec<String>> = (0..sum.keys.len()).map(|k| sum.distinct(k)).collect();
        let varies = |k: usize| distinct[k].len() > 1;
        let xk = match x {
            Some(name) => find(name, "--x")?,
            None => (0..sum.keys.len()).find(|&k| varies(k)).unwrap_or(0),
        };
        let lk = match lines {
            Some(name) => {
                let k = find(name, "--lines")?;
                if k == xk {
                    return input(format!(
                        "--lines {name}: it is already the x key; choose another"
                    ));
                }
                Some(k)
            }
            None => (0..sum.keys.len()).find(|&k| k != xk && varies(k)),
        };
        // Remaining varied keys: one figure per combination present in the data.
        let rest: Vec<usize> = (0..sum.keys.len())
            .filter(|&k| k != xk && Some(k) != lk && varies(k))
            .collect();
        let fixed: Vec<String> = (0..sum.keys.len())
            .filter(|&k| k != xk && Some(k) != lk && !varies(k))
            .map(|k| key_value(&sum.keys[k], &distinct[k][0]))
            .collect();
        let mut groups: Vec<Vec<String>> = Vec::new();
        for r in &sum.rows {
            let g: Vec<String> = rest.iter().map(|&k| r.values[k].clone()).collect();
            if !groups.contains(&g) {
                groups.push(g);
            }
        }
        let x_numeric = distinct[xk].iter().all(|v| v.parse::<f64>().is_ok());
        let line_values: Vec<Option<String>> = match lk {
            Some(k) => distinct[k].iter().cloned().map(Some).collect(),
            None => vec![None],
        };
        Ok(Layout {
            sum,
            distinct,
            xk,
            lk,
            rest,
            fixed,
            groups,
            x_numeric,
            line_values,
        })
    }

    /// Whether row `r` belongs to group `g`.
    fn in_group(&self, r: &SummaryRow, g: &[String]) -> bool {
        self.rest.iter().zip(g).all(|(&k, v)| &r.values[k] == v)
    }

    /// Where a value of the x key goes: itself, or its index when not every value is a
    /// number.
    fn x_pos(&self, v: &str) -> f64 {
        if self.x_numeric {
            v.parse().unwrap_or(0.0)
        } else {
            self.distinct[self.xk]
                .iter()
                .position(|d| d == v)
                .unwrap_or(0) as f64
        }
    }

    /// The figure of `metric` for group `g`; `None` when no point has a value.
    fn figure(&self, metric: &str, ylabel: &str, g: &[String]) -> Option<SweepFigure> {
        let series = self.series(metric, g);
        if series.iter().all(|(_, p)| p.is_empty()) {
            return None;
        }
        let (sum, xk) = (self.sum, self.xk);
        Some(SweepFigure {
            title: format!(
                "{metric} against {}",
                match key_symbol(&sum.keys[xk]).0 {
                    "" => sum.keys[xk].as_str(),
                    sym => sym,
                }
            ),
            subtitle: self.subtitle(g),
            x_label: key_axis(&sum.keys[xk]),
            y_label: ylabel.to_string(),
            categories: if self.x_numeric {
                None
            } else {
                Some(self.distinct[xk].clone())
            },
            unit_range: metric == "psi_scal_mean" || metric == "psi_scal_flocking_mean",
            series,
        })
    }

    /// One (label, points) series per line value: mean and std of `metric` at each x.
    fn series(&self, metric: &str, g: &[String]) -> Vec<(String, Vec<SweepPoint>)> {
        let (sum, xk, lk) = (self.sum, self.xk, self.lk);
        let (mc, sc) = (format!("{metric}_mean"), format!("{metric}_std"));
        let mut series = Vec::new();
        for lv in &self.line_values {
            let mut pts: Vec<SweepPoint> = sum
                .rows
                .iter()
                .filter(|r| self.in_group(r, g))
                .filter(|r| lk.is_none_or(|k| Some(&r.values[k]) == lv.as_ref()))
                .filter_map(|r| {
                    let m = r.nums.get(&mc).copied().flatten()?;
                    Some((
                        self.x_pos(&r.values[xk]),
                        m,
                        r.nums.get(&sc).copied().flatten(),
                    ))
                })
                .collect();
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            let label = match (lk, lv) {
                (Some(k), Some(v)) => key_value(&sum.keys[k], v),
                _ => "mean ± std over runs".to_string(),
            };
            series.push((label, pts));
        }
        series
    }

    /// The group's values, the fixed keys, the failed runs (if any) and what the error
    /// bars are.
    fn subtitle(&self, g: &[String]) -> String {
        let sum = self.sum;
        let mut sub: Vec<String> = self
            .rest
            .iter()
            .zip(g)
            .map(|(&k, v)| key_value(&sum.keys[k], v))
            .collect();
        sub.extend(self.fixed.iter().cloned());
        let count = |name: &str| -> f64 {
            let rows = sum.rows.iter().filter(|r| self.in_group(r, g));
            rows.filter_map(|r| r.nums.get(name).copied().flatten())
                .sum()
        };
        let (runs, failed) = (count("runs"), count("failed"));
        if failed > 0.0 {
            sub.push(format!("{} of {} runs failed", num(failed), num(runs)));
        }
        sub.push("error bars: ± std over runs".into());
        sub.join(" · ")
    }

    /// The file name (without extension) of the figure of `metric` for group `g`.
    fn stem(&self, metric: &str, g: &[String]) -> String {
        let mut stem = metric.to_string();
        for (&k, v) in self.rest.iter().zip(g) {
            stem.push_str(&format!("-{}={}", self.sum.keys[k], v));
        }
        stem.chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || "._=-".contains(c) {
                    c
                } else {
                    '_'
                }
            })
            .collect()
    }
}

/// (x, mean, std) of one grid point.
type SweepPoint = (f64, f64, Option<f64>);

struct SweepFigure {
    title: String,
    subtitle: String,
    x_label: String,
    y_label: String,
    /// Names of a non-numeric x key's values, drawn at 0, 1, 2, ….
    categories: Option<Vec<String>>,
    /// ψ_scal: always show 0..1.
    unit_range: bool,
    /// (legend label, points (x, mean, std)).
    series: Vec<(String, Vec<SweepPoint>)>,
}

impl Figure for SweepFigure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Drawn {
        let area = page(root, &self.title, &self.subtitle)?;
        let mut chart = self.layout(&area)?;
        self.draw_points(&mut chart)?;
        self.draw_legend(&mut chart)
    }
}

/// The stages of drawing a sweep figure, in order.
impl SweepFigure {
    /// The x range (the categories, or the data with a margin) and the y range (the
    /// means ± std, from 0 when all are positive, at least 0..1 for ψ_scal).
    fn ranges(&self) -> ((f64, f64), (f64, f64)) {
        let all = || self.series.iter().flat_map(|(_, p)| p.iter());
        let (x0, x1) = match &self.categories {
            Some(c) => (-0.5, c.len() as f64 - 0.5),
            None => {
                let (a, b) = min_max(all().map(|p| p.0)).unwrap_or((0.0, 1.0));
                pad(a, b, 0.05)
            }
        };
        let lo = all().map(|p| p.1 - p.2.unwrap_or(0.0));
        let hi = all().map(|p| p.1 + p.2.unwrap_or(0.0));
        let (mut y0, mut y1) = min_max(lo.chain(hi)).unwrap_or((0.0, 1.0));
        if self.unit_range {
            y0 = y0.min(0.0);
            y1 = y1.max(1.0);
        } else if y0 >= 0.0 {
            y0 = 0.0;
        }
        let (y0, y1) = if y1 > y0 {
            let (a, b) = pad(y0, y1, 0.06);
            (if y0 == 0.0 { 0.0 } else { a }, b)
        } else {
            pad(y0, y1, 0.06)
        };
        ((x0, x1), (y0, y1))
    }

    /// The chart with its axes, category names on x for a non-numeric key.
    fn layout<'a, DB: DrawingBackend + 'a>(
        &self,
        area: &'a DrawingArea<DB, Shift>,
    ) -> Drawn<Chart<'a, DB>> {
        let ((x0, x1), (y0, y1)) = self.ranges();
        let mut chart = ChartBuilder::on(area)
            .margin(20)
            .margin_right(30)
            .x_label_area_size(65)
            .y_label_area_size(95)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(s)?;
        let cat_fmt = |v: &f64| -> String {
            let i = v.round();
            match &self.categories {
                Some(c) if (v - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < c.len() => {
                    c[i as usize].clone()
                }
                Some(_) => String::new(),
                None => num(*v),
            }
        };
        let mut mesh = chart.configure_mesh();
        mesh.x_desc(self.x_label.as_str())
            .y_desc(self.y_label.as_str())
            .label_style(font(18))
            .axis_desc_style(font(21))
            .bold_line_style(BLACK.mix(0.12))
            .light_line_style(BLACK.mix(0.04))
            .x_label_formatter(&cat_fmt)
            .y_label_formatter(&tick);
        if let Some(c) = &self.categories {
            mesh.x_labels(c.len() + 1);
        }
        mesh.draw().map_err(s)?;
        Ok(chart)
    }

    /// Each series: its line, error bars and points.
    fn draw_points<'a, DB: DrawingBackend + 'a>(&self, chart: &mut Chart<'a, DB>) -> Drawn {
        let n = self.series.len();
        for (i, (label, pts)) in self.series.iter().enumerate() {
            if pts.is_empty() {
                continue;
            }
            let col = colour(i, n);
            chart
                .draw_series(LineSeries::new(
                    pts.iter().map(|p| (p.0, p.1)),
                    col.stroke_width(2),
                ))
                .map_err(s)?
                .label(label)
                .legend(move |(x, y)| {
                    EmptyElement::at((x, y))
                        + PathElement::new(vec![(0, 0), (24, 0)], col.stroke_width(2))
                        + Circle::new((12, 0), 4, col.filled())
                });
            chart
                .draw_series(pts.iter().filter_map(|p| {
                    p.2.map(|sd| {
                        ErrorBar::new_vertical(
                            p.0,
                            p.1 - sd,
                            p.1,
                            p.1 + sd,
                            col.stroke_width(2),
                            12,
                        )
                    })
                }))
                .map_err(s)?;
            chart
                .draw_series(pts.iter().map(|p| Circle::new((p.0, p.1), 5, col.filled())))
                .map_err(s)?;
        }
        Ok(())
    }

    /// The legend, in the corner that covers the fewest lines and error bars.
    fn draw_legend<'a, DB: DrawingBackend + 'a>(&self, chart: &mut Chart<'a, DB>) -> Drawn {
        let mut avoid = Vec::new();
        for (_, pts) in &self.series {
            let line: Vec<(f64, f64)> = pts.iter().map(|p| (p.0, p.1)).collect();
            avoid.extend(along(&line, 30));
            for p in pts {
                let sd = p.2.unwrap_or(0.0);
                avoid.extend(along(&[(p.0, p.1 - sd), (p.0, p.1 + sd)], 10));
            }
        }
        let chars = self
            .series
            .iter()
            .map(|(l, _)| l.chars().count())
            .max()
            .unwrap_or(0);
        legend(chart, &avoid, self.series.len(), chars)
    }
}
