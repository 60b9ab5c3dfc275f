//! `swarm-plot`: the figures of a swarm run directory (the agents' x–y paths with their
//! final velocities as in the paper's Fig. 2, and ψ_scal, ψ_vel, minimum distance and
//! collisions against time; a soak's memory, latency and late ticks) or of a sweep
//! directory (every metric of `sweep-summary.csv`, mean ± std, against a varied key, one
//! line per value of another, as in Figs. 1, 3 and 4), each as a PNG and an SVG written
//! beside the data. `swarm plot` is its command line; any front end can call it.
//!
//! The API:
//!
//! * [`plot_dir`]: a run or a sweep directory, whichever `dir` is, drawn with
//!   [`PlotOptions`] (a sweep's x key and line key); returns the files written.
//! * [`plot_run`], [`plot_sweep`]: the same for a directory that must be a run, or a
//!   sweep.
//! * [`PlotError`]: why it failed; [`PlotError::is_bad_input`] tells the user's
//!   directory at fault from a figure that could not be drawn or written
//!   ([`DrawError`]).
//! * [`TRAJECTORIES_SIZE`], [`TIMESERIES_SIZE`], [`SWEEP_SIZE`]: the figures' pixel
//!   sizes.
//!
//! A run directory without `trajectory.csv` or `metrics.csv` gets the figures it has
//! data for, and a line on stderr (`swarm plot: DIR: no ...`) for each one it skips.
//!
//! One file per figure, each with the reader of its data (`trajectory`, `timeseries`,
//! `sweep`, `soak`), what they are drawn with (`figure`, `style`, `read`, `run_info`),
//! `command`, which picks the figures of a directory, and `error`.
//! Not for: computing metrics (they are read as the run and the sweep wrote them),
//! running experiments, interactive viewing (see `swarm-view`), or the command line
//! (see `swarm-tools`' `cmd::plot`).
//!
//! Fonts: plotters' default text path (its `ttf` feature, font-kit) finds fonts through
//! fontconfig/freetype, which a fresh CI machine may not have; text then fails or is
//! missing. We switch plotters' default features off and use its `ab_glyph` feature, a
//! pure-Rust rasteriser, fed with DejaVu Sans 2.37 (`tools/plot/assets/DejaVuSans.ttf`, free
//! Bitstream Vera/Arev licence in `tools/plot/assets/DejaVuSans-LICENSE.txt`), compiled into
//! the binary with `include_bytes!` and registered as the `sans-serif` family. So the PNG
//! text is drawn identically on every machine with nothing but crates.io, and it covers
//! the Greek letters, superscripts and symbols of the labels (ψ, τ, σ, ², ±, ·). The SVG
//! carries its text as `<text font-family="sans-serif">` for the viewer to draw; the font
//! is only used there to measure labels.

mod command;
mod error;
mod figure;
mod read;
mod run_info;
mod soak;
mod style;
mod sweep;
mod timeseries;
mod trajectory;

pub use command::{plot_dir, plot_run, plot_sweep, PlotOptions};
pub use error::{DrawError, PlotError, Result};
pub use sweep::SWEEP_SIZE;
pub use timeseries::TIMESERIES_SIZE;
pub use trajectory::TRAJECTORIES_SIZE;
