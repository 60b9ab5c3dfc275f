//! The self-propelled flocking algorithm of Section 3: self-propulsion (Eq. 2), shill
//! walls of the square arena (Eq. 5, with R̃), and their sum with the pair terms
//! (Eq. 7). Pure functions of the agent's measured state and its neighbour table.
//! Not for: the saturation at v_max or the clock (see `agent`).

use crate::pair::{pair_terms, PairParams};
use crate::sigmoid::sigmoid;
use swarm_model::vecmath::unit_or_zero;
use swarm_model::Vec3;

/// Parameters of the flocking algorithm (Table 2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlockingParams {
    /// v_flock (m/s).
    pub v_flock: f64,
    /// D, r_0, C_frict, r_min.
    pub pair: PairParams,
    /// R (m): side of the square (cube in 3D) arena centred on the origin.
    pub arena_size: f64,
    /// C_shill.
    pub shill: f64,
    /// d (m): width of the wall.
    pub wall_width: f64,
    /// 2 or 3.
    pub dims: usize,
}

/// Eq. (2): `v_i^SPP = v_flock · v_i / |v_i|`; zero for an agent at rest.
#[inline]
pub fn self_propulsion(v_i: &Vec3, v_flock: f64) -> Vec3 {
    unit_or_zero(v_i) * v_flock
}

/// R̃ of Eq. (5): the distance from the arena centre to the edge of the square (cube)
/// of side `arena_size` along the ray towards `x_rel = x_i − x_a`, i.e.
/// `(R/2) / max(|cos θ|, |sin θ|)` in 2D and `(R/2) / max_k |x_k|/|x|` in 3D.
/// At the centre itself the ray is undefined; the result is then `R/2`.
pub fn arena_edge_distance(x_rel: &Vec3, arena_size: f64, dims: usize) -> f64 {
    let half = arena_size / 2.0;
    let r = x_rel.norm();
    let largest = x_rel.iter().take(dims).fold(0.0f64, |m, c| m.max(c.abs()));
    if largest == 0.0 {
        half
    } else {
        half * r / largest
    }
}

/// Eq. (5): `v_i^shill = C_shill · s(|x_a − x_i|, R̃, d) · (v_flock (x_a − x_i)/|x_a − x_i| − v_i)`
/// with the arena centre `x_a` at the origin. Zero inside the square, full strength
/// from `d` beyond its edge.
pub fn shill_wall(x_i: &Vec3, v_i: &Vec3, p: &FlockingParams) -> Vec3 {
    let to_centre = -x_i;
    let r = to_centre.norm();
    let edge = arena_edge_distance(x_i, p.arena_size, p.dims);
    let s = sigmoid(r, edge, p.wall_width);
    if s == 0.0 {
        return Vec3::zeros();
    }
    (unit_or_zero(&to_centre) * p.v_flock - v_i) * (p.shill * s)
}

