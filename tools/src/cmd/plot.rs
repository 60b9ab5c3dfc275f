//! `swarm plot DIR`: the figures of a run directory (the agents' x–y paths with their final
//! velocities as in the paper's Fig. 2, and ψ_scal, ψ_vel, minimum distance and collisions
//! against time) or of a sweep directory (every metric of `sweep-summary.csv`, mean ± std,
//! against a varied key, one line per value of another, as in Figs. 1, 3 and 4), each as
//! a PNG and an SVG written beside the data. Not for: computing metrics (they are read as
//! the run and the sweep wrote them), running experiments, or interactive viewing.
//!
//! Fonts: plotters' default text path (its `ttf` feature, font-kit) finds fonts through
//! fontconfig/freetype, which a fresh CI machine may not have; text then fails or is
//! missing. We switch plotters' default features off and use its `ab_glyph` feature, a
//! pure-Rust rasteriser, fed with DejaVu Sans 2.37 (`tools/assets/DejaVuSans.ttf`, free
//! Bitstream Vera/Arev licence in `tools/assets/DejaVuSans-LICENSE.txt`), compiled into
//! the binary with `include_bytes!` and registered as the `sans-serif` family. So the PNG
//! text is drawn identically on every machine with nothing but crates.io, and it covers
//! the Greek letters, superscripts and symbols of the labels (ψ, τ, σ, ², ±, ·). The SVG
//! carries its text as `<text font-family="sans-serif">` for the viewer to draw; the font
//! is only used there to measure labels.

use crate::error::SwarmError;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use std::collections::BTreeMap;
use std::fmt::Display;
use std::fs;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

mod soak;

/// Pixel size (width, height) of `trajectories.png`.
pub const TRAJECTORIES_SIZE: (u32, u32) = (1000, 1000);
/// Pixel size of `timeseries.png`.
pub const TIMESERIES_SIZE: (u32, u32) = (1200, 1400);
/// Pixel size of each sweep figure `<metric>.png`.
pub const SWEEP_SIZE: (u32, u32) = (1100, 750);

/// The metrics of `sweep-summary.csv` that get a figure, with their axis label.
pub const SWEEP_METRICS: [(&str, &str); 10] = [
    ("psi_scal_mean", "ψ_scal, time average"),
    ("psi_vel_mean", "ψ_vel, time average (m/s)"),
    (
        "mean_nn_dist_mean",
        "mean nearest-neighbour distance, time average (m)",
    ),
    ("min_dist_min", "minimum distance over the run (m)"),
    ("collisions", "collisions (count)"),
    ("target_reached_s", "time to reach the target (s)"),
    (
        "psi_scal_flocking_mean",
        "ψ_scal, average over the flocking state",
    ),
    (
        "psi_vel_flocking_mean",
        "ψ_vel, average over the flocking state (m/s)",
    ),
    ("aoi_mean_s", "age of information, mean (s)"),
    ("aoi_p99_s", "age of information, 99th percentile (s)"),
];

/// The DejaVu Sans font every text of the figures is drawn with (see the module comment).
static FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");
const FAMILY: &str = "sans-serif";

/// Most vertices drawn per time series (min/max decimation keeps spikes).
const MAX_SERIES_POINTS: usize = 4000;
/// Most vertices kept of all agents' paths together (each path keeps at least 200).
const MAX_PATH_POINTS: usize = 400_000;

/// `swarm plot RUN_OR_SWEEP_DIR`.
#[derive(Debug, Clone, clap::Args)]
pub struct PlotArgs {
    /// A run directory (config.toml with metrics.csv and/or trajectory.csv) or a sweep
    /// directory (sweep-summary.csv).
    pub dir: PathBuf,
    /// Sweeps: the key on the x axis, e.g. flocking.friction (default: the first varied
    /// key with more than one value).
    #[arg(long, value_name = "KEY")]
    pub x: Option<String>,
    /// Sweeps: one line per value of this key (default: the next varied key with more
    /// than one value).
    #[arg(long, value_name = "KEY")]
    pub lines: Option<String>,
}

/// Plots `args.dir` and prints the path of every file written.
pub fn run(args: &PlotArgs) -> crate::error::Result<()> {
    let files = match kind(&args.dir)? {
        DirKind::Run => {
            if args.x.is_some() || args.lines.is_some() {
                return Err(SwarmError::BadInput(format!(
                    "{}: --x and --lines apply to sweep directories (sweep-summary.csv), \
                     this is a run directory",
                    args.dir.display()
                )));
            }
            run_figures(&args.dir)?
        }
        DirKind::Sweep => sweep_figures(&args.dir, args.x.as_deref(), args.lines.as_deref())?,
    };
    for f in &files {
        println!("{}", f.display());
    }
    Ok(())
}

/// Writes `trajectories.{png,svg}` (when trajectory.csv exists) and `timeseries.{png,svg}`
/// (when metrics.csv exists) into the run directory `dir`; returns the files written.
pub fn plot_run(dir: &Path) -> Result<Vec<PathBuf>, String> {
    match kind(dir).map_err(|e| e.to_string())? {
        DirKind::Run => run_figures(dir).map_err(|e| e.to_string()),
        DirKind::Sweep => Err(format!(
            "{}: this is a sweep directory (it holds sweep-summary.csv), not a run directory",
            dir.display()
        )),
    }
}

