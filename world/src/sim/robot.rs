//! The robot model of Section 2: Eq. (1) and its Euler / Euler–Maruyama integration.
//! Pure functions over explicit parameters. Not for: the GPS noise process (see `gps`)
//! or who decides the desired velocity (the agent).

use swarm_model::vecmath::unit_or_zero;
use swarm_model::Vec3;

/// Parameters of one integration step (rapier's `IntegrationParameters`, in spirit).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IntegrationParameters {
    /// Step (s).
    pub dt: f64,
    /// τ_CTRL (s).
    pub tau_ctrl: f64,
    /// a_max (m/s²).
    pub a_max: f64,
    /// σ (m²/s³): outer-noise diffusion coefficient.
    pub outer_noise: f64,
    /// 2 or 3: axes beyond `dims` are never touched.
    pub dims: usize,
}

/// The deterministic part of Eq. (1):
/// `a = (v^d − v − v^s)/|v^d − v − v^s| · min(|v^d − v − v^s| / τ_CTRL, a_max)`.
///
/// `v_measured = v + v^s` is what the low-level controller sees. The result relaxes the
/// velocity error exponentially with time constant τ_CTRL, and its magnitude never
/// exceeds a_max. Zero when the error is zero.
#[inline]
pub fn controller_acceleration(
    v_desired: &Vec3,
    v_measured: &Vec3,
    tau_ctrl: f64,
    a_max: f64,
) -> Vec3 {
    let e = v_desired - v_measured;
    let n = e.norm();
    unit_or_zero(&e) * (n / tau_ctrl).min(a_max)
}

/// Standard deviation of the outer-noise velocity kick per axis and step: the
/// Euler–Maruyama increment of a diffusion coefficient σ is `sqrt(2 σ dt) ξ`.
#[inline]
pub fn outer_noise_std(outer_noise: f64, dt: f64) -> f64 {
    (2.0 * outer_noise * dt).sqrt()
}

