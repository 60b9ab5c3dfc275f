//! The collective target-tracking algorithm of Section 4: the local centre of mass, the
//! attraction towards it and towards the target (Eq. 8), its saturation at v_0
//! (Eq. 9), and the desired velocity with the pair terms (Eq. 10).
//! Not for: the saturation at v_max or the clock (see `agent`).

use crate::pair::{pair_terms, PairParams};
use crate::sigmoid::sigmoid;
use swarm_model::vecmath::{saturate, unit_or_zero};
use swarm_model::Vec3;

/// Parameters of the target-tracking algorithm (Table 3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackingParams {
    /// v_0 (m/s).
    pub v0: f64,
    /// r_CoM (m).
    pub r_com: f64,
    /// r_trg (m).
    pub r_trg: f64,
    /// d (m): the transition width.
    pub transition: f64,
    /// D, r_0, C_frict, r_min.
    pub pair: PairParams,
}

/// The local centre of mass: the mean of the agent's own measured position and the
/// positions of the neighbours it currently holds (docs/DESIGN.md §4).
pub fn local_centre_of_mass<'a>(x_i: &Vec3, neighbours: impl Iterator<Item = &'a Vec3>) -> Vec3 {
    let mut sum = *x_i;
    let mut n = 1.0;
    for x in neighbours {
        sum += x;
        n += 1.0;
    }
    sum / n
}

/// Eq. (8): `v_i^trg = v_0 [ s(|x_CoM − x_i|, r_CoM, d) (x_CoM − x_i)/|x_CoM − x_i|
///                        + s(|x_trg − x_CoM|, r_trg, d) (x_trg − x_CoM)/|x_trg − x_CoM| ]`.
pub fn target_attraction(x_i: &Vec3, x_com: &Vec3, x_trg: &Vec3, p: &TrackingParams) -> Vec3 {
    let to_com = x_com - x_i;
    let com_to_trg = x_trg - x_com;
    let a = sigmoid(to_com.norm(), p.r_com, p.transition);
    let b = sigmoid(com_to_trg.norm(), p.r_trg, p.transition);
    (unit_or_zero(&to_com) * a + unit_or_zero(&com_to_trg) * b) * p.v0
}

/// Eq. (9): `ṽ_i^trg = v_i^trg / |v_i^trg| · min(v_0, |v_i^trg|)`.
#[inline]
pub fn saturated_attraction(v_trg: &Vec3, v0: f64) -> Vec3 {
    saturate(v_trg, v0)
}

