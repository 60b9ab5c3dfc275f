//! The progress line of `swarm run` on a terminal ([`ProgressLine`], an [`Observer`]):
//! simulated time of the total, the speed-up over real time and the time left, redrawn
//! twice a second on stderr and cleared at the end. Nothing is drawn when stdout or
//! stderr is not a terminal, or with `-q`: the output of a script or a sweep stays what
//! it was.
//! Not for: the sweep's progress bar (see `swarm-tools`' `cmd::sweep`), or the typed
//! progress value (see `observe`).

use crate::observe::{Observer, Progress};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::time::{Duration, Instant};

/// The progress line of one run.
pub struct ProgressLine {
    bar: ProgressBar,
    total_s: f64,
    started: Instant,
    last: Option<Instant>,
}

impl ProgressLine {
    /// A line for a run of `total_s` simulated seconds: drawn only when `wanted` and both
    /// stdout and stderr are terminals.
    pub fn new(total_s: f64, wanted: bool) -> ProgressLine {
        let shown = wanted && std::io::stdout().is_terminal() && std::io::stderr().is_terminal();
        let bar = if shown {
            let b = ProgressBar::with_draw_target(
                Some(total_steps(total_s)),
                ProgressDrawTarget::stderr_with_hz(2),
            );
            let style = ProgressStyle::with_template("[{bar:30}] {msg}")
                .map(|s| s.progress_chars("=> "))
                .unwrap_or_else(|_| ProgressStyle::default_bar());
            b.set_style(style);
            b
        } else {
            ProgressBar::hidden()
        };
        ProgressLine {
            bar,
            total_s,
            started: Instant::now(),
            last: None,
        }
    }

    /// Whether anything is drawn.
    pub fn is_shown(&self) -> bool {
        !self.bar.is_hidden()
    }

    /// The run has reached `sim_t` simulated seconds (cheap to call every step: the line
    /// changes at most every 0.5 s).
    pub fn update(&mut self, sim_t: f64) {
        if !self.is_shown() {
            return;
        }
        let now = Instant::now();
        if self
            .last
            .is_some_and(|l| now - l < Duration::from_millis(500))
        {
            return;
        }
        self.last = Some(now);
        let wall = now.duration_since(self.started).as_secs_f64();
        self.bar.set_position(total_steps(sim_t.min(self.total_s)));
        self.bar.set_message(line(sim_t, self.total_s, wall));
    }

    /// Removes the line (before the summary is printed).
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

/// A run shows its progress as it reports its time.
impl Observer for ProgressLine {
    fn progress(&mut self, p: Progress) {
        self.update(p.t);
    }
}

impl Drop for ProgressLine {
    fn drop(&mut self) {
        self.bar.finish_and_clear();
    }
}

/// The bar's length: milliseconds of simulated time.
fn total_steps(s: f64) -> u64 {
    (s.max(0.0) * 1e3) as u64
}

/// `t = 12.3 / 600.0 s  48x real time  ETA 0:12`: what the line says after `wall`
/// seconds at simulated time `t` of `total`.
pub(super) fn line(t: f64, total: f64, wall: f64) -> String {
    let speed = if wall > 0.0 { t / wall } else { 0.0 };
    let eta = if t > 0.0 && speed > 0.0 {
        let left = ((total - t).max(0.0) / speed).round() as u64;
        format!("{}:{:02}:{:02}", left / 3600, left / 60 % 60, left % 60)
    } else {
        "-".to_string()
    };
    format!("t = {t:.1} / {total:.1} s  {speed:.1}x real time  ETA {eta}")
}

#[cfg(test)]
mod tests {
    use super::{line, ProgressLine};

    #[test]
    fn the_line_says_time_speed_and_what_is_left() {
        // 30 of 600 simulated seconds in 10 s of wall time: 3x, 570 s / 3 = 190 s left.
        assert_eq!(
            line(30.0, 600.0, 10.0),
            "t = 30.0 / 600.0 s  3.0x real time  ETA 0:03:10"
        );
        // Nothing simulated yet: no estimate.
        assert_eq!(
            line(0.0, 600.0, 0.5),
            "t = 0.0 / 600.0 s  0.0x real time  ETA -"
        );
        // Two hours left.
        assert!(line(1.0, 7201.0, 1.0).ends_with("ETA 2:00:00"));
    }

    #[test]
    fn nothing_is_drawn_without_a_terminal_or_with_quiet() {
        // The tests' stdout is not a terminal (cargo captures it), and `wanted` is false.
        assert!(!ProgressLine::new(10.0, false).is_shown());
        let mut p = ProgressLine::new(10.0, true);
        if !std::io::IsTerminal::is_terminal(&std::io::stdout()) {
            assert!(!p.is_shown());
        }
        p.update(5.0);
        p.finish();
    }
}
