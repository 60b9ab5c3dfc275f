//! The figure of a soak directory (`soak.csv`, written by `swarm soak`): memory (total,
//! and the world's resident and private RSS), sense-to-command latency (p50, p99, max per
//! sample) and the late-tick rate against wall time, as `soak.{png,svg}`. Not for: the
//! verdict (see `soak.json`) or the order parameters (the run's own figures).

use super::figure::{legend, legend_line, page, panel, s, write_figure, Drawn, Figure};
use super::read::{fields, opt_num, read_text};
use super::style::min_max;
use crate::error::{Result, SwarmError};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// Pixel size of `soak.png`.
pub const SOAK_SIZE: (u32, u32) = (1200, 1300);

/// The columns of `soak.csv` the figure draws, as (wall_s, value) series.
#[derive(Debug, Clone, Default)]
pub struct SoakSeries {
    pub total_mb: Vec<(f64, f64)>,
    pub world_mb: Vec<(f64, f64)>,
    pub world_private_mb: Vec<(f64, f64)>,
    pub p50_ms: Vec<(f64, f64)>,
    pub p99_ms: Vec<(f64, f64)>,
    pub max_ms: Vec<(f64, f64)>,
    pub late_pct: Vec<(f64, f64)>,
    pub wall_end: f64,
}

/// Reads `soak.csv`.
pub(super) fn read_soak(path: &Path) -> Result<SoakSeries> {
    let text = read_text(path)?;
    let mut lines = text.lines();
    let header = fields(lines.next().unwrap_or_default());
    let col = |name: &str| -> Result<usize> {
        header
            .iter()
            .position(|h| *h == name)
            .ok_or_else(|| SwarmError::BadInput(format!("{}: no column `{name}`", path.display())))
    };
    let (wall, total, world, private) = (
        col("wall_s")?,
        col("rss_total_kb")?,
        col("rss_world_kb")?,
        col("rss_world_anon_kb").ok(),
    );
    let (p50, p99, max, late) = (
        col("latency_p50_us")?,
        col("latency_p99_us")?,
        col("latency_max_us")?,
        col("late_tick_rate")?,
    );
    let mut out = SoakSeries::default();
    for (k, line) in lines.enumerate() {
        let f = fields(line);
        let get = |c: usize| -> Result<Option<f64>> {
            let v = f.get(c).copied().unwrap_or("");
            opt_num(v).map_err(|_| {
                SwarmError::BadInput(format!(
                    "{}: line {}: {v:?} is not a number",
                    path.display(),
                    k + 2
                ))
            })
        };
        let Some(t) = get(wall)? else { continue };
        let push = |series: &mut Vec<(f64, f64)>, c: usize, scale: f64| -> Result<()> {
            if let Some(v) = get(c)? {
                series.push((t, v * scale));
            }
            Ok(())
        };
        push(&mut out.total_mb, total, 1.0 / 1024.0)?;
        push(&mut out.world_mb, world, 1.0 / 1024.0)?;
        if let Some(c) = private {
            push(&mut out.world_private_mb, c, 1.0 / 1024.0)?;
        }
        push(&mut out.p50_ms, p50, 1e-3)?;
        push(&mut out.p99_ms, p99, 1e-3)?;
        push(&mut out.max_ms, max, 1e-3)?;
        push(&mut out.late_pct, late, 100.0)?;
        out.wall_end = out.wall_end.max(t);
    }
    Ok(out)
}

/// One panel: its y-axis description and its (label, series) lines.
type Panel<'a> = (&'a str, Vec<(&'a str, &'a Vec<(f64, f64)>)>);

struct SoakFigure {
    series: SoakSeries,
    subtitle: String,
}