/// Eq. (10): `v_i^d = ṽ_i^trg + Σ_j (v_ij^rep + v_ij^frict)` over the neighbours heard,
/// with the local centre of mass taken over the same neighbours. Not yet saturated at
/// v_max. `neighbours` yields measured (position, velocity) and must be re-iterable.
pub fn tracking_velocity<'a, I>(
    x_i: &Vec3,
    v_i: &Vec3,
    x_trg: &Vec3,
    neighbours: I,
    p: &TrackingParams,
) -> Vec3
where
    I: Iterator<Item = (&'a Vec3, &'a Vec3)> + Clone,
{
    let x_com = local_centre_of_mass(x_i, neighbours.clone().map(|(x, _)| x));
    let attraction = saturated_attraction(&target_attraction(x_i, &x_com, x_trg, p), p.v0);
    attraction + pair_terms(x_i, v_i, neighbours, &p.pair)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> TrackingParams {
        TrackingParams {
            v0: 2.0,
            r_com: 12.3,
            r_trg: 6.5,
            transition: 2.0,
            pair: PairParams {
                repulsion: 1.0,
                r0: 8.0,
                friction: 20.0,
                r_min: 1.0,
            },
        }
    }

    fn v(x: f64, y: f64) -> Vec3 {
        Vec3::new(x, y, 0.0)
    }

    #[test]
    fn centre_of_mass_includes_self() {
        let n = [v(4.0, 0.0), v(2.0, 6.0)];
        assert_eq!(local_centre_of_mass(&v(0.0, 0.0), n.iter()), v(2.0, 2.0));
        assert_eq!(local_centre_of_mass(&v(1.0, 1.0), [].iter()), v(1.0, 1.0));
    }

    #[test]
    fn far_target_alone_is_full_speed_towards_it() {
        // Alone: CoM = self, first term 0; target 100 m away: s = 1 → v_0 · (1, 0).
        let p = params();
        let a = target_attraction(&Vec3::zeros(), &Vec3::zeros(), &v(100.0, 0.0), &p);
        assert_eq!(a, v(2.0, 0.0));
    }

    #[test]
    fn both_terms_by_hand_and_saturation() {
        let p = params();
        // x_i = 0, CoM = (0, 20): 20 > 14.3 → s = 1, unit (0, 1).
        // Target (100, 20): 100 > 8.5 → s = 1, unit (1, 0). v_trg = 2 (1, 1) = (2, 2).
        let a = target_attraction(&Vec3::zeros(), &v(0.0, 20.0), &v(100.0, 20.0), &p);
        assert!((a - v(2.0, 2.0)).norm() < 1e-15);
        // Eq. 9 caps |(2, 2)| = 2.83 at v_0 = 2: (√2, √2).
        let s = saturated_attraction(&a, p.v0);
        assert!((s - v(2f64.sqrt(), 2f64.sqrt())).norm() < 1e-15);
    }

    #[test]
    fn at_target_with_compact_flock_is_zero() {
        let p = params();
        // CoM 5 m away (< r_CoM), target 3 m from CoM (< r_trg): both sigmoids 0.
        let a = target_attraction(&Vec3::zeros(), &v(5.0, 0.0), &v(8.0, 0.0), &p);
        assert_eq!(a, Vec3::zeros());
        // Agent exactly on the CoM and the CoM exactly on the target: zero, not NaN.
        assert_eq!(
            target_attraction(&Vec3::zeros(), &Vec3::zeros(), &Vec3::zeros(), &p),
            Vec3::zeros()
        );
    }

    #[test]
    fn transition_band_by_hand() {
        let p = params();
        // Alone, target 7.5 m away: s(7.5, 6.5, 2) = 0.5 → v_0 · 0.5 = 1 m/s towards it.
        let a = target_attraction(&Vec3::zeros(), &Vec3::zeros(), &v(7.5, 0.0), &p);
        assert!((a - v(1.0, 0.0)).norm() < 1e-14);
    }

    #[test]
    fn tracking_velocity_adds_pair_terms() {
        let p = params();
        // Neighbour at (3, 4) at rest, agent at rest at 0, target far along x.
        // CoM = (1.5, 2), |.| = 2.5 < r_CoM → 0. CoM→target = (98.5, −2),
        // |.| = √(9702.25 + 4) = √9706.25 = 98.520302 > r_trg + d → s = 1;
        // v_0 · unit = 2 · (98.5, −2) / 98.520302 = (1.999588, −0.040601), of norm v_0:
        // Eq. 9 leaves it.
        // Repulsion: |d| = 5 < r0 = 8, D (r0 − 5) = 3 along −(3, 4)/5 = (−1.8, −2.4);
        // friction: both at rest, 0.
        // Sum: (1.999588 − 1.8, −0.040601 − 2.4) = (0.199588, −2.440601)
        //      (0.1995878519, −2.4406007686).
        let n = [(v(3.0, 4.0), Vec3::zeros())];
        let got = tracking_velocity(
            &Vec3::zeros(),
            &Vec3::zeros(),
            &v(100.0, 0.0),
            n.iter().map(|(x, v)| (x, v)),
            &p,
        );
        let expect = v(0.199_587_851_9, -2.440_600_768_6);
        assert!((got - expect).amax() < 1e-9, "{got:?}");
    }
}
