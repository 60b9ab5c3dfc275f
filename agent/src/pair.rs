//! The pairwise interaction terms shared by both algorithms: short-range repulsion
//! (Eq. 3) and viscous friction (Eq. 4). Pure functions of measured states.
//! Not for: summing over neighbours (see `flocking` and `tracking`).

use swarm_model::{Config, Vec3};

/// Parameters of the pair terms (Table 2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairParams {
    /// D (1/s).
    pub repulsion: f64,
    /// r_0 (m).
    pub r0: f64,
    /// C_frict (m²).
    pub friction: f64,
    /// r_min (m).
    pub r_min: f64,
}

impl PairParams {
    /// D, r_0, C_frict and r_min of the `[flocking]` table (both algorithms use them).
    pub fn from_config(cfg: &Config) -> Self {
        PairParams {
            repulsion: cfg.flocking.repulsion,
            r0: cfg.flocking.r0,
            friction: cfg.flocking.friction,
            r_min: cfg.flocking.r_min,
        }
    }
}

/// Eq. (3): `v_ij^rep = D (|d_ij| − r_0) / |d_ij| · d_ij · θ(r_0 − |d_ij|)` with
/// `d_ij = x_j − x_i`.
///
/// Points from j away from i, with magnitude `D (r_0 − |d_ij|)`. At `|d_ij| = 0` the
/// direction is undefined and the term is the zero vector (inner noise separates such
/// agents at once; a made-up direction would break the antisymmetry).
#[inline]
pub fn repulsion(d_ij: &Vec3, p: &PairParams) -> Vec3 {
    let dist = d_ij.norm();
    if dist > p.r0 || dist == 0.0 {
        return Vec3::zeros();
    }
    d_ij * (p.repulsion * (dist - p.r0) / dist)
}

/// Eq. (4): `v_ij^frict = C_frict (v_j − v_i) / max(r_min, |d_ij|)²`.
#[inline]
pub fn viscous_friction(d_ij: &Vec3, v_i: &Vec3, v_j: &Vec3, p: &PairParams) -> Vec3 {
    let r = d_ij.norm().max(p.r_min);
    (v_j - v_i) * (p.friction / (r * r))
}

/// The sum over neighbours of Eq. (3) + Eq. (4), the common part of Eq. (7) and Eq. (10).
/// `neighbours` yields each neighbour's measured (position, velocity).
pub fn pair_terms<'a>(
    x_i: &Vec3,
    v_i: &Vec3,
    neighbours: impl Iterator<Item = (&'a Vec3, &'a Vec3)>,
    p: &PairParams,
) -> Vec3 {
    let mut sum = Vec3::zeros();
    for (x_j, v_j) in neighbours {
        let d_ij = x_j - x_i;
        sum += repulsion(&d_ij, p) + viscous_friction(&d_ij, v_i, v_j, p);
    }
    sum
}

#[cfg(test)]
mod tests {
    use super::*;

    const P: PairParams = PairParams {
        repulsion: 1.0,
        r0: 8.0,
        friction: 20.0,
        r_min: 1.0,
    };

    #[test]
    fn repulsion_by_hand() {
        // |d| = 5 < 8: (5 − 8)/5 · (3, 4) = (−1.8, −2.4), magnitude 3 = D (r0 − |d|).
        let r = repulsion(&Vec3::new(3.0, 4.0, 0.0), &P);
        assert!((r - Vec3::new(-1.8, -2.4, 0.0)).norm() < 1e-15);
        let p2 = PairParams {
            repulsion: 0.5,
            ..P
        };
        assert!(
            (repulsion(&Vec3::new(3.0, 4.0, 0.0), &p2) - Vec3::new(-0.9, -1.2, 0.0)).norm() < 1e-15
        );
    }

    #[test]
    fn repulsion_zero_at_and_beyond_r0() {
        assert_eq!(repulsion(&Vec3::new(8.0, 0.0, 0.0), &P), Vec3::zeros());
        assert_eq!(repulsion(&Vec3::new(0.0, 9.0, 0.0), &P), Vec3::zeros());
    }

    #[test]
    fn repulsion_at_same_point_is_zero_not_nan() {
        assert_eq!(repulsion(&Vec3::zeros(), &P), Vec3::zeros());
    }

    #[test]
    fn repulsion_in_3d_by_hand() {
        // d = (0, 0, 2): (2 − 8)/2 · (0,0,2) = (0, 0, −6).
        assert_eq!(
            repulsion(&Vec3::new(0.0, 0.0, 2.0), &P),
            Vec3::new(0.0, 0.0, -6.0)
        );
    }

    #[test]
    fn friction_by_hand() {
        // |d| = 10: 20 · ((1,0) − (0,1)) / 100 = (0.2, −0.2).
        let f = viscous_friction(
            &Vec3::new(6.0, 8.0, 0.0),
            &Vec3::new(0.0, 1.0, 0.0),
            &Vec3::new(1.0, 0.0, 0.0),
            &P,
        );
        assert!((f - Vec3::new(0.2, -0.2, 0.0)).norm() < 1e-15);
    }

    #[test]
    fn friction_uses_r_min_below_it() {
        // |d| = 0.5 < r_min = 1: 20 · (2, 0) / 1 = (40, 0); at the same point too.
        let v_i = Vec3::zeros();
        let v_j = Vec3::new(2.0, 0.0, 0.0);
        assert_eq!(
            viscous_friction(&Vec3::new(0.5, 0.0, 0.0), &v_i, &v_j, &P),
            Vec3::new(40.0, 0.0, 0.0)
        );
        assert_eq!(
            viscous_friction(&Vec3::zeros(), &v_i, &v_j, &P),
            Vec3::new(40.0, 0.0, 0.0)
        );
    }

    #[test]
    fn pair_terms_sums_both() {
        let x_i = Vec3::zeros();
        let v_i = Vec3::zeros();
        let n = [(Vec3::new(3.0, 4.0, 0.0), Vec3::new(5.0, 0.0, 0.0))];
        // repulsion (−1.8, −2.4) + friction 20·(5,0)/25 = (4, 0) → (2.2, −2.4).
        let s = pair_terms(&x_i, &v_i, n.iter().map(|(x, v)| (x, v)), &P);
        assert!((s - Vec3::new(2.2, -2.4, 0.0)).norm() < 1e-14);
    }
}
