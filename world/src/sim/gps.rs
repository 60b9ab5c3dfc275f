//! Appendix B: the GPS receiver's inner noise, a particle in a parabolic potential per
//! axis, `ẍ_s = −D_s x_s − λ_s ẋ_s + ξ`, `<ξ(t)ξ(t')> = 2 λ_s σ_s δ(t − t')`, with
//! λ_s = 0.1 s⁻¹ and D_s = sqrt(2 λ_s σ_s) / 3 m (the paper's blue/dotted fit).
//!
//! The fix an agent receives, and the state it broadcasts, is true state + (x_s, v_s);
//! the low-level controller of Eq. (1) sees the same v_s. Not for: outer noise (see
//! `robot`).

use rand::RngExt;
use rand_distr::StandardNormal;
use swarm_model::rng::SimRng;
use swarm_model::Vec3;

/// λ_s (1/s) of Appendix B.
pub const GPS_LAMBDA: f64 = 0.1;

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
            stiffness: (2.0 * GPS_LAMBDA * sigma).sqrt() / 3.0,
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
    fn stationary_statistics_match_the_model() {
        // Long run: the empirical velocity variance approaches σ_s and the position
        // variance σ_s / D_s (within sampling error of a correlated series).
        let p = GpsParams::from_sigma(0.005);
        let mut rng = stream(9, Stream::Gps, 0);
        let (sx, sv) = p.stationary_std();
        let mut e = GpsError {
            pos: Vec3::new(sx * rng.sample::<f64, _>(StandardNormal), 0.0, 0.0),
            vel: Vec3::new(sv * rng.sample::<f64, _>(StandardNormal), 0.0, 0.0),
        };
        let dt = 0.05;
        let (mut sum_v2, mut sum_x2, n) = (0.0, 0.0, 2_000_000);
        for _ in 0..n {
            let z: f64 = rng.sample(StandardNormal);
            gps_step(&mut e, &p, dt, &[z, 0.0, 0.0], 1);
            sum_v2 += e.vel.x * e.vel.x;
            sum_x2 += e.pos.x * e.pos.x;
        }
        let var_v = sum_v2 / n as f64;
        let var_x = sum_x2 / n as f64;
        assert!(
            (var_v / 0.005 - 1.0).abs() < 0.1,
            "velocity variance {var_v}"
        );
        assert!(
            (var_x / (sx * sx) - 1.0).abs() < 0.35,
            "position variance {var_x} vs {}",
            sx * sx
        );
    }
}