impl Figure for SoakFigure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Drawn {
        let d = &self.series;
        let area = page(
            root,
            "Soak: memory, latency and late ticks against wall time",
            &self.subtitle,
        )?;
        let panels = area.split_evenly((4, 1));
        let t_end = d.wall_end.max(1.0);
        let colours = [
            RGBColor(31, 119, 180),
            RGBColor(255, 127, 14),
            RGBColor(44, 160, 44),
        ];
        let groups: [Panel; 4] = [
            (
                "total RSS (MB)",
                vec![("world + supervisor + agents", &d.total_mb)],
            ),
            (
                "world RSS (MB)",
                vec![
                    ("resident (incl. shared memory)", &d.world_mb),
                    ("private (heap)", &d.world_private_mb),
                ],
            ),
            (
                "latency (ms)",
                vec![("p50", &d.p50_ms), ("p99", &d.p99_ms), ("max", &d.max_ms)],
            ),
            ("late ticks (%)", vec![("late-tick rate", &d.late_pct)]),
        ];
        for (k, (desc, lines)) in groups.iter().enumerate() {
            let all = lines.iter().flat_map(|(_, p)| p.iter().map(|q| q.1));
            let hi = min_max(all).map_or(1.0, |r| r.1).max(1e-3);
            let lo = if k < 2 {
                // Memory: from a little below the smallest value, so growth shows.
                let all = lines.iter().flat_map(|(_, p)| p.iter().map(|q| q.1));
                min_max(all).map_or(0.0, |r| r.0) * 0.9
            } else {
                0.0
            };
            let mut c = panel(&panels[k], t_end, (lo, hi * 1.1), desc, k == 3, false)?;
            let mut pts = Vec::new();
            for (j, (label, p)) in lines.iter().enumerate() {
                if p.is_empty() {
                    continue;
                }
                let style = colours[j % 3].stroke_width(2);
                c.draw_series(LineSeries::new(p.iter().copied(), style))
                    .map_err(s)?
                    .label(*label)
                    .legend(legend_line(style));
                pts.extend(p.iter().copied());
            }
            legend(&mut c, &pts, lines.len(), 32)?;
        }
        Ok(())
    }
}

/// Writes `soak.{png,svg}` into the soak directory `dir`.
pub(super) fn soak_figures(dir: &Path) -> Result<Vec<PathBuf>> {
    let series = read_soak(&dir.join(swarm_rundir::files::SOAK_CSV))?;
    let verdict = std::fs::read_to_string(dir.join(swarm_rundir::files::SOAK_JSON))
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok());
    let subtitle = match verdict {
        Some(v) => format!(
            "{} agents · {:.0} s · {} kills · {} stalls · verdict: {}",
            v["agents"],
            v["wall_s"].as_f64().unwrap_or(series.wall_end),
            v["kills"].as_array().map_or(0, |a| a.len()),
            v["stalls"].as_array().map_or(0, |a| a.len()),
            if v["pass"] == true { "pass" } else { "fail" }
        ),
        None => format!("{:.0} s (no soak.json yet)", series.wall_end),
    };
    write_figure(&SoakFigure { series, subtitle }, dir, "soak", SOAK_SIZE)
}

#[cfg(test)]
mod tests {
    use super::*;
    use swarm_launch::SOAK_HEADER;

    #[test]
    fn a_soak_csv_is_read_and_drawn() {
        let dir = tempfile::tempdir().unwrap();
        let cols: Vec<&str> = SOAK_HEADER.split(',').collect();
        let row = |wall: f64, total_kb: u64, p99: &str| -> String {
            cols.iter()
                .map(|c| match *c {
                    "wall_s" => wall.to_string(),
                    "rss_total_kb" => total_kb.to_string(),
                    "rss_world_kb" => "2048".into(),
                    "rss_world_anon_kb" => "1024".into(),
                    "latency_p99_us" | "latency_max_us" => p99.into(),
                    "latency_p50_us" => "100".into(),
                    "late_tick_rate" => "0.01".into(),
                    _ => "0".into(),
                })
                .collect::<Vec<_>>()
                .join(",")
        };
        let text = format!(
            "{SOAK_HEADER}\n{}\n{}\n{}\n",
            row(0.0, 10240, ""),
            row(10.0, 20480, "2500"),
            row(20.0, 20480, "3000")
        );
        std::fs::write(dir.path().join(swarm_rundir::files::SOAK_CSV), text).unwrap();
        let d = read_soak(&dir.path().join(swarm_rundir::files::SOAK_CSV)).unwrap();
        assert_eq!(d.total_mb, vec![(0.0, 10.0), (10.0, 20.0), (20.0, 20.0)]);
        assert_eq!(d.world_private_mb[0], (0.0, 1.0));
        // The first sample has no latency yet: no point, not a zero.
        assert_eq!(d.p99_ms, vec![(10.0, 2.5), (20.0, 3.0)]);
        assert_eq!(d.late_pct[0], (0.0, 1.0));
        assert_eq!(d.wall_end, 20.0);
        let files = soak_figures(dir.path()).unwrap();
        assert_eq!(files.len(), 2);
        for f in files {
            assert!(
                std::fs::metadata(&f).unwrap().len() > 10_000,
                "{}",
                f.display()
            );
        }
        std::fs::write(
            dir.path().join(swarm_rundir::files::SOAK_CSV),
            "wall_s,x\n1,2\n",
        )
        .unwrap();
        let e = read_soak(&dir.path().join(swarm_rundir::files::SOAK_CSV)).unwrap_err();
        assert!(format!("{e:?}").contains("rss_total_kb"), "{e:?}");
    }
}