/// Eq. (7): `v_i^d = v_i^SPP + v_i^shill + Σ_j (v_ij^rep + v_ij^frict)` over the
/// neighbours heard. Not yet saturated at v_max.
pub fn flocking_velocity<'a>(
    x_i: &Vec3,
    v_i: &Vec3,
    neighbours: impl Iterator<Item = (&'a Vec3, &'a Vec3)>,
    p: &FlockingParams,
) -> Vec3 {
    self_propulsion(v_i, p.v_flock)
        + shill_wall(x_i, v_i, p)
        + pair_terms(x_i, v_i, neighbours, &p.pair)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> FlockingParams {
        FlockingParams {
            v_flock: 2.0,
            pair: PairParams {
                repulsion: 1.0,
                r0: 8.0,
                friction: 20.0,
                r_min: 1.0,
            },
            arena_size: 100.0,
            shill: 2.0,
            wall_width: 2.0,
            dims: 2,
        }
    }

    fn v(x: f64, y: f64) -> Vec3 {
        Vec3::new(x, y, 0.0)
    }

    #[test]
    fn self_propulsion_by_hand() {
        assert!((self_propulsion(&v(3.0, 4.0), 2.0) - v(1.2, 1.6)).norm() < 1e-15);
        assert_eq!(self_propulsion(&Vec3::zeros(), 2.0), Vec3::zeros());
    }

    #[test]
    fn edge_distance_on_axes_and_diagonal() {
        assert_eq!(arena_edge_distance(&v(10.0, 0.0), 100.0, 2), 50.0);
        assert_eq!(arena_edge_distance(&v(0.0, -3.0), 100.0, 2), 50.0);
        // Diagonal: 50 / cos 45° = 50 √2.
        let d = arena_edge_distance(&v(7.0, 7.0), 100.0, 2);
        assert!((d - 50.0 * 2f64.sqrt()).abs() < 1e-12);
        assert_eq!(arena_edge_distance(&Vec3::zeros(), 100.0, 2), 50.0);
        // 3D corner direction: 50 √3.
        let d3 = arena_edge_distance(&Vec3::new(1.0, 1.0, 1.0), 100.0, 3);
        assert!((d3 - 50.0 * 3f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn shill_zero_inside_the_square() {
        let p = params();
        assert_eq!(shill_wall(&v(49.0, 49.0), &v(1.0, 0.0), &p), Vec3::zeros());
        assert_eq!(shill_wall(&v(50.0, 0.0), &v(1.0, 0.0), &p), Vec3::zeros());
        assert_eq!(shill_wall(&Vec3::zeros(), &v(1.0, 0.0), &p), Vec3::zeros());
    }

    #[test]
    fn shill_outside_on_one_axis_by_hand() {
        let p = params();
        // x = (52, 0): beyond R/2 + d, s = 1. 2 · (2 · (−1, 0) − (1, 0)) = (−6, 0).
        assert!((shill_wall(&v(52.0, 0.0), &v(1.0, 0.0), &p) - v(-6.0, 0.0)).norm() < 1e-15);
        // x = (51, 0): half-way through the wall, s = 0.5: (−3, 0).
        assert!((shill_wall(&v(51.0, 0.0), &v(1.0, 0.0), &p) - v(-3.0, 0.0)).norm() < 1e-14);
        // x = (0, −53), v = 0: s = 1, 2 · 2 · (0, 1) = (0, 4).
        assert!((shill_wall(&v(0.0, -53.0), &Vec3::zeros(), &p) - v(0.0, 4.0)).norm() < 1e-15);
    }

    #[test]
    fn shill_outside_on_two_axes_by_hand() {
        let p = params();
        // x = (51, 51): r = 51√2 = 72.124892, R̃ = 50√2 = 70.710678, r − R̃ = √2 = 1.414214,
        // inside the wall (0 < √2 < d = 2).
        // s = 0.5 (sin(π/2 · √2 − π/2) + 1) = 0.5 (sin(π/2 · 0.414214) + 1)
        //   = 0.5 (sin 0.650645 + 1) = 0.5 (0.605700 + 1) = 0.802850 (0.8028499335).
        // û = (−1, −1)/√2, v = 0: C_shill · s · v_flock · û = 2 · 0.802850 · 2 · (−0.707107)
        //   = −2.270803 (−2.2708025291) on each axis.
        let got = shill_wall(&v(51.0, 51.0), &Vec3::zeros(), &p);
        assert!(
            (got - v(-2.270_802_529_1, -2.270_802_529_1)).amax() < 1e-9,
            "{got:?}"
        );
        // x = (60, 60): far beyond the corner, s = 1: 2 · 2 · (−0.707107) = −2.828427
        // (−2√2 = −2.8284271247) on each axis.
        let got = shill_wall(&v(60.0, 60.0), &Vec3::zeros(), &p);
        assert!(
            (got - v(-2.828_427_124_7, -2.828_427_124_7)).amax() < 1e-9,
            "{got:?}"
        );
    }

    #[test]
    fn shill_full_strength_in_3d_by_hand() {
        let p = FlockingParams {
            dims: 3,
            ..params()
        };
        // x = (0, 0, −60): R̃ = 50 (on an axis), 60 − 50 = 10 > d = 2, s = 1; û = (0, 0, 1).
        // v = (1, 2, 3): 2 · (2 · (0, 0, 1) − (1, 2, 3)) = 2 · (−1, −2, −1) = (−2, −4, −2).
        let got = shill_wall(&Vec3::new(0.0, 0.0, -60.0), &Vec3::new(1.0, 2.0, 3.0), &p);
        assert_eq!(got, Vec3::new(-2.0, -4.0, -2.0));
        // x = (10, 20, 51), v = 0: |x| = √(100 + 400 + 2601) = √3101 = 55.686623,
        // R̃ = 50 · |x| / 51 = 54.594729 (z is the largest), |x| − R̃ = 1.091895 (in the wall).
        // s = 0.5 (sin(π/2 · (1.091895 − 1)) + 1) = 0.5 (sin 0.144348 + 1) = 0.571923.
        // C_shill · s · v_flock / |x| = 4 · 0.571923 / 55.686623 = 0.041082 (0.04108156809),
        // times −(10, 20, 51) = (−0.410816, −0.821631, −2.095160).
        let got = shill_wall(&Vec3::new(10.0, 20.0, 51.0), &Vec3::zeros(), &p);
        let expect = Vec3::new(-0.410_815_680_9, -0.821_631_361_9, -2.095_159_972_8);
        assert!((got - expect).amax() < 1e-9, "{got:?}");
    }

    #[test]
    fn flocking_velocity_sums_terms() {
        let p = params();
        let n = [(v(3.0, 4.0), v(2.0, 0.0))];
        // SPP (2, 0); shill 0; repulsion (−1.8, −2.4); friction 20 · (0, 0)/25 = 0.
        let got = flocking_velocity(
            &Vec3::zeros(),
            &v(2.0, 0.0),
            n.iter().map(|(x, v)| (x, v)),
            &p,
        );
        assert!((got - v(0.2, -2.4)).norm() < 1e-14);
    }
}