/// Writes `<metric>.{png,svg}` for every metric of `dir/sweep-summary.csv` that has data;
/// `x` and `lines` name varied keys as in [`PlotArgs`]. Returns the files written.
pub fn plot_sweep(
    dir: &Path,
    x: Option<&str>,
    lines: Option<&str>,
) -> Result<Vec<PathBuf>, String> {
    match kind(dir).map_err(|e| e.to_string())? {
        DirKind::Sweep => sweep_figures(dir, x, lines).map_err(|e| e.to_string()),
        DirKind::Run => Err(format!(
            "{}: this is a run directory, not a sweep directory (no sweep-summary.csv)",
            dir.display()
        )),
    }
}

// ---------------------------------------------------------------------------------------
// Errors and directory kinds

/// Why plotting stopped: the user's directory or files are wrong (exit 2), or drawing and
/// writing failed (exit 1).
#[derive(Debug)]
enum PlotError {
    Input(String),
    Failed(String),
}

impl Display for PlotError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PlotError::Input(s) | PlotError::Failed(s) => f.write_str(s),
        }
    }
}

impl From<PlotError> for SwarmError {
    fn from(e: PlotError) -> Self {
        match e {
            PlotError::Input(s) => SwarmError::BadInput(s),
            PlotError::Failed(s) => SwarmError::Failed(anyhow::anyhow!(s)),
        }
    }
}

type Res<T> = Result<T, PlotError>;

fn input<T>(msg: String) -> Res<T> {
    Err(PlotError::Input(msg))
}

/// Drawing errors become strings (the backend error types differ per backend).
fn s<E: Display>(e: E) -> String {
    e.to_string()
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum DirKind {
    Run,
    Sweep,
}

const EXPECTED: &str = "expected a run directory (config.toml with metrics.csv or \
                        trajectory.csv) or a sweep directory (sweep-summary.csv)";

fn kind(dir: &Path) -> Res<DirKind> {
    let meta = match fs::metadata(dir) {
        Ok(m) => m,
        Err(e) => {
            return input(format!(
                "{}: cannot read it ({e}); {EXPECTED}",
                dir.display()
            ))
        }
    };
    if !meta.is_dir() {
        return input(format!("{}: not a directory; {EXPECTED}", dir.display()));
    }
    if let Err(e) = fs::read_dir(dir) {
        return input(format!(
            "{}: cannot list it ({e}); {EXPECTED}",
            dir.display()
        ));
    }
    if dir.join("sweep-summary.csv").is_file() {
        return Ok(DirKind::Sweep);
    }
    let has_data = dir.join("metrics.csv").is_file() || dir.join("trajectory.csv").is_file();
    if dir.join("config.toml").is_file() && has_data {
        return Ok(DirKind::Run);
    }
    input(format!(
        "{}: neither a run nor a sweep directory; {EXPECTED}",
        dir.display()
    ))
}

// ---------------------------------------------------------------------------------------
// Small helpers: CSV fields, numbers, ranges, colours

fn read_text(path: &Path) -> Res<String> {
    fs::read_to_string(path).map_err(|e| PlotError::Input(format!("{}: {e}", path.display())))
}

/// The fields of one CSV line (no field of our files holds a comma; quotes are dropped).
fn fields(line: &str) -> Vec<&str> {
    line.trim_end_matches(['\r', '\n'])
        .split(',')
        .map(|f| f.trim().trim_matches('"'))
        .collect()
}

/// The fields of one CSV line with RFC 4180 quoting (a varied value such as
/// `[100,0,0]` is written quoted, and `""` inside quotes is one `"`).
fn quoted_fields(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut quoted = false;
    let mut chars = line.trim_end_matches(['\r', '\n']).chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                cur.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => out.push(std::mem::take(&mut cur).trim().to_string()),
            _ => cur.push(c),
        }
    }
    out.push(cur.trim().to_string());
    out
}

/// An optional number: an empty field is `None`, as is a non-finite one.
fn opt_num(f: &str) -> Result<Option<f64>, ()> {
    if f.is_empty() {
        return Ok(None);
    }
    let v: f64 = f.parse().map_err(|_| ())?;
    Ok(v.is_finite().then_some(v))
}

fn column(header: &[&str], name: &str, path: &Path) -> Res<usize> {
    header.iter().position(|h| *h == name).ok_or_else(|| {
        PlotError::Input(format!(
            "{}: no column `{name}` in the header `{}`",
            path.display(),
            header.join(",")
        ))
    })
}

/// A number as short as it reads: 20 not 20.0, 0.1 not 0.1000000001.
fn num(v: f64) -> String {
    if v == v.round() && v.abs() < 1e9 {
        format!("{v:.0}")
    } else {
        let s = format!("{v:.4}");
        let t = s.trim_end_matches('0').trim_end_matches('.');
        if t.is_empty() || t == "-0" {
            format!("{v:.3e}")
        } else {
            t.to_string()
        }
    }
}

fn min_max(vals: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    vals.into_iter()
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
}

