//! Appendix B's GPS error law as numbers: λ_s, D_s(σ_s) (the paper's blue/dotted fit,
//! `D_s = sqrt(2 λ_s σ_s) / 3 m`), and the longest step its explicit Euler–Maruyama
//! scheme tolerates (and its inverse, the largest σ_s for a step), which configuration
//! validation checks.
//! Not for: stepping the process (see `swarm-world`'s `sim::gps`).

/// λ_s (1/s) of Appendix B.
pub const GPS_LAMBDA: f64 = 0.1;

/// D_s (1/s²) for a given σ_s (m²/s²): `sqrt(2 λ_s σ_s) / 3`.
pub fn gps_stiffness(sigma: f64) -> f64 {
    (2.0 * GPS_LAMBDA * sigma).sqrt() / 3.0
}

/// The step below which explicit Euler on `ẍ = −D_s x − λ_s ẋ + ξ` decays: its update
/// matrix `[[1, h], [−D_s h, 1 − λ_s h]]` has determinant `1 − λ_s h + D_s h²`, the
/// squared modulus of its (complex) eigenvalues, so it is stable for `h < λ_s / D_s`
/// only; at or beyond, the error (and its variance) grows without bound. Infinite for
/// σ_s = 0 (no process).
pub fn gps_max_step(sigma: f64) -> f64 {
    let d = gps_stiffness(sigma);
    if d > 0.0 {
        GPS_LAMBDA / d
    } else {
        f64::INFINITY
    }
}

/// The largest σ_s whose step `h` stays below [`gps_max_step`]: from `h < λ_s/D_s` with
/// `D_s = sqrt(2 λ_s σ_s)/3`, `σ_s < 9 λ_s / (2 h²)`.
pub fn gps_max_sigma(h: f64) -> f64 {
    9.0 * GPS_LAMBDA / (2.0 * h * h)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bound_by_hand() {
        // σ_s = 0.005: D_s = sqrt(0.001)/3 = 0.0105409, λ/D = 9.4868 s.
        assert!((gps_max_step(0.005) - 0.1 / (0.001f64.sqrt() / 3.0)).abs() < 1e-12);
        assert!((gps_max_step(0.005) - 9.4868).abs() < 1e-4);
        // σ_s = 10: D_s = sqrt(2)/3 = 0.4714, λ/D = 0.2121 s: a 0.2 s tick is just stable.
        assert!((gps_max_step(10.0) - 0.3 / 2f64.sqrt()).abs() < 1e-12);
        assert_eq!(gps_max_step(0.0), f64::INFINITY);
        // The inverse: 9 · 0.1 / (2 · 0.2²) = 11.25; at that σ_s the bound is 0.2 s.
        assert!((gps_max_sigma(0.2) - 11.25).abs() < 1e-12);
        assert!((gps_max_step(gps_max_sigma(0.2)) - 0.2).abs() < 1e-12);
    }

    #[test]
    fn euler_grows_beyond_the_bound_and_decays_below_it() {
        // Noise-free, from x = 1: 20 000 steps at 0.9 and 1.1 λ/D, where the modulus of
        // the eigenvalues is sqrt(1 ∓ 0.09…0.11 λ²/D) = 1 − 0.00096 and 1 + 0.0012 per step.
        let sigma = 10.0;
        let (d, h0) = (gps_stiffness(sigma), gps_max_step(sigma));
        let run = |h: f64| {
            let (mut x, mut v) = (1.0f64, 0.0f64);
            for _ in 0..20_000 {
                let (x0, v0) = (x, v);
                x = x0 + v0 * h;
                v = v0 + (-d * x0 - GPS_LAMBDA * v0) * h;
            }
            x.hypot(v)
        };
        assert!(run(0.9 * h0) < 1e-3, "{}", run(0.9 * h0));
        assert!(run(1.1 * h0) > 1e3, "{}", run(1.1 * h0));
    }
}
