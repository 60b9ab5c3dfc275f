//! Appendix B: the GPS receiver's inner noise, a particle in a parabolic potential per
//! axis, `ẍ_s = −D_s x_s − λ_s ẋ_s + ξ`, `<ξ(t)ξ(t')> = 2 λ_s σ_s δ(t − t')`, with
//! λ_s = 0.1 s⁻¹ and D_s = sqrt(2 λ_s σ_s) / 3 m (the paper's blue/dotted fit).
//!
//! The fix an agent receives, and the state it broadcasts, is true state + (x_s, v_s);
//! the low-level controller of Eq. (1) sees the same v_s. The process moves on every world
//! step ([`gps_step`] with dt), or under `robot.gps_update = "tick"` once per sensor tick
//! over the time since the last ([`gps_catch_up`], in [`tick_substeps`] steps), holding
//! in between. Not for: outer noise (see `robot`).

use rand::RngExt;
use rand_distr::StandardNormal;
use swarm_model::rng::SimRng;
use swarm_model::Vec3;

use swarm_model::gps_law::gps_stiffness;
pub use swarm_model::gps_law::GPS_LAMBDA;

/// Parameters of the GPS noise process.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GpsParams {
    /// σ_s (m²/s²): the stationary variance of the velocity error per axis.
    pub sigma: f64,
    /// λ_s (1/s).
    pub lambda: f64,
    /// D_s (1/s²).
    pub stiffness: f64,
}

impl GpsParams {
    /// The paper's model for a given σ_s: λ_s = 0.1 s⁻¹, D_s = sqrt(2 λ_s σ_s)/3.
    pub fn from_sigma(sigma: f64) -> Self {
        GpsParams {
            sigma,
            lambda: GPS_LAMBDA,
            stiffness: gps_stiffness(sigma),
        }
    }

    /// Whether the process is identically zero (σ_s = 0).
    pub fn is_off(&self) -> bool {
        self.sigma == 0.0
    }

    /// Stationary standard deviations per axis: (position = sqrt(σ_s / D_s),
    /// velocity = sqrt(σ_s)).
    pub fn stationary_std(&self) -> (f64, f64) {
        if self.is_off() {
            (0.0, 0.0)
        } else {
            ((self.sigma / self.stiffness).sqrt(), self.sigma.sqrt())
        }
    }
}

/// One receiver's error state (x_s, v_s).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct GpsError {
    pub pos: Vec3,
    pub vel: Vec3,
}

/// One Euler–Maruyama step of the GPS error process per axis:
/// `v_s += (−D_s x_s − λ_s v_s) dt + sqrt(2 λ_s σ_s dt) ξ`, `x_s += v_s dt` (old v_s).
#[inline]
pub fn gps_step(e: &mut GpsError, p: &GpsParams, dt: f64, xi: &[f64; 3], dims: usize) {
    let s = (2.0 * p.lambda * p.sigma * dt).sqrt();
    for (k, z) in xi.iter().enumerate().take(dims) {
        let (x, v) = (e.pos[k], e.vel[k]);
        e.pos[k] = x + v * dt;
        e.vel[k] = v + (-p.stiffness * x - p.lambda * v) * dt + s * z;
    }
}

/// How many equal Euler steps cross a gap of `gap` s since a receiver's last update under
/// `robot.gps_update = "tick"`: one up to two sensor periods (a tick moved by jitter or
/// drift), else steps no longer than one period `period` (a robot that was down or had not
/// joined), so that no step is much longer than robotsim's t_GPS. None for no gap.
pub fn tick_substeps(gap: f64, period: f64) -> u64 {
    if gap <= 0.0 {
        0
    } else if gap <= 2.0 * period {
        1
    } else {
        (gap / period - 1e-9).ceil() as u64
    }
}

/// Moves `e` on by `gap` s in [`tick_substeps`] equal [`gps_step`]s, each drawing one
/// standard normal per axis from `rng` (axes in order, as every step does).
pub fn gps_catch_up(
    e: &mut GpsError,
    p: &GpsParams,
    gap: f64,
    period: f64,
    dims: usize,
    rng: &mut SimRng,
) {
    let n = tick_substeps(gap, period);
    let h = gap / n.max(1) as f64;
    for _ in 0..n {
        let mut z = [0.0; 3];
        for x in z.iter_mut().take(dims) {
            *x = rng.sample(StandardNormal);
        }
        gps_step(e, p, h, &z, dims);
    }
}