/// `lo..hi` widened by `frac` of its span on both sides (by 1 or 10% when it is empty).
fn pad(lo: f64, hi: f64, frac: f64) -> (f64, f64) {
    if hi > lo {
        let d = (hi - lo) * frac;
        (lo - d, hi + d)
    } else {
        let d = if lo == 0.0 { 1.0 } else { lo.abs() * 0.1 };
        (lo - d, hi + d)
    }
}

/// A distinct colour for series `i` of `n`: the ten of matplotlib's tab10, then hues.
fn colour(i: usize, n: usize) -> RGBColor {
    const TAB10: [(u8, u8, u8); 10] = [
        (31, 119, 180),
        (255, 127, 14),
        (44, 160, 44),
        (214, 39, 40),
        (148, 103, 189),
        (140, 86, 75),
        (227, 119, 194),
        (127, 127, 127),
        (188, 189, 34),
        (23, 190, 207),
    ];
    if n <= TAB10.len() {
        let (r, g, b) = TAB10[i % TAB10.len()];
        return RGBColor(r, g, b);
    }
    // Golden-ratio hues, alternating lightness, so neighbours in id differ.
    let h = (i as f64 * 0.618_033_988_749_895).fract();
    let l = if i & 1 == 0 { 0.42 } else { 0.55 };
    hsl_to_rgb(h, 0.75, l)
}

fn hsl_to_rgb(h: f64, s: f64, l: f64) -> RGBColor {
    let c = (1.0 - (2.0 * l - 1.0).abs()) * s;
    let hp = h * 6.0;
    let x = c * (1.0 - (hp % 2.0 - 1.0).abs());
    let (r, g, b) = match hp as u32 {
        0 => (c, x, 0.0),
        1 => (x, c, 0.0),
        2 => (0.0, c, x),
        3 => (0.0, x, c),
        4 => (x, 0.0, c),
        _ => (c, 0.0, x),
    };
    let m = l - c / 2.0;
    let to = |v: f64| ((v + m) * 255.0).round().clamp(0.0, 255.0) as u8;
    RGBColor(to(r), to(g), to(b))
}

/// At most `max` points of a time series: the minimum and maximum of each bucket, in
/// time order, so spikes (a near collision) survive; first and last points are kept.
fn decimate(p: &[(f64, f64)], max: usize) -> Vec<(f64, f64)> {
    if p.len() <= max || max < 4 {
        return p.to_vec();
    }
    let size = p.len().div_ceil(max / 2 - 1);
    let mut out = Vec::with_capacity(max + 2);
    out.push(p[0]);
    for chunk in p.chunks(size) {
        let (mut lo, mut hi) = (0, 0);
        for (i, q) in chunk.iter().enumerate() {
            if q.1 < chunk[lo].1 {
                lo = i;
            }
            if q.1 > chunk[hi].1 {
                hi = i;
            }
        }
        let (a, b) = (lo.min(hi), lo.max(hi));
        out.push(chunk[a]);
        if b != a {
            out.push(chunk[b]);
        }
    }
    out.push(p[p.len() - 1]);
    out
}

// ---------------------------------------------------------------------------------------
// Writing a figure as PNG and SVG

/// A figure that can be drawn on any plotters backend.
trait Figure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>;
}

fn register_font() -> Res<()> {
    static OK: OnceLock<bool> = OnceLock::new();
    let ok = *OK.get_or_init(|| {
        plotters::style::register_font(FAMILY, FontStyle::Normal, FONT).is_ok()
            && plotters::style::register_font(FAMILY, FontStyle::Bold, FONT).is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(PlotError::Failed(
            "the embedded font tools/assets/DejaVuSans.ttf could not be loaded".into(),
        ))
    }
}

/// Draws `fig` into `dir/<stem>.png` and `dir/<stem>.svg`.
fn write_figure(fig: &impl Figure, dir: &Path, stem: &str, size: (u32, u32)) -> Res<Vec<PathBuf>> {
    register_font()?;
    let png = dir.join(format!("{stem}.png"));
    let svg = dir.join(format!("{stem}.svg"));
    let failed = |path: &Path, e: String| PlotError::Failed(format!("{}: {e}", path.display()));
    {
        let root = BitMapBackend::new(&png, size).into_drawing_area();
        fig.draw(&root).map_err(|e| failed(&png, e))?;
        root.present().map_err(|e| failed(&png, e.to_string()))?;
    }
    {
        let root = SVGBackend::new(&svg, size).into_drawing_area();
        fig.draw(&root).map_err(|e| failed(&svg, e))?;
        root.present().map_err(|e| failed(&svg, e.to_string()))?;
    }
    Ok(vec![png, svg])
}

fn font(size: u32) -> TextStyle<'static> {
    (FAMILY, size).into_font().color(&BLACK)
}

/// The white page with a title and a grey subtitle; returns the area below them.
fn page<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    subtitle: &str,
) -> Result<DrawingArea<DB, Shift>, String> {
    root.fill(&WHITE).map_err(s)?;
    let area = root.titled(title, font(30)).map_err(s)?;
    if subtitle.is_empty() {
        return Ok(area);
    }
    area.titled(subtitle, font(20).color(&RGBColor(80, 80, 80)))
        .map_err(s)
}

type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

fn tick(v: &f64) -> String {
    num(*v)
}

/// Labels of a count axis: integers only.
fn count_tick(v: &f64) -> String {
    if *v == v.round() {
        num(*v)
    } else {
        String::new()
    }
}

