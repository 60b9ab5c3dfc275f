//! How simulated times are printed in run files: to the precision of `clock.dt`, so
//! that a time on the step grid prints exactly (0.01 → 2 decimals).
//! Not for: other numbers (written in Rust's shortest round-trip form).

/// Fixed decimals for times on the grid of a step `dt`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TimeFormat {
    decimals: usize,
}

impl TimeFormat {
    /// The fewest decimals that print every multiple of `dt` exactly (e.g. 2 for 0.01).
    pub fn for_step(dt: f64) -> TimeFormat {
        for d in 0..=9 {
            let scaled = dt * 10f64.powi(d as i32);
            if (scaled - scaled.round()).abs() < 1e-9 * scaled.max(1.0) {
                return TimeFormat { decimals: d };
            }
        }
        TimeFormat { decimals: 9 }
    }

    pub fn decimals(self) -> usize {
        self.decimals
    }

    /// `t` with this format's decimals.
    pub fn show(self, t: f64) -> String {
        format!("{t:.*}", self.decimals)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimals_by_dt() {
        let d = |dt| TimeFormat::for_step(dt).decimals();
        assert_eq!(d(0.01), 2);
        assert_eq!(d(0.1), 1);
        assert_eq!(d(1.0), 0);
        assert_eq!(d(0.005), 3);
        assert_eq!(d(0.25), 2);
        assert_eq!(TimeFormat::for_step(0.01).show(0.2), "0.20");
    }
}