/// A GPS error drawn from the stationary law of the inner noise (Appendix B): zero
/// when the noise is off, else per axis position then velocity from `rng`.
pub fn stationary_gps_error(p: &GpsParams, dims: usize, rng: &mut SimRng) -> GpsError {
    let mut e = GpsError::default();
    if !p.is_off() {
        let (sx, sv) = p.stationary_std();
        for k in 0..dims {
            e.pos[k] = sx * rng.sample::<f64, _>(StandardNormal);
            e.vel[k] = sv * rng.sample::<f64, _>(StandardNormal);
        }
    }
    e
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::RngExt;
    use rand_distr::StandardNormal;
    use swarm_model::rng::{stream, Stream};

    #[test]
    fn paper_parameters() {
        let p = GpsParams::from_sigma(0.005);
        // D_s = sqrt(0.2 · 0.005) / 3 = sqrt(0.001)/3 = 0.0105409.
        assert!((p.stiffness - 0.001f64.sqrt() / 3.0).abs() < 1e-15);
        let (sx, sv) = p.stationary_std();
        assert!((sv - 0.005f64.sqrt()).abs() < 1e-15);
        // sqrt(0.005 / 0.0105409) = 0.68874 m.
        assert!((sx - 0.688_74).abs() < 1e-4);
    }

    #[test]
    fn one_step_by_hand() {
        let p = GpsParams::from_sigma(0.005);
        let mut e = GpsError {
            pos: Vec3::new(1.0, 0.0, 0.0),
            vel: Vec3::new(0.1, 0.0, 0.0),
        };
        gps_step(&mut e, &p, 0.01, &[0.0; 3], 2);
        assert!((e.pos.x - 1.001).abs() < 1e-15);
        let expect_v = 0.1 + (-p.stiffness * 1.0 - 0.1 * 0.1) * 0.01;
        assert!((e.vel.x - expect_v).abs() < 1e-15);
    }

    #[test]
    fn a_tick_gap_is_one_step_up_to_two_periods_and_period_steps_beyond() {
        assert_eq!(tick_substeps(0.0, 0.2), 0);
        assert_eq!(tick_substeps(0.01, 0.2), 1);
        assert_eq!(tick_substeps(0.2, 0.2), 1);
        assert_eq!(tick_substeps(0.4, 0.2), 1);
        // 0.41 s: three steps of 0.1367 s; 1 s: five of 0.2 s (not six by rounding).
        assert_eq!(tick_substeps(0.41, 0.2), 3);
        assert_eq!(tick_substeps(1.0, 0.2), 5);
    }

    #[test]
    fn catching_up_one_tick_is_one_step_of_the_whole_gap() {
        // t_s = 0.2 s: one Euler step of 0.2 s with the stream's first two normals, by
        // hand: x = 1 + 0.1 · 0.2 = 1.02, v = 0.1 + (−D · 1 − 0.1 · 0.1) · 0.2 +
        // sqrt(2 · 0.1 · 0.005 · 0.2) z.
        let p = GpsParams::from_sigma(0.005);
        let start = GpsError {
            pos: Vec3::new(1.0, 0.0, 0.0),
            vel: Vec3::new(0.1, 0.0, 0.0),
        };
        let mut e = start;
        gps_catch_up(&mut e, &p, 0.2, 0.2, 2, &mut stream(3, Stream::Gps, 0));
        let mut rng = stream(3, Stream::Gps, 0);
        let z: [f64; 2] = [rng.sample(StandardNormal), rng.sample(StandardNormal)];
        assert!((e.pos.x - 1.02).abs() < 1e-15);
        assert!((e.pos.y - 0.0).abs() < 1e-15);
        let s = 0.0002f64.sqrt();
        let vx = 0.1 + (-p.stiffness - 0.01) * 0.2 + s * z[0];
        assert!((e.vel.x - vx).abs() < 1e-15, "{} vs {vx}", e.vel.x);
        assert!((e.vel.y - s * z[1]).abs() < 1e-15);
        // A zero gap changes nothing and draws nothing.
        let mut rng = stream(3, Stream::Gps, 0);
        let mut same = start;
        gps_catch_up(&mut same, &p, 0.0, 0.2, 2, &mut rng);
        assert_eq!(same, start);
        assert_eq!(rng, stream(3, Stream::Gps, 0));
    }

    #[test]
    fn stationary_lag_autocovariance_is_the_damped_oscillator_of_appendix_b() {
        // Per axis ẍ = −D x − λ ẋ + ξ, <ξξ'> = 2λσ δ: in the stationary law Var v = σ,
        // Var x = σ/D, and the position error's lag autocovariance is
        //   C(τ) = (σ/D) e^{−λτ/2} [cos ωτ + (λ/2ω) sin ωτ],  ω = sqrt(D − λ²/4).
        // Paper constants by hand: σ = 0.005, λ = 0.1, D = sqrt(2 · 0.1 · 0.005)/3 =
        // 0.0105409 s⁻², so σ/D = 0.474342 m², ω = 0.0896712 s⁻¹ (a 70 s period, decay
        // 20 s). C(τ)/C(0) = 1, 0.643, 0.119, −0.174 at τ = 0, 10, 20, 35 s. A D twice
        // as large gives 0.5, 0.171, −0.141, −0.027; D without the /3 gives 0.333, 0.031,
        // −0.128, 0.050; λ doubled (D kept) gives 1, 0.723, 0.382, 0.115: each misses by
        // 0.29 σ/D or more at one of these lags.
        let (sigma, lambda) = (0.005, 0.1);
        let d = 0.001f64.sqrt() / 3.0;
        let var_x = sigma / d;
        let omega = (d - lambda * lambda / 4.0).sqrt();
        let c = |tau: f64| {
            var_x
                * (-lambda * tau / 2.0).exp()
                * ((omega * tau).cos() + lambda / (2.0 * omega) * (omega * tau).sin())
        };
        let p = GpsParams::from_sigma(sigma);
        // Explicit Euler with step h settles at Var v = σ (1 + λh/2 + Dh/λ + O(h²)) and
        // Var x = (σ/D)(1 + Dh/λ + O(h²)) (solving P = A P Aᵀ + Q by hand): at h = 0.01
        // 0.16 % and 0.11 % high, and C(35 s) is 0.0005 σ/D off; all far below the
        // tolerances.
        let dt = 0.01;
        let per_s = 100;
        // 2000 receivers × 2 axes, each 400 s from the stationary law, sampled each
        // second; C(τ) averages x(t) x(t + τ) over receivers, axes and t. Over ten seeds
        // the standard deviation of each C(τ) was 0.003–0.0044 σ/D and that of Var v
        // 0.0017 σ: the ±0.02 σ/D and ±1 % bands are 4.5 to 6 of them wide.
        let (receivers, seconds) = (2000u64, 400usize);
        let (sx, sv) = p.stationary_std();
        let lags = [0usize, 10, 20, 35];
        let mut sum_c = [0.0; 4];
        let mut n_c = [0u64; 4];
        let (mut sum_v2, mut n_v) = (0.0, 0u64);
        let mut xs: Vec<[f64; 2]> = Vec::with_capacity(seconds + 1);
        for r in 0..receivers {
            let mut rng = stream(9, Stream::Gps, r);
            let mut e = GpsError::default();
            for k in 0..2 {
                e.pos[k] = sx * rng.sample::<f64, _>(StandardNormal);
                e.vel[k] = sv * rng.sample::<f64, _>(StandardNormal);
            }
            xs.clear();
            for t in 0..=seconds {
                if t > 0 {
                    for _ in 0..per_s {
                        let z = [rng.sample(StandardNormal), rng.sample(StandardNormal), 0.0];
                        gps_step(&mut e, &p, dt, &z, 2);
                    }
                }
                assert_eq!((e.pos.z, e.vel.z), (0.0, 0.0));
                xs.push([e.pos.x, e.pos.y]);
                sum_v2 += e.vel.x * e.vel.x + e.vel.y * e.vel.y;
                n_v += 2;
            }
            for (l, &lag) in lags.iter().enumerate() {
                for (a, b) in xs.iter().zip(&xs[lag..]) {
                    sum_c[l] += a[0] * b[0] + a[1] * b[1];
                    n_c[l] += 2;
                }
            }
        }
        let var_v = sum_v2 / n_v as f64;
        assert!(
            (var_v / sigma - 1.0).abs() < 0.01,
            "velocity variance {var_v} m²/s², expected σ_s = {sigma}"
        );
        for (l, &lag) in lags.iter().enumerate() {
            let got = sum_c[l] / n_c[l] as f64;
            let want = c(lag as f64);
            assert!(
                (got - want).abs() < 0.02 * var_x,
                "C({lag} s) = {got} m², expected {want} (σ/D = {var_x})"
            );
        }
    }
}