/// Draws the legend in the corner of the plot that covers the fewest of `pts` (data
/// points), for a legend of `entries` lines of at most `chars` characters.
fn legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    pts: &[(f64, f64)],
    entries: usize,
    chars: usize,
) -> Result<(), String> {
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
fn along(p: &[(f64, f64)], k: usize) -> Vec<(f64, f64)> {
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

fn legend_line(style: ShapeStyle) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], style)
}

// ---------------------------------------------------------------------------------------
// Run directories

/// What the figures of a run need from its config.toml. Read leniently (every missing key
/// takes the paper's default, unknown keys are ignored) so that run directories of older
/// or newer versions still plot.
#[derive(Debug, Clone)]
struct RunInfo {
    scenario: String,
    agents: u32,
    duration: f64,
    seed: u64,
    dims: i64,
    arena_size: f64,
    init_size: f64,
    friction: f64,
    delay: f64,
    range: f64,
    v_flock: f64,
    r_com: f64,
    r_trg: f64,
    target_position: [f64; 3],
    target_velocity: [f64; 3],
    moves_after: f64,
    interval: f64,
    steady_after: f64,
    collision_distance: f64,
}

impl RunInfo {
    fn read(path: &Path) -> Res<RunInfo> {
        let text = read_text(path)?;
        let table: toml::Table = text.parse().map_err(|e: toml::de::Error| {
            PlotError::Input(format!(
                "{}: not valid TOML: {}",
                path.display(),
                e.to_string().trim()
            ))
        })?;
        let d = swarm_common::Config::default();
        let get = |key: &str| -> Option<&toml::Value> {
            let mut parts = key.split('.');
            let mut v = table.get(parts.next()?)?;
            for p in parts {
                v = v.get(p)?;
            }
            Some(v)
        };
        let f = |key: &str, default: f64| -> f64 {
            match get(key) {
                Some(toml::Value::Float(x)) => *x,
                Some(toml::Value::Integer(i)) => *i as f64,
                _ => default,
            }
        };
        let i = |key: &str, default: i64| -> i64 {
            match get(key) {
                Some(toml::Value::Integer(i)) => *i,
                _ => default,
            }
        };
        let v3 = |key: &str, default: [f64; 3]| -> [f64; 3] {
            let mut out = default;
            if let Some(toml::Value::Array(a)) = get(key) {
                for (k, x) in a.iter().take(3).enumerate() {
                    out[k] = x
                        .as_float()
                        .or(x.as_integer().map(|i| i as f64))
                        .unwrap_or(out[k]);
                }
            }
            out
        };
        Ok(RunInfo {
            scenario: get("scenario")
                .and_then(|v| v.as_str())
                .unwrap_or(d.scenario.name())
                .to_string(),
            agents: i("agents", d.agents as i64).clamp(0, u32::MAX as i64) as u32,
            duration: f("duration", d.duration),
            seed: i("seed", d.seed as i64).max(0) as u64,
            dims: i("space.dims", d.space.dims as i64),
            arena_size: f("flocking.arena_size", d.flocking.arena_size),
            init_size: f("init.size", d.init.size),
            friction: f("flocking.friction", d.flocking.friction),
            delay: f("radio.delay", d.radio.delay),
            range: f("radio.range", d.radio.range),
            v_flock: f("flocking.v_flock", d.flocking.v_flock),
            r_com: f("target.r_com", d.target.r_com),
            r_trg: f("target.r_trg", d.target.r_trg),
            target_position: v3("target.position", d.target.position),
            target_velocity: v3("target.velocity", d.target.velocity),
            moves_after: f("target.moves_after", 0.0),
            interval: f("record.interval", d.record.interval),
            steady_after: f("record.steady_after", d.record.steady_after),
            collision_distance: f("metrics.collision_distance", d.metrics.collision_distance),
        })
    }

    fn has_target(&self) -> bool {
        self.scenario == "target" || self.scenario == "hover"
    }

    /// Target position (x, y) at time t.
    fn target_at(&self, t: f64) -> (f64, f64) {
        let m = (t - self.moves_after).max(0.0);
        (
            self.target_position[0] + self.target_velocity[0] * m,
            self.target_position[1] + self.target_velocity[1] * m,
        )
    }

    fn target_moves(&self) -> bool {
        self.target_velocity[0] != 0.0 || self.target_velocity[1] != 0.0
    }

    /// One line of the run's main parameters, for the subtitles.
    fn describe(&self) -> String {
        let mut p = vec![
            self.scenario.clone(),
            format!("N = {}", self.agents),
            format!("seed {}", self.seed),
            format!("C_frict = {} m²", num(self.friction)),
            format!("t_del = {} s", num(self.delay)),
            format!("r_c = {} m", num(self.range)),
        ];
        if self.has_target() {
            p.push(format!("r_CoM = {} m", num(self.r_com)));
            p.push(format!("r_trg = {} m", num(self.r_trg)));
        } else {
            p.push(format!("R = {} m", num(self.arena_size)));
        }
        p.join(" · ")
    }
}

