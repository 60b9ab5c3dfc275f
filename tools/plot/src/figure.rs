//! What every figure is drawn with: the [`Figure`] trait and its writing as PNG and
//! SVG, the embedded font (see the `plot` module documentation), the page with its
//! titles, a panel over time, axis ticks, and a legend placed in the emptiest corner.
//! Not for: the data of a figure (see each figure's module) or colours, ranges and
//! number formats (see `style`).

use super::style::num;
use crate::error::{DrawError, PlotError, Result};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::fmt::Display;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The DejaVu Sans font every text of the figures is drawn with (see the module comment).
static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
const FAMILY: &str = "sans-serif";

/// A drawing's outcome: its error as the backend's text (see [`DrawError`]).
pub(super) type Drawn<T = ()> = std::result::Result<T, DrawError>;

/// A drawing error of any backend (their error types differ per backend).
pub(super) fn s<E: Display>(e: E) -> DrawError {
    DrawError(e.to_string())
}

/// A figure that can be drawn on any plotters backend.
pub(super) trait Figure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Drawn;
}

pub(super) fn register_font() -> Result<()> {
    static OK: OnceLock<bool> = OnceLock::new();
    let ok = *OK.get_or_init(|| {
        plotters::style::register_font(FAMILY, FontStyle::Normal, FONT).is_ok()
            && plotters::style::register_font(FAMILY, FontStyle::Bold, FONT).is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(PlotError::Font)
    }
}

/// Draws `fig` into `dir/<stem>.png` and `dir/<stem>.svg`.
pub(super) fn write_figure(
    fig: &impl Figure,
    dir: &Path,
    stem: &str,
    size: (u32, u32),
) -> Result<Vec<PathBuf>> {
    register_font()?;
    let png = dir.join(format!("{stem}.png"));
    let svg = dir.join(format!("{stem}.svg"));
    let failed = |path: &Path, source: DrawError| PlotError::Draw {
        path: path.to_path_buf(),
        source,
    };
    {
        let root = BitMapBackend::new(&png, size).into_drawing_area();
        fig.draw(&root).map_err(|e| failed(&png, e))?;
        root.present().map_err(|e| failed(&png, s(e)))?;
    }
    {
        let root = SVGBackend::new(&svg, size).into_drawing_area();
        fig.draw(&root).map_err(|e| failed(&svg, e))?;
        root.present().map_err(|e| failed(&svg, s(e)))?;
    }
    Ok(vec![png, svg])
}

pub(super) fn font(size: u32) -> TextStyle<'static> {
    (FAMILY, size).into_font().color(&BLACK)
}

/// The white page with a title and a grey subtitle; returns the area below them.
pub(super) fn page<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    subtitle: &str,
) -> Drawn<DrawingArea<DB, Shift>> {
    root.fill(&WHITE).map_err(s)?;
    let area = root.titled(title, font(30)).map_err(s)?;
    if subtitle.is_empty() {
        return Ok(area);
    }
    area.titled(subtitle, font(20).color(&RGBColor(80, 80, 80)))
        .map_err(s)
}

pub(super) type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

pub(super) fn tick(v: &f64) -> String {
    num(*v)
}

/// Labels of a count axis: integers only.
pub(super) fn count_tick(v: &f64) -> String {
    if *v == v.round() {
        num(*v)
    } else {
        String::new()
    }
}

/// Draws the legend in the corner of the plot that covers the fewest of `pts` (data
/// points), for a legend of `entries` lines of at most `chars` characters.
pub(super) fn legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    pts: &[(f64, f64)],
    entries: usize,
    chars: usize,
) -> Drawn {
    let (xr, yr) = (chart.x_range(), chart.y_range());
    let (w, h) = chart.plotting_area().dim_in_pixel();
    let fw = ((chars as f64 * 10.0 + 70.0) / w.max(1) as f64).min(1.0);
    let fh = ((entries as f64 * 24.0 + 30.0) / h.max(1) as f64).min(1.0);
    let mut counts = [0usize; 4];
    for &(x, y) in pts {
        let u = (x - xr.start) / (xr.end - xr.start);
        let v = (y - yr.start) / (yr.end - yr.start);
        let (right, left, top, bottom) = (u >= 1.0 - fw, u <= fw, v >= 1.0 - fh, v <= fh);
        counts[0] += (right && top) as usize;
        counts[1] += (left && top) as usize;
        counts[2] += (right && bottom) as usize;
        counts[3] += (left && bottom) as usize;
    }
    let corners = [
        SeriesLabelPosition::UpperRight,
        SeriesLabelPosition::UpperLeft,
        SeriesLabelPosition::LowerRight,
        SeriesLabelPosition::LowerLeft,
    ];
    let best = (0..4).min_by_key(|&k| counts[k]).unwrap_or(0);
    chart
        .configure_series_labels()
        .position(corners[best].clone())
        .label_font(font(18))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.5))
        .margin(12)
        .draw()
        .map_err(s)
}

/// Points along the polyline `p`, `k` per segment, for [`legend`] to avoid lines too.
pub(super) fn along(p: &[(f64, f64)], k: usize) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(p.len() * k + 1);
    for w in p.windows(2) {
        for j in 0..k {
            let f = j as f64 / k as f64;
            out.push((
                w[0].0 + (w[1].0 - w[0].0) * f,
                w[0].1 + (w[1].1 - w[0].1) * f,
            ));
        }
    }
    out.extend(p.last());
    out
}

pub(super) fn legend_line(style: ShapeStyle) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], style)
}

const TS_Y_LABEL: u32 = 90;

/// One panel of the time series: a chart over t with its y axis described.
pub(super) fn panel<'a, DB: DrawingBackend + 'a>(
    area: &'a DrawingArea<DB, Shift>,
    t_end: f64,
    y: (f64, f64),
    y_desc: &str,
    last: bool,
    count: bool,
) -> Drawn<Chart<'a, DB>> {
    let mut chart = ChartBuilder::on(area)
        .margin_left(15)
        .margin_right(40)
        .margin_top(12)
        .margin_bottom(if last { 10 } else { 4 })
        .x_label_area_size(if last { 60 } else { 34 })
        .y_label_area_size(TS_Y_LABEL)
        .build_cartesian_2d(0.0..t_end, y.0..y.1)
        .map_err(s)?;
    let mut mesh = chart.configure_mesh();
    mesh.y_desc(y_desc)
        .x_label_formatter(&tick)
        .y_label_formatter(if count { &count_tick } else { &tick })
        .label_style(font(17))
        .axis_desc_style(font(21))
        .bold_line_style(BLACK.mix(0.12))
        .light_line_style(BLACK.mix(0.04));
    if last {
        mesh.x_desc("t (s)");
    }
    mesh.draw().map_err(s)?;
    Ok(chart)
}
