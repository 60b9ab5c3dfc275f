//! Eq. (6): the smooth step used by the shill walls (Eq. 5) and target tracking (Eq. 8).
//! Not for: anything else.

use std::f64::consts::PI;

/// Eq. (6), corrected: `s(x, R, d)` is 0 on `[0, R]`, 1 above `R + d`, and
/// `0.5 * (sin(π/d (x - R) - π/2) + 1)` in between.
///
/// The paper prints the middle branch without the factor 0.5, which would run from 0 to
/// 2 and jump at `R + d`; the halved form is the continuous smooth step the text
/// describes (docs/DESIGN.md §4). `d` must be positive.
#[inline]
pub fn sigmoid(x: f64, r: f64, d: f64) -> f64 {
    if x <= r {
        0.0
    } else if x >= r + d {
        1.0
    } else {
        0.5 * ((PI / d * (x - r) - PI / 2.0).sin() + 1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zero_up_to_r_one_from_r_plus_d() {
        assert_eq!(sigmoid(0.0, 50.0, 2.0), 0.0);
        assert_eq!(sigmoid(50.0, 50.0, 2.0), 0.0);
        assert_eq!(sigmoid(52.0, 50.0, 2.0), 1.0);
        assert_eq!(sigmoid(1e9, 50.0, 2.0), 1.0);
    }

    #[test]
    fn half_way_is_one_half() {
        // sin(π/2 · 1 − π/2) = sin 0 = 0 → 0.5.
        assert!((sigmoid(51.0, 50.0, 2.0) - 0.5).abs() < 1e-15);
    }

    #[test]
    fn quarter_way_by_hand() {
        // x − R = 0.5, d = 2: sin(π/4 − π/2) = −√2/2 → 0.5(1 − 0.70711) = 0.146447.
        let expect = 0.5 * (1.0 - std::f64::consts::FRAC_1_SQRT_2);
        assert!((sigmoid(50.5, 50.0, 2.0) - expect).abs() < 1e-15);
    }

    #[test]
    fn continuous_at_both_ends() {
        let eps = 1e-9;
        assert!(sigmoid(50.0 + eps, 50.0, 2.0) < 1e-12);
        assert!(1.0 - sigmoid(52.0 - eps, 50.0, 2.0) < 1e-12);
    }
}