fn run_figures(dir: &Path) -> Res<Vec<PathBuf>> {
    let info = RunInfo::read(&dir.join("config.toml"))?;
    let mut out = Vec::new();
    let traj = dir.join("trajectory.csv");
    if traj.is_file() {
        let tracks = read_trajectory(&traj, &info)?;
        let fig = TrajectoryFigure::new(&info, tracks);
        out.extend(write_figure(&fig, dir, "trajectories", TRAJECTORIES_SIZE)?);
    } else {
        eprintln!(
            "swarm plot: {}: no trajectory.csv (record.interval = 0?): no trajectories figure",
            dir.display()
        );
    }
    if dir.join("soak.csv").is_file() {
        out.extend(soak::soak_figures(dir)?);
    }
    let metrics = dir.join("metrics.csv");
    if metrics.is_file() {
        let m = read_metrics(&metrics)?;
        let fig = TimeseriesFigure {
            info: info.clone(),
            m,
        };
        out.extend(write_figure(&fig, dir, "timeseries", TIMESERIES_SIZE)?);
    } else {
        eprintln!(
            "swarm plot: {}: no metrics.csv: no time-series figure",
            dir.display()
        );
    }
    Ok(out)
}

/// One agent's recorded x–y path (decimated) and its last state.
#[derive(Debug, Clone, Default)]
struct Track {
    pts: Vec<(f64, f64)>,
    last: (f64, f64),
    last_v: (f64, f64),
    samples: u64,
    /// Samples to pass over before the next one is kept.
    skip: u64,
}