/// One Euler–Maruyama step of Eq. (1) for one robot: `x += v dt`,
/// `v += a dt + sqrt(2 σ dt) ξ`, with `xi` the standard-normal draws per axis (only the
/// first `dims` are used). Returns the deterministic acceleration it applied.
#[inline]
pub fn integrate(
    x: &mut Vec3,
    v: &mut Vec3,
    v_desired: &Vec3,
    v_gps_noise: &Vec3,
    xi: &[f64; 3],
    p: &IntegrationParameters,
) -> Vec3 {
    let a = controller_acceleration(v_desired, &(*v + v_gps_noise), p.tau_ctrl, p.a_max);
    *x += *v * p.dt;
    *v += a * p.dt;
    if p.outer_noise > 0.0 {
        let s = outer_noise_std(p.outer_noise, p.dt);
        for k in 0..p.dims {
            v[k] += s * xi[k];
        }
    }
    a
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::RngExt;
    use rand_distr::StandardNormal;
    use swarm_model::rng::{stream, Stream};

    #[test]
    fn small_error_is_relaxed_with_tau() {
        // e = (2, 0) − (0.5, 0) = (1.5, 0); |e|/τ = 1.5 < 6: a = (1.5, 0).
        let a = controller_acceleration(
            &Vec3::new(2.0, 0.0, 0.0),
            &Vec3::new(0.5, 0.0, 0.0),
            1.0,
            6.0,
        );
        assert_eq!(a, Vec3::new(1.5, 0.0, 0.0));
        // τ = 2: a = (0.75, 0).
        let a = controller_acceleration(
            &Vec3::new(2.0, 0.0, 0.0),
            &Vec3::new(0.5, 0.0, 0.0),
            2.0,
            6.0,
        );
        assert_eq!(a, Vec3::new(0.75, 0.0, 0.0));
    }

    #[test]
    fn large_error_saturates_at_a_max() {
        // e = (−6, 8), |e| = 10 → 10/1 > 6: a = 6 · (−0.6, 0.8) = (−3.6, 4.8).
        let a = controller_acceleration(
            &Vec3::new(-4.0, 4.0, 0.0),
            &Vec3::new(2.0, -4.0, 0.0),
            1.0,
            6.0,
        );
        assert!((a - Vec3::new(-3.6, 4.8, 0.0)).norm() < 1e-14);
        assert!((a.norm() - 6.0).abs() < 1e-14);
    }

    #[test]
    fn zero_error_gives_zero_not_nan() {
        let v = Vec3::new(1.0, 2.0, 0.0);
        assert_eq!(controller_acceleration(&v, &v, 1.0, 6.0), Vec3::zeros());
    }

    #[test]
    fn controller_sees_measured_velocity() {
        // True v = 2 = desired, but GPS says 2.1: the controller brakes by 0.1/τ.
        let p = IntegrationParameters {
            dt: 0.01,
            tau_ctrl: 1.0,
            a_max: 6.0,
            outer_noise: 0.0,
            dims: 2,
        };
        let (mut x, mut v) = (Vec3::zeros(), Vec3::new(2.0, 0.0, 0.0));
        let a = integrate(
            &mut x,
            &mut v,
            &Vec3::new(2.0, 0.0, 0.0),
            &Vec3::new(0.1, 0.0, 0.0),
            &[0.0; 3],
            &p,
        );
        assert!((a - Vec3::new(-0.1, 0.0, 0.0)).norm() < 1e-15);
        assert_eq!(
            x,
            Vec3::new(0.02, 0.0, 0.0),
            "explicit Euler: position moves with the old velocity"
        );
        assert!((v.x - 1.999).abs() < 1e-15);
    }

    #[test]
    fn outer_noise_settles_at_the_euler_maruyama_stationary_variance() {
        // A lone robot with v_d = 0, no GPS noise and an a_max that never caps obeys,
        // per axis, v ← v − (v/τ) dt + sqrt(2σ dt) ξ = v (1 − dt/τ) + sqrt(2σ dt) ξ. Its
        // stationary variance V solves V = (1 − dt/τ)² V + 2σ dt, i.e.
        // V (2 dt/τ − dt²/τ²) = 2σ dt, V = στ / (1 − dt/(2τ)).
        // σ = 0.2, τ = 1, dt = 0.01: V = 0.2 / 0.995 = 0.201005 m²/s².
        // A kick of sqrt(σ dt) instead would settle at half of that.
        let p = IntegrationParameters {
            dt: 0.01,
            tau_ctrl: 1.0,
            a_max: 1e6,
            outer_noise: 0.2,
            dims: 2,
        };
        let expect = 0.2 / 0.995;
        // 400 robots × 2 axes, 10 τ of burn-in from rest (the start decays as
        // 0.99^(2·1000) ≈ 2e-9), then 10⁴ steps each. For an AR(1) series of coefficient
        // ρ = 0.99 the mean of v² over N samples has variance (2V²/N)(1 + ρ²)/(1 − ρ²),
        // so N = 8·10⁶ gives a relative standard error of sqrt(2 · 99.5 / 8e6) = 0.5 %:
        // the ±3 % band is 6 standard errors wide, half the variance is 100 away.
        let (robots, burn_in, steps) = (400, 1000, 10_000);
        let (mut sum, mut n) = (0.0, 0u64);
        for i in 0..robots {
            let mut rng = stream(11, Stream::Outer, i);
            let (mut x, mut v) = (Vec3::zeros(), Vec3::zeros());
            for k in 0..burn_in + steps {
                let xi = [rng.sample(StandardNormal), rng.sample(StandardNormal), 0.0];
                integrate(&mut x, &mut v, &Vec3::zeros(), &Vec3::zeros(), &xi, &p);
                assert_eq!(v.z, 0.0);
                if k >= burn_in {
                    sum += v.x * v.x + v.y * v.y;
                    n += 2;
                }
            }
        }
        let var = sum / n as f64;
        assert!(
            (var / expect - 1.0).abs() < 0.03,
            "per-axis velocity variance {var} m²/s², expected {expect}"
        );
    }

    #[test]
    fn outer_noise_kick_by_hand() {
        // σ = 0.2, dt = 0.01: sqrt(2 · 0.2 · 0.01) = 0.063246; ξ = (1, −2, 5), 2D ignores z.
        let p = IntegrationParameters {
            dt: 0.01,
            tau_ctrl: 1.0,
            a_max: 6.0,
            outer_noise: 0.2,
            dims: 2,
        };
        let (mut x, mut v) = (Vec3::zeros(), Vec3::zeros());
        integrate(
            &mut x,
            &mut v,
            &Vec3::zeros(),
            &Vec3::zeros(),
            &[1.0, -2.0, 5.0],
            &p,
        );
        let s = 0.004f64.sqrt();
        assert!((v - Vec3::new(s, -2.0 * s, 0.0)).norm() < 1e-15);
    }
}