/// Reads trajectory.csv line by line, keeping every k-th sample of each agent so that
/// long runs of many agents stay within [`MAX_PATH_POINTS`], and each agent's last state.
/// A truncated last line (an interrupted run) is ignored.
fn read_trajectory(path: &Path, info: &RunInfo) -> Res<(Vec<Track>, f64)> {
    let file =
        fs::File::open(path).map_err(|e| PlotError::Input(format!("{}: {e}", path.display())))?;
    let mut r = BufReader::new(file);
    let mut line = String::new();
    let read = |r: &mut BufReader<fs::File>, line: &mut String| -> Res<usize> {
        line.clear();
        r.read_line(line)
            .map_err(|e| PlotError::Input(format!("{}: {e}", path.display())))
    };
    if read(&mut r, &mut line)? == 0 {
        return input(format!(
            "{}: empty file, expected the header t,agent,x,y,z,vx,vy,vz",
            path.display()
        ));
    }
    let header_line = line.clone();
    let header = fields(&header_line);
    let cols: Vec<usize> = ["t", "agent", "x", "y", "vx", "vy"]
        .iter()
        .map(|c| column(&header, c, path))
        .collect::<Res<_>>()?;
    let samples = if info.interval > 0.0 {
        (info.duration / info.interval).floor() + 1.0
    } else {
        1.0
    };
    let per_agent = (MAX_PATH_POINTS / info.agents.max(1) as usize).max(200) as f64;
    let stride = (samples / per_agent).ceil().max(1.0) as u64;
    let mut tracks: Vec<Track> = vec![Track::default(); info.agents as usize];
    let mut t_end = 0.0f64;
    let mut pending: Option<String> = None;
    let mut lineno = 1usize;
    loop {
        let n = read(&mut r, &mut line)?;
        if n == 0 {
            break;
        }
        lineno += 1;
        if let Some(e) = pending.take() {
            return input(e);
        }
        if line.trim().is_empty() {
            continue;
        }
        let f = fields(&line);
        let parsed = (|| -> Option<(f64, usize, f64, f64, f64, f64)> {
            if f.len() != header.len() {
                return None;
            }
            let g = |k: usize| f[cols[k]].parse::<f64>().ok();
            Some((g(0)?, f[cols[1]].parse().ok()?, g(2)?, g(3)?, g(4)?, g(5)?))
        })();
        let Some((t, id, x, y, vx, vy)) = parsed else {
            // An error unless this is the last line of the file (cut off by an interrupt).
            pending = Some(format!(
                "{}: line {lineno} is not t,agent,x,y,z,vx,vy,vz numbers: {}",
                path.display(),
                line.trim()
            ));
            continue;
        };
        if id >= tracks.len() {
            if id > 10_000_000 {
                return input(format!(
                    "{}: line {lineno}: agent id {id} is implausible",
                    path.display()
                ));
            }
            tracks.resize(id + 1, Track::default());
        }
        let tr = &mut tracks[id];
        if tr.skip == 0 {
            tr.pts.push((x, y));
            tr.skip = stride;
        }
        tr.skip -= 1;
        tr.samples += 1;
        tr.last = (x, y);
        tr.last_v = (vx, vy);
        t_end = t_end.max(t);
    }
    if pending.is_some() && !line.is_empty() && line.ends_with('\n') {
        return input(pending.unwrap_or_default());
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

struct TrajectoryFigure {
    title: String,
    subtitle: String,
    tracks: Vec<Track>,
    features: Vec<Feature>,
    /// Velocity arrows scale: metres drawn per m/s.
    arrow_s: f64,
}

impl TrajectoryFigure {
    fn new(info: &RunInfo, (tracks, t_end): (Vec<Track>, f64)) -> TrajectoryFigure {
        let grey = RGBColor(110, 110, 110);
        let mut features = Vec::new();
        match info.scenario.as_str() {
            "target" | "hover" => {
                let start = info.target_at(0.0);
                let end = info.target_at(t_end);
                if info.scenario == "target" {
                    let c = (
                        info.target_position[0] - swarm_world::init::TARGET_START_DISTANCE,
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
        // Arrows: a round number of seconds of flight, about 10% of the picture for the
        // fastest agent.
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
        let arrow_s = nice_down(0.1 * extent / vmax);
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
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let area = page(root, &self.title, &self.subtitle)?;
        // Equal axis scaling: widen the shorter data range to the plot area's aspect.
        let (w, h) = area.dim_in_pixel();
        let pw = w.saturating_sub(2 * TRAJ_MARGIN + TRAJ_Y_LABEL).max(10) as f64;
        let ph = h.saturating_sub(2 * TRAJ_MARGIN + TRAJ_X_LABEL).max(10) as f64;
        let (x0, x1, y0, y1) = self.bounds();
        let (x0, x1) = pad(x0, x1, 0.04);
        let (y0, y1) = pad(y0, y1, 0.04);
        let scale = ((x1 - x0) / pw).max((y1 - y0) / ph);
        let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
        let (hx, hy) = (scale * pw / 2.0, scale * ph / 2.0);
        let mut chart = ChartBuilder::on(&area)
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

        // What the legend should not cover.
        let mut avoid: Vec<(f64, f64)> = Vec::new();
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

        let n = self.tracks.len();
        let width = if n <= 30 { 2 } else { 1 };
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
        // Final velocities as arrows, drawn over every path.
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
        let chars = self
            .features
            .iter()
            .map(|f| f.label().chars().count())
            .max()
            .unwrap_or(0);
        legend(&mut chart, &avoid, self.features.len() + 1, chars.max(36))
    }
}

/// The order parameters of metrics.csv, each as (t, value) points with the empty fields
/// left out.
#[derive(Debug, Clone, Default)]
struct Metrics {
    psi_scal: Vec<(f64, f64)>,
    psi_vel: Vec<(f64, f64)>,
    min_dist: Vec<(f64, f64)>,
    mean_nn: Vec<(f64, f64)>,
    collisions: Vec<(f64, f64)>,
    t_end: f64,
}

fn read_metrics(path: &Path) -> Res<Metrics> {
    let text = read_text(path)?;
    let mut lines = text.lines();
    let Some(h) = lines.next() else {
        return input(format!(
            "{}: empty file, expected the header t,psi_scal,psi_vel,min_dist,mean_nn_dist,collisions",
            path.display()
        ));
    };
    let header = fields(h);
    let cols: Vec<usize> = [
        "t",
        "psi_scal",
        "psi_vel",
        "min_dist",
        "mean_nn_dist",
        "collisions",
    ]
    .iter()
    .map(|c| column(&header, c, path))
    .collect::<Res<_>>()?;
    let all: Vec<&str> = lines.collect();
    let mut m = Metrics::default();
    for (k, line) in all.iter().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let f = fields(line);
        let parsed = (|| -> Option<(f64, [Option<f64>; 5])> {
            if f.len() != header.len() {
                return None;
            }
            let t = opt_num(f[cols[0]]).ok()??;
            let mut v = [None; 5];
            for (j, slot) in v.iter_mut().enumerate() {
                *slot = opt_num(f[cols[j + 1]]).ok()?;
            }
            Some((t, v))
        })();
        let Some((t, v)) = parsed else {
            if k + 1 == all.len() && !text.ends_with('\n') {
                break; // cut off by an interrupt
            }
            return input(format!(
                "{}: line {} is not t,psi_scal,psi_vel,min_dist,mean_nn_dist,collisions numbers: {}",
                path.display(),
                k + 2,
                line.trim()
            ));
        };
        let series = [
            &mut m.psi_scal,
            &mut m.psi_vel,
            &mut m.min_dist,
            &mut m.mean_nn,
            &mut m.collisions,
        ];
        for (s, x) in series.into_iter().zip(v) {
            if let Some(x) = x {
                s.push((t, x));
            }
        }
        m.t_end = m.t_end.max(t);
    }
    Ok(m)
}

struct TimeseriesFigure {
    info: RunInfo,
    m: Metrics,
}

const TS_Y_LABEL: u32 = 90;

/// One panel of the time series: a chart over t with its y axis described.
fn panel<'a, DB: DrawingBackend + 'a>(
    area: &'a DrawingArea<DB, Shift>,
    t_end: f64,
    y: (f64, f64),
    y_desc: &str,
    last: bool,
    count: bool,
) -> Result<Chart<'a, DB>, String> {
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

impl Figure for TimeseriesFigure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let info = &self.info;
        let title = format!("Order parameters against time, 0–{} s", num(self.m.t_end));
        let area = page(root, &title, &info.describe())?;
        let panels = area.split_evenly((4, 1));
        let t_end = if self.m.t_end > 0.0 {
            self.m.t_end
        } else {
            info.duration.max(1.0)
        };
        let blue = RGBColor(31, 119, 180);
        let orange = RGBColor(255, 127, 14);
        let grey = RGBColor(120, 120, 120);
        let steady = info.steady_after;
        let steady_line = move |y0: f64, y1: f64| {
            DashedLineSeries::new(vec![(steady, y0), (steady, y1)], 6, 5, grey.stroke_width(1))
        };

        // ψ_scal
        let psi = decimate(&self.m.psi_scal, MAX_SERIES_POINTS);
        let mut c = panel(&panels[0], t_end, (-1.0, 1.0), "ψ_scal", false, false)?;
        c.draw_series(LineSeries::new(psi.iter().copied(), blue.stroke_width(2)))
            .map_err(s)?
            .label("ψ_scal (Eq. 11)")
            .legend(legend_line(blue.stroke_width(2)));
        if steady > 0.0 && steady < t_end {
            c.draw_series(steady_line(-1.0, 1.0))
                .map_err(s)?
                .label(format!(
                    "averages from t = {} s (record.steady_after)",
                    num(steady)
                ))
                .legend(move |(x, y)| {
                    DashedPathElement::new(vec![(x, y), (x + 24, y)], 6, 4, grey)
                });
        }
        legend(&mut c, &psi, 2, 48)?;

        // ψ_vel
        let hi = min_max(self.m.psi_vel.iter().map(|p| p.1))
            .map_or(1.0, |r| r.1)
            .max(info.v_flock);
        let vel = decimate(&self.m.psi_vel, MAX_SERIES_POINTS);
        let mut c = panel(
            &panels[1],
            t_end,
            (0.0, hi * 1.08),
            "ψ_vel (m/s)",
            false,
            false,
        )?;
        c.draw_series(LineSeries::new(vel.iter().copied(), blue.stroke_width(2)))
            .map_err(s)?
            .label("ψ_vel (Eq. 12)")
            .legend(legend_line(blue.stroke_width(2)));
        c.draw_series(DashedLineSeries::new(
            vec![(0.0, info.v_flock), (t_end, info.v_flock)],
            6,
            5,
            grey.stroke_width(1),
        ))
        .map_err(s)?
        .label(format!("v_flock = {} m/s", num(info.v_flock)))
        .legend(move |(x, y)| DashedPathElement::new(vec![(x, y), (x + 24, y)], 6, 4, grey));
        if steady > 0.0 && steady < t_end {
            c.draw_series(steady_line(0.0, hi * 1.08)).map_err(s)?;
        }
        legend(&mut c, &vel, 2, 18)?;

        // Distances
        let hi = min_max(
            self.m
                .min_dist
                .iter()
                .chain(self.m.mean_nn.iter())
                .map(|p| p.1)
                .chain([info.collision_distance]),
        )
        .map_or(1.0, |r| r.1)
        .max(1.0);
        let mut c = panel(
            &panels[2],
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
        c.draw_series(LineSeries::new(mind.iter().copied(), blue.stroke_width(2)))
            .map_err(s)?
            .label("minimum pair distance")
            .legend(legend_line(blue.stroke_width(2)));
        c.draw_series(LineSeries::new(nn.iter().copied(), orange.stroke_width(1)))
            .map_err(s)?
            .label("mean nearest-neighbour distance")
            .legend(legend_line(orange.stroke_width(2)));
        let red = RGBColor(214, 39, 40);
        c.draw_series(DashedLineSeries::new(
            vec![
                (0.0, info.collision_distance),
                (t_end, info.collision_distance),
            ],
            6,
            5,
            red.stroke_width(1),
        ))
        .map_err(s)?
        .label(format!(
            "collision distance {} m (metrics.collision_distance)",
            num(info.collision_distance)
        ))
        .legend(move |(x, y)| DashedPathElement::new(vec![(x, y), (x + 24, y)], 6, 4, red));
        let mut avoid = mind;
        avoid.extend(nn);
        avoid.extend(along(
            &[
                (0.0, info.collision_distance),
                (t_end, info.collision_distance),
            ],
            100,
        ));
        legend(&mut c, &avoid, 3, 50)?;

        // Collisions: a step curve.
        let hi = min_max(self.m.collisions.iter().map(|p| p.1)).map_or(0.0, |r| r.1);
        let hi = (hi * 1.1).max(hi + 1.0);
        let mut c = panel(
            &panels[3],
            t_end,
            (0.0, hi),
            "collisions (count)",
            true,
            true,
        )?;
        let pts = decimate(&self.m.collisions, MAX_SERIES_POINTS);
        let mut steps = Vec::with_capacity(pts.len() * 2);
        for (k, p) in pts.iter().enumerate() {
            if k > 0 {
                steps.push((p.0, pts[k - 1].1));
            }
            steps.push(*p);
        }
        let avoid = along(&steps, 4);
        c.draw_series(LineSeries::new(steps, red.stroke_width(2)))
            .map_err(s)?
            .label("collisions so far")
            .legend(legend_line(red.stroke_width(2)));
        legend(&mut c, &avoid, 1, 18)?;
        Ok(())
    }
}

// ---------------------------------------------------------------------------------------
// Sweep directories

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

/// sweep-summary.csv: the varied keys, and per row their values and the metric fields.
struct Summary {
    keys: Vec<String>,
    rows: Vec<SummaryRow>,
}

struct SummaryRow {
    values: Vec<String>,
    nums: BTreeMap<String, Option<f64>>,
}

impl Summary {
    fn read(path: &Path) -> Res<Summary> {
        let text = read_text(path)?;
        let mut lines = text.lines().filter(|l| !l.trim().is_empty());
        let Some(h) = lines.next() else {
            return input(format!(
                "{}: empty file, expected a header naming the varied keys, then runs,failed,…",
                path.display()
            ));
        };
        let header_owned = quoted_fields(h);
        let header: Vec<&str> = header_owned.iter().map(|f| f.as_str()).collect();
        let runs = column(&header, "runs", path)?;
        let keys: Vec<String> = header[..runs].iter().map(|k| k.to_string()).collect();
        let mut rows = Vec::new();
        for (k, line) in lines.enumerate() {
            let f = quoted_fields(line);
            if f.len() != header.len() {
                return input(format!(
                    "{}: line {} has {} fields, the header has {}",
                    path.display(),
                    k + 2,
                    f.len(),
                    header.len()
                ));
            }
            let mut nums = BTreeMap::new();
            for (name, v) in header.iter().zip(&f).skip(runs) {
                let x = opt_num(v).map_err(|_| {
                    PlotError::Input(format!(
                        "{}: line {}: `{name}` = `{v}` is not a number",
                        path.display(),
                        k + 2
                    ))
                })?;
                nums.insert(name.to_string(), x);
            }
            rows.push(SummaryRow {
                values: f[..runs].iter().map(|v| v.to_string()).collect(),
                nums,
            });
        }
        Ok(Summary { keys, rows })
    }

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

fn sweep_figures(dir: &Path, x: Option<&str>, lines: Option<&str>) -> Res<Vec<PathBuf>> {
    let path = dir.join("sweep-summary.csv");
    let sum = Summary::read(&path)?;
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
    let find = |name: &str, opt: &str| -> Res<usize> {
        sum.keys.iter().position(|k| k == name).ok_or_else(|| {
            PlotError::Input(format!(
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
    let x_pos = |v: &str| -> f64 {
        if x_numeric {
            v.parse().unwrap_or(0.0)
        } else {
            distinct[xk].iter().position(|d| d == v).unwrap_or(0) as f64
        }
    };
    let line_values: Vec<Option<String>> = match lk {
        Some(k) => distinct[k].iter().cloned().map(Some).collect(),
        None => vec![None],
    };

    let mut out = Vec::new();
    for (metric, ylabel) in SWEEP_METRICS {
        let (mc, sc) = (format!("{metric}_mean"), format!("{metric}_std"));
        for g in &groups {
            let in_group = |r: &SummaryRow| rest.iter().zip(g).all(|(&k, v)| &r.values[k] == v);
            let mut series = Vec::new();
            for lv in &line_values {
                let mut pts: Vec<SweepPoint> = sum
                    .rows
                    .iter()
                    .filter(|r| in_group(r))
                    .filter(|r| lk.is_none_or(|k| Some(&r.values[k]) == lv.as_ref()))
                    .filter_map(|r| {
                        let m = r.nums.get(&mc).copied().flatten()?;
                        Some((x_pos(&r.values[xk]), m, r.nums.get(&sc).copied().flatten()))
                    })
                    .collect();
                pts.sort_by(|a, b| a.0.total_cmp(&b.0));
                let label = match (lk, lv) {
                    (Some(k), Some(v)) => key_value(&sum.keys[k], v),
                    _ => "mean ± std over runs".to_string(),
                };
                series.push((label, pts));
            }
            if series.iter().all(|(_, p)| p.is_empty()) {
                continue;
            }
            let mut sub: Vec<String> = rest
                .iter()
                .zip(g)
                .map(|(&k, v)| key_value(&sum.keys[k], v))
                .collect();
            sub.extend(fixed.iter().cloned());
            let count = |name: &str| -> f64 {
                let rows = sum.rows.iter().filter(|r| in_group(r));
                rows.filter_map(|r| r.nums.get(name).copied().flatten())
                    .sum()
            };
            let (runs, failed) = (count("runs"), count("failed"));
            if failed > 0.0 {
                sub.push(format!("{} of {} runs failed", num(failed), num(runs)));
            }
            sub.push("error bars: ± std over runs".into());
            let mut stem = metric.to_string();
            for (&k, v) in rest.iter().zip(g) {
                stem.push_str(&format!("-{}={}", sum.keys[k], v));
            }
            let stem: String = stem
                .chars()
                .map(|c| {
                    if c.is_ascii_alphanumeric() || "._=-".contains(c) {
                        c
                    } else {
                        '_'
                    }
                })
                .collect();
            let fig = SweepFigure {
                title: format!(
                    "{metric} against {}",
                    match key_symbol(&sum.keys[xk]).0 {
                        "" => sum.keys[xk].as_str(),
                        sym => sym,
                    }
                ),
                subtitle: sub.join(" · "),
                x_label: key_axis(&sum.keys[xk]),
                y_label: ylabel.to_string(),
                categories: if x_numeric {
                    None
                } else {
                    Some(distinct[xk].clone())
                },
                unit_range: metric == "psi_scal_mean" || metric == "psi_scal_flocking_mean",
                series,
            };
            out.extend(write_figure(&fig, dir, &stem, SWEEP_SIZE)?);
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
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let area = page(root, &self.title, &self.subtitle)?;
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
        let mut chart = ChartBuilder::on(&area)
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
        legend(&mut chart, &avoid, self.series.len(), chars)
    }
}
