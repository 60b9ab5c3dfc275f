//! The flocking model of Vásárhelyi et al., "Optimized flocking of autonomous drones in
//! confined environments", Science Robotics 3, eaat3536 (2018): the successor of the 2014
//! algorithm that the same group flew with 30 drones, behind the [`Controller`] trait.
//! Registry name `vasarhelyi2018`; parameters in the `[vasarhelyi]` table.
//!
//! Equation numbers are those of the article's *Materials and Methods* as the public
//! descriptions of it give them (docs/EXPERIMENTS.md, *The 2018 model*, says which were
//! read; Eq. 1 is an order parameter of the Results, not a control term):
//!
//! * Eq. (2) linear repulsion within r_0^rep: `v_ij^rep = p^rep (r_0^rep − r_ij)
//!   (x_i − x_j)/r_ij` for `r_ij < r_0^rep`, else 0 (its magnitude optionally capped at
//!   V_Rep, robotsim's); Eq. (3) sums it over j ([`repulsion`]).
//! * Eq. (5) the braking curve `D(r, a, p)`: 0 for `r ≤ 0`, `r p` for `0 < r p < a/p`,
//!   `sqrt(2 a r − a²/p²)` beyond; the two branches meet with equal value `a/p` and
//!   equal slope `p` at `r = a/p²` ([`braking_curve`]).
//! * Eq. (4) the velocity difference tolerated at distance r_ij: `v_ij^frictmax =
//!   max(v^frict, D(r_ij − r_0^frict, a^frict, p^frict))` ([`tolerated_velocity_difference`]).
//! * Eq. (6) alignment ("friction"), only where the difference exceeds it: `v_ij^frict =
//!   C^frict (v_ij − v_ij^frictmax) (v_j − v_i)/v_ij` for `v_ij = |v_i − v_j| >
//!   v_ij^frictmax`, else 0; Eq. (7) sums it over j ([`alignment`]).
//! * Eq. (8)–(9) shill agents at the walls: for each wall a virtual agent at the wall's
//!   nearest point, moving perpendicularly inwards at v^shill; `v_is^shillmax =
//!   D(r_is − r_0^shill, a^shill, p^shill)` and `v_is^shill = (v_is − v_is^shillmax)
//!   (v_s − v_i)/v_is` for `v_is = |v_i − v_s| > v_is^shillmax` (no slack, gain 1)
//!   ([`shill`], [`arena_shills`]).
//! * Eq. (10) the sum, self-propulsion first: `ṽ_i^d = v^flock v_i/|v_i| + Σ_j v_ij^rep
//!   + Σ_j v_ij^frict + Σ_s v_is^shill` ([`self_propulsion`], [`vasarhelyi_velocity`]).
//! * Eq. (11) the cap `v_i^d = ṽ_i^d/|ṽ_i^d| min(|ṽ_i^d|, v^max)` is the
//!   [`Agent`](crate::Agent)'s saturation at `robot.v_max`, the same for every
//!   controller; the functions here return ṽ_i^d (with `vasarhelyi.magnitude =
//!   "rescale"`, robotsim's `v^flock ṽ_i^d/|ṽ_i^d|` instead, [`desired_magnitude`]).
//!
//! Decisions (docs/EXPERIMENTS.md, *The 2018 model*, lists them with the differences to
//! the authors' simulator robotsim):
//!
//! * **Sign of Eq. (6).** The term points along `v_j − v_i`: it removes the excess of
//!   the velocity difference (the printed form's `(v_i − v_j)` direction is meant with
//!   the minus that makes it an alignment; robotsim and SwarmLab compute `v_j − v_i`).
//! * **The arena** is the square (cube in 3D) of side `flocking.arena_size` centred on
//!   the origin, the 2014 flocking's arena: 4 walls in 2D, 6 in 3D. r_is is the signed
//!   distance to the wall, positive inside: beyond a wall it is negative, `D = 0`, and
//!   the whole difference to the shill's velocity is removed (robotsim does the same;
//!   an unsigned distance would let the wall weaken as the agent leaves).
//! * **An agent at rest** has no self-propulsion (every normalisation of a zero vector
//!   gives zero, as in the 2014 controllers); the paper does not say.
//! * **Two of robotsim's departures are keys, off by default** (the paper's Eq. 2 and 11
//!   have neither): `vasarhelyi.v_rep` caps each pair's repulsion at V_Rep
//!   (`min(p^rep (r_0^rep − r_ij), V_Rep)`, robotsim's `SigmoidLin`; 0 = no cap,
//!   [`repulsion`]), and `vasarhelyi.magnitude = "rescale"` scales the summed velocity to
//!   exactly v^flock instead of leaving it to the Agent's cap at v^max (robotsim's
//!   `CutOffMode = false`, [`desired_magnitude`]).
//!
//! Not for: the robot model, the delay and the noise (the world's), the v_max cap (see
//! `agent`), or the 2014 equations (see `flocking` and `pair`).

use crate::controller::{Controller, Measured};
use crate::neighbours::NeighbourTable;
use swarm_model::config::{Magnitude, Vasarhelyi};
use swarm_model::vecmath::unit_or_zero;
use swarm_model::{Config, Vec3};

/// The walls of the square (cube) arena of side `flocking.arena_size` centred on the
/// origin, where the shill agents of Eq. (8)–(9) sit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Walls {
    /// Half the arena's side (m): the walls are at ±`half` on each axis.
    pub half: f64,
    /// 2 or 3: how many axes have walls.
    pub dims: usize,
}

impl Walls {
    pub fn from_config(cfg: &Config) -> Self {
        Walls {
            half: cfg.flocking.arena_size / 2.0,
            dims: cfg.dims(),
        }
    }
}

/// Eq. (5), the ideal braking curve: the largest speed from which an agent braking with
/// gain `p` at low speed and deceleration `a` at high speed still stops within distance
/// `r`. 0 for `r ≤ 0`; `r p` while `r p < a/p` (the linear branch, `r < a/p²`);
/// `sqrt(2 a r − a²/p²)` beyond (the square-root branch). At `r = a/p²` both give `a/p`
/// with slope `p`. A zero gain `p` gives 0 everywhere (the linear branch is flat and the
/// square root's `a²/p²` would be infinite), as does `a = 0` (the square-root branch
/// starts at once, at `sqrt(0)`).
pub fn braking_curve(r: f64, a: f64, p: f64) -> f64 {
    if r <= 0.0 || p <= 0.0 {
        return 0.0;
    }
    let linear = r * p;
    if linear < a / p {
        linear
    } else {
        // ≥ a²/p² > 0 on this branch; the max only guards rounding at the switch.
        (2.0 * a * r - (a * a) / (p * p)).max(0.0).sqrt()
    }
}

/// Eq. (2): the linear repulsion of agent i from neighbour j, `p^rep (r_0^rep − r_ij)
/// (x_i − x_j)/r_ij` for `r_ij < r_0^rep`; zero beyond, and zero for two agents at one
/// point (no direction). With `v_rep = Some(V)` its magnitude is `min(p^rep (r_0^rep −
/// r_ij), V)`, robotsim's per-pair cap (`SigmoidLin`); `None` is the paper's form.
pub fn repulsion(x_i: &Vec3, x_j: &Vec3, r0_rep: f64, p_rep: f64, v_rep: Option<f64>) -> Vec3 {
    let away = x_i - x_j;
    let r = away.norm();
    if r >= r0_rep || r == 0.0 {
        return Vec3::zeros();
    }
    let speed = p_rep * (r0_rep - r);
    match v_rep {
        Some(cap) if speed > cap => away * (cap / r),
        _ => away * (speed / r),
    }
}

/// The per-pair repulsion cap of `vasarhelyi.v_rep`: 0 is none.
pub fn repulsion_cap(p: &Vasarhelyi) -> Option<f64> {
    (p.v_rep > 0.0).then_some(p.v_rep)
}

/// The bound on the summed desired velocity ṽ_i^d by `vasarhelyi.magnitude`: under
/// `cap` it is returned as it is (the Agent caps it at v^max, Eq. 11); under `rescale`
/// it becomes `v^flock ṽ/|ṽ|` (robotsim), zero for ṽ = 0.
pub fn desired_magnitude(v: Vec3, magnitude: Magnitude, v_flock: f64) -> Vec3 {
    match magnitude {
        Magnitude::Cap => v,
        Magnitude::Rescale => unit_or_zero(&v) * v_flock,
    }
}

/// Eq. (4): the velocity difference tolerated between agents `r_ij` apart,
/// `max(v^frict, D(r_ij − r_0^frict, a^frict, p^frict))`.
pub fn tolerated_velocity_difference(r_ij: f64, p: &Vasarhelyi) -> f64 {
    p.v_frict
        .max(braking_curve(r_ij - p.r0_frict, p.a_frict, p.p_frict))
}

/// Eq. (6): alignment of agent i with neighbour j. Where the velocity difference `v_ij =
/// |v_i − v_j|` exceeds the tolerated one of Eq. (4), `C^frict (v_ij − v_ij^frictmax)
/// (v_j − v_i)/v_ij` (towards the neighbour's velocity, removing the share C^frict of the
/// excess); otherwise zero.
pub fn alignment(x_i: &Vec3, v_i: &Vec3, x_j: &Vec3, v_j: &Vec3, p: &Vasarhelyi) -> Vec3 {
    let towards = v_j - v_i;
    let v_ij = towards.norm();
    let tolerated = tolerated_velocity_difference((x_i - x_j).norm(), p);
    if v_ij <= tolerated {
        return Vec3::zeros();
    }
    towards * (p.c_frict * (v_ij - tolerated) / v_ij)
}

/// Eq. (8)–(9) for one shill agent: the agent is `r_is` from the wall (negative beyond
/// it) and the shill moves at `v_s`. Where `v_is = |v_i − v_s|` exceeds
/// `D(r_is − r_0^shill, a^shill, p^shill)`, `(v_is − D) (v_s − v_i)/v_is`; otherwise zero.
pub fn shill(r_is: f64, v_i: &Vec3, v_s: &Vec3, p: &Vasarhelyi) -> Vec3 {
    let towards = v_s - v_i;
    let v_is = towards.norm();
    let tolerated = braking_curve(r_is - p.r0_shill, p.a_shill, p.p_shill);
    if v_is <= tolerated {
        return Vec3::zeros();
    }
    towards * ((v_is - tolerated) / v_is)
}

/// Σ_s of Eq. (9) over the walls of the square (cube) arena centred on the origin: on
/// each axis k < dims the wall at `+half` (distance `half − x_k`, shill velocity
/// `−v^shill e_k`), then the wall at `−half` (distance `half + x_k`, shill velocity
/// `+v^shill e_k`), axes in order.
pub fn arena_shills(x_i: &Vec3, v_i: &Vec3, p: &Vasarhelyi, walls: &Walls) -> Vec3 {
    let mut sum = Vec3::zeros();
    for k in 0..walls.dims {
        for side in [1.0, -1.0] {
            let r_is = walls.half - side * x_i[k];
            let mut v_s = Vec3::zeros();
            v_s[k] = -side * p.v_shill;
            sum += shill(r_is, v_i, &v_s, p);
        }
    }
    sum
}

/// The self-propulsion term of Eq. (10): `v^flock v_i/|v_i|`, a velocity of fixed
/// magnitude v^flock along the agent's own; zero for an agent at rest.
#[inline]
pub fn self_propulsion(v_i: &Vec3, v_flock: f64) -> Vec3 {
    unit_or_zero(v_i) * v_flock
}

/// Eq. (10): `v^flock v_i/|v_i| + Σ_j v_ij^rep + Σ_j v_ij^frict + Σ_s v_is^shill`, the
/// sums over the neighbours in the order given (each accumulated on its own, then added
/// in that order). Not yet bounded (see [`desired_magnitude`]; Eq. 11's cap at v_max is
/// the Agent's).
pub fn vasarhelyi_velocity<'a>(
    x_i: &Vec3,
    v_i: &Vec3,
    neighbours: impl Iterator<Item = (&'a Vec3, &'a Vec3)>,
    p: &Vasarhelyi,
    walls: &Walls,
) -> Vec3 {
    let (mut rep, mut frict) = (Vec3::zeros(), Vec3::zeros());
    let cap = repulsion_cap(p);
    for (x_j, v_j) in neighbours {
        rep += repulsion(x_i, x_j, p.r0_rep, p.p_rep, cap);
        frict += alignment(x_i, v_i, x_j, v_j, p);
    }
    self_propulsion(v_i, p.v_flock) + rep + frict + arena_shills(x_i, v_i, p, walls)
}

/// The 2018 controller (registry name `vasarhelyi2018`): the `[vasarhelyi]` table as
/// configured and the arena's walls.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Vasarhelyi2018 {
    /// The model's parameters: the configuration's section itself.
    pub params: Vasarhelyi,
    pub walls: Walls,
}

impl Vasarhelyi2018 {
    pub fn from_config(cfg: &Config) -> Self {
        Vasarhelyi2018 {
            params: cfg.vasarhelyi,
            walls: Walls::from_config(cfg),
        }
    }
}

impl Controller for Vasarhelyi2018 {
    fn name(&self) -> &'static str {
        "vasarhelyi2018"
    }

    /// Eq. (10) on the measured state and the neighbours heard; the target is not used.
    fn desired_velocity(&self, own: &Measured, neighbours: &NeighbourTable) -> Vec3 {
        let n = neighbours.iter().map(|n| (&n.pos, &n.vel));
        let sum = vasarhelyi_velocity(&own.pos, &own.vel, n, &self.params, &self.walls);
        desired_magnitude(sum, self.params.magnitude, self.params.v_flock)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use swarm_model::protocol::RadioMsg;

    fn v(x: f64, y: f64) -> Vec3 {
        Vec3::new(x, y, 0.0)
    }

    fn close(a: &Vec3, b: &Vec3, tol: f64) -> bool {
        (a - b).amax() < tol
    }

    /// Small round numbers for the hand-worked cases: the alignment's curve switches at
    /// a/p² = 4/2² = 1 m, the walls' at 1/1² = 1 m.
    fn params() -> Vasarhelyi {
        Vasarhelyi {
            v_flock: 4.0,
            r0_rep: 10.0,
            p_rep: 0.5,
            r0_frict: 5.0,
            c_frict: 0.5,
            v_frict: 1.0,
            p_frict: 2.0,
            a_frict: 4.0,
            r0_shill: 1.0,
            v_shill: 2.0,
            p_shill: 1.0,
            a_shill: 1.0,
            magnitude: Magnitude::Cap,
            v_rep: 0.0,
        }
    }

    /// The walls of a square arena of side 100 (at ±50 m).
    const WALLS: Walls = Walls {
        half: 50.0,
        dims: 2,
    };

    #[test]
    fn braking_curve_is_zero_at_and_below_zero_distance() {
        assert_eq!(braking_curve(0.0, 4.0, 2.0), 0.0);
        assert_eq!(braking_curve(-3.0, 4.0, 2.0), 0.0);
        // No gain or no acceleration: no speed is ever tolerated.
        assert_eq!(braking_curve(5.0, 4.0, 0.0), 0.0);
        assert_eq!(braking_curve(5.0, 0.0, 2.0), 0.0);
    }

    #[test]
    fn braking_curve_linear_branch_by_hand() {
        // a = 4, p = 2: linear while r p < a/p = 2, i.e. r < 1. D(0.5) = 0.5 · 2 = 1,
        // D(0.25) = 0.5.
        assert_eq!(braking_curve(0.5, 4.0, 2.0), 1.0);
        assert_eq!(braking_curve(0.25, 4.0, 2.0), 0.5);
    }

    #[test]
    fn braking_curve_square_root_branch_by_hand() {
        // a = 4, p = 2: D(2.5) = sqrt(2 · 4 · 2.5 − 16/4) = sqrt(20 − 4) = 4;
        // D(3) = sqrt(24 − 4) = sqrt(20) = 4.472136 (4.4721359550).
        assert_eq!(braking_curve(2.5, 4.0, 2.0), 4.0);
        assert!((braking_curve(3.0, 4.0, 2.0) - 4.472_135_955).abs() < 1e-9);
        // The optimised wall curve: a = 3.02, p = 3.55 switches at 3.02/12.6025 = 0.2396 m;
        // D(49.7) = sqrt(2 · 3.02 · 49.7 − (3.02/3.55)²) = sqrt(300.188 − 0.723690)
        //         = sqrt(299.464310) = 17.305037.
        assert!((braking_curve(49.7, 3.02, 3.55) - 17.305_037).abs() < 1e-6);
    }

    #[test]
    fn braking_curve_is_continuous_with_a_continuous_slope_at_the_switch() {
        // The switch is at r* = a/p² = 1 (a = 4, p = 2), where both branches give a/p = 2.
        let (a, p) = (4.0, 2.0);
        let r_star = a / (p * p);
        assert_eq!(braking_curve(r_star, a, p), 2.0); // sqrt(8 − 4)
        let below = braking_curve(r_star.next_down(), a, p);
        assert!(below < 2.0 && 2.0 - below < 1e-15, "{below}");
        // Slope p = 2 on both sides: (D(r* ± h) − D(r*)) / ±h → 2.
        for h in [1e-4, 1e-6] {
            let left = (braking_curve(r_star, a, p) - braking_curve(r_star - h, a, p)) / h;
            let right = (braking_curve(r_star + h, a, p) - braking_curve(r_star, a, p)) / h;
            assert!((left - 2.0).abs() < 1e-9, "{left}");
            assert!((right - 2.0).abs() < 2.0 * h, "{right}");
        }
        // And for the optimised alignment curve (a = 4.16, p = 3.2: r* = 0.40625 m,
        // D(r*) = a/p = 1.3).
        let (a, p) = (4.16, 3.2);
        let r_star = a / (p * p);
        let (lo, hi) = (
            braking_curve(r_star - 1e-9, a, p),
            braking_curve(r_star + 1e-9, a, p),
        );
        assert!(
            (lo - 1.3).abs() < 1e-8 && (hi - 1.3).abs() < 1e-8,
            "{lo} {hi}"
        );
    }

    #[test]
    fn repulsion_by_hand() {
        // r0 = 10, p = 0.5. Neighbour at (6, 0): 0.5 · (10 − 6) · (−6, 0)/6 = (−2, 0).
        assert_eq!(
            repulsion(&Vec3::zeros(), &v(6.0, 0.0), 10.0, 0.5, None),
            v(-2.0, 0.0)
        );
        // At r0 and beyond: nothing; at the same point: nothing.
        assert_eq!(
            repulsion(&Vec3::zeros(), &v(10.0, 0.0), 10.0, 0.5, None),
            Vec3::zeros()
        );
        assert_eq!(
            repulsion(&Vec3::zeros(), &v(0.0, 12.0), 10.0, 0.5, None),
            Vec3::zeros()
        );
        assert_eq!(
            repulsion(&v(3.0, 3.0), &v(3.0, 3.0), 10.0, 0.5, None),
            Vec3::zeros()
        );
        // 3D: neighbour at (2, 3, 6), r = 7: 0.5 · 3 · (−2, −3, −6)/7 = (−3, −4.5, −9)/7.
        let got = repulsion(&Vec3::zeros(), &Vec3::new(2.0, 3.0, 6.0), 10.0, 0.5, None);
        assert!(close(&got, &(Vec3::new(-3.0, -4.5, -9.0) / 7.0), 1e-15));
    }

    #[test]
    fn repulsion_cap_limits_each_pair_to_v_rep() {
        // r0 = 10, p = 0.5, cap V_Rep = 1.5. At r = 6 the linear term is 2 > 1.5: the pair
        // gives (−1.5, 0). At r = 8 it is 1 < 1.5: unchanged (−1, 0). At r0: nothing.
        let cap = Some(1.5);
        assert_eq!(
            repulsion(&Vec3::zeros(), &v(6.0, 0.0), 10.0, 0.5, cap),
            v(-1.5, 0.0)
        );
        assert_eq!(
            repulsion(&Vec3::zeros(), &v(8.0, 0.0), 10.0, 0.5, cap),
            v(-1.0, 0.0)
        );
        assert_eq!(
            repulsion(&Vec3::zeros(), &v(10.0, 0.0), 10.0, 0.5, cap),
            Vec3::zeros()
        );
        // The cap is per pair, not on the sum: two neighbours at r = 6 on the same side
        // give 2 · 1.5 = 3 m/s.
        let p = Vasarhelyi {
            v_rep: 1.5,
            v_flock: 0.0,
            c_frict: 0.0,
            ..params()
        };
        let far = Walls { half: 1e6, dims: 2 };
        let (x1, x2, z) = (v(-6.0, 0.0), v(-6.0, 0.0), Vec3::zeros());
        let n = [(&x1, &z), (&x2, &z)];
        let sum = vasarhelyi_velocity(&z, &z, n.into_iter(), &p, &far);
        assert!(close(&sum, &v(3.0, 0.0), 1e-15), "{sum:?}");
        // v_rep = 0 is no cap: the same pair gives the paper's 2 m/s each.
        let p0 = Vasarhelyi { v_rep: 0.0, ..p };
        assert_eq!(repulsion_cap(&p0), None);
        let sum = vasarhelyi_velocity(&z, &z, n.into_iter(), &p0, &far);
        assert!(close(&sum, &v(4.0, 0.0), 1e-15), "{sum:?}");
    }

    #[test]
    fn rescale_gives_exactly_v_flock_and_cap_leaves_the_sum() {
        // A sum of (3, 4) (|ṽ| = 5) under rescale with v_flock = 4: (2.4, 3.2).
        let got = desired_magnitude(v(3.0, 4.0), Magnitude::Rescale, 4.0);
        assert!(close(&got, &v(2.4, 3.2), 1e-15), "{got:?}");
        assert!((got.norm() - 4.0).abs() < 1e-12);
        // A small sum is scaled up, not only a large one down.
        let got = desired_magnitude(Vec3::new(1e-3, -2e-3, 5e-4), Magnitude::Rescale, 4.0);
        assert!((got.norm() - 4.0).abs() < 1e-12, "{got:?}");
        // Zero stays zero (no direction); cap returns the sum unchanged.
        assert_eq!(
            desired_magnitude(Vec3::zeros(), Magnitude::Rescale, 4.0),
            Vec3::zeros()
        );
        assert_eq!(
            desired_magnitude(v(30.0, 40.0), Magnitude::Cap, 4.0),
            v(30.0, 40.0)
        );
    }

    #[test]
    fn the_controller_rescales_under_rescale_and_not_under_cap() {
        // Alone, far from the walls, flying (0, 1): the sum is the self-propulsion
        // v_flock (0, 1) = (0, 4), plus a neighbour 6 m behind: repulsion 0.5 · 4 = 2
        // forward, no alignment (same velocity). Sum (0, 6): cap keeps it (the Agent caps
        // at v_max later), rescale gives (0, 4).
        let mut cfg = Config::default();
        cfg.vasarhelyi = params();
        cfg.flocking.arena_size = 1e6;
        let own = Measured {
            t: 0.0,
            pos: Vec3::zeros(),
            vel: v(0.0, 1.0),
            target: Vec3::zeros(),
        };
        let mut table = NeighbourTable::new();
        table.merge(0, &[msg(1, [0.0, -6.0, 0.0], [0.0, 1.0, 0.0])]);
        let got = Vasarhelyi2018::from_config(&cfg).desired_velocity(&own, &table);
        assert!(close(&got, &v(0.0, 6.0), 1e-12), "{got:?}");
        cfg.vasarhelyi.magnitude = Magnitude::Rescale;
        let got = Vasarhelyi2018::from_config(&cfg).desired_velocity(&own, &table);
        assert!(close(&got, &v(0.0, 4.0), 1e-12), "{got:?}");
    }

    #[test]
    fn tolerated_difference_is_the_slack_up_close_and_the_curve_far_away() {
        let p = params();
        // r = 3: D(3 − 5) = 0 < v_frict = 1 -> 1. r = 5.25: D(0.25) = 0.5 -> 1.
        assert_eq!(tolerated_velocity_difference(3.0, &p), 1.0);
        assert_eq!(tolerated_velocity_difference(5.25, &p), 1.0);
        // r = 7.5: D(2.5) = 4. r = 8: D(3) = sqrt(20).
        assert_eq!(tolerated_velocity_difference(7.5, &p), 4.0);
        assert_eq!(tolerated_velocity_difference(8.0, &p), 20f64.sqrt());
    }

    #[test]
    fn alignment_acts_only_beyond_the_curve_by_hand() {
        let p = params();
        let x_j = v(8.0, 0.0); // tolerated: sqrt(20) = 4.472136
                               // v_i = (6, 0), v_j = 0: v_ij = 6 > 4.472136:
                               // 0.5 · (6 − 4.472136) · (−6, 0)/6 = (−0.763932, 0) (0.5 (6 − √20) = 0.7639320225).
        let got = alignment(&Vec3::zeros(), &v(6.0, 0.0), &x_j, &Vec3::zeros(), &p);
        assert!(close(&got, &v(-0.763_932_022_5, 0.0), 1e-9), "{got:?}");
        // v_i = (4, 0): 4 < 4.472136, within the curve: nothing.
        let got = alignment(&Vec3::zeros(), &v(4.0, 0.0), &x_j, &Vec3::zeros(), &p);
        assert_eq!(got, Vec3::zeros());
        // Equal velocities: nothing.
        let got = alignment(&Vec3::zeros(), &v(4.0, 1.0), &x_j, &v(4.0, 1.0), &p);
        assert_eq!(got, Vec3::zeros());
        // Up close (r = 3, tolerated = v_frict = 1): v_i = (3, 0), v_j = (0, 1),
        // v_ij = √10 = 3.162278; 0.5 · (√10 − 1)/√10 · (−3, 1) = 0.341886 · (−3, 1)
        // = (−1.025658, 0.341886) (0.3418861170 · 3 = 1.0256583510).
        let got = alignment(&Vec3::zeros(), &v(3.0, 0.0), &v(0.0, 3.0), &v(0.0, 1.0), &p);
        assert!(
            close(&got, &v(-1.025_658_351, 0.341_886_117), 1e-9),
            "{got:?}"
        );
        // It is a velocity alignment: the difference after adding it is smaller.
        let after = (v(3.0, 0.0) + got - v(0.0, 1.0)).norm();
        assert!(after < 10f64.sqrt());
    }

    #[test]
    fn shill_inside_near_a_wall_by_hand() {
        let p = params(); // walls at ±50, v_shill = 2, r0_shill = 1, a = p = 1
                          // x = (48, 0), v = (1, 0).
                          // +x wall: r_is = 2, D(2 − 1) = D(1) = sqrt(2 − 1) = 1; v_s = (−2, 0),
                          //   v_is = 3 > 1: (3 − 1) · (−3, 0)/3 = (−2, 0).
                          // −x wall: r_is = 98, D(97) = sqrt(193) = 13.89 > |(1,0) − (2,0)| = 1: 0.
                          // ±y walls: r_is = 50, D(49) = sqrt(97) = 9.85 > |(1, ±2)| = 2.24: 0.
        let got = arena_shills(&v(48.0, 0.0), &v(1.0, 0.0), &p, &WALLS);
        assert!(close(&got, &v(-2.0, 0.0), 1e-15), "{got:?}");
        // The single wall term, by itself.
        let one = shill(2.0, &v(1.0, 0.0), &v(-2.0, 0.0), &p);
        assert!(close(&one, &v(-2.0, 0.0), 1e-15));
        // In the corner (49.5, 49.5) at rest: r_is = 0.5 on both near walls, D(−0.5) = 0:
        // the whole difference to each shill, (−2, 0) + (0, −2).
        let got = arena_shills(&v(49.5, 49.5), &Vec3::zeros(), &p, &WALLS);
        assert!(close(&got, &v(-2.0, -2.0), 1e-15), "{got:?}");
        // In the middle at rest: every wall 50 away, D(49) = 9.85 > 2: nothing.
        assert_eq!(
            arena_shills(&Vec3::zeros(), &Vec3::zeros(), &p, &WALLS),
            Vec3::zeros()
        );
    }

    #[test]
    fn shill_outside_the_arena_by_hand() {
        let p = params();
        // x = (53, 0), v = (1, 0): 3 m beyond the +x wall, r_is = −3, D = 0: the whole
        // difference, v_s − v_i = (−2, 0) − (1, 0) = (−3, 0). Other walls: as inside, 0.
        let got = arena_shills(&v(53.0, 0.0), &v(1.0, 0.0), &p, &WALLS);
        assert!(close(&got, &v(-3.0, 0.0), 1e-15), "{got:?}");
        // Beyond the −y wall at rest: (0, +2).
        let got = arena_shills(&v(0.0, -60.0), &Vec3::zeros(), &p, &WALLS);
        assert!(close(&got, &v(0.0, 2.0), 1e-15), "{got:?}");
    }

    #[test]
    fn shill_walls_in_3d_include_the_floor_and_ceiling() {
        let p = params();
        let x = Vec3::new(0.0, 0.0, 49.5);
        // 2D: there is no z wall.
        assert_eq!(arena_shills(&x, &Vec3::zeros(), &p, &WALLS), Vec3::zeros());
        // 3D: the +z wall is 0.5 m away, D(−0.5) = 0: (0, 0, −2).
        let walls = Walls { dims: 3, ..WALLS };
        let got = arena_shills(&x, &Vec3::zeros(), &p, &walls);
        assert!(close(&got, &Vec3::new(0.0, 0.0, -2.0), 1e-15), "{got:?}");
    }

    #[test]
    fn self_propulsion_has_magnitude_v_flock_along_the_velocity() {
        // v = (3, 4), |v| = 5: 4 · (0.6, 0.8) = (2.4, 3.2).
        assert!(close(
            &self_propulsion(&v(3.0, 4.0), 4.0),
            &v(2.4, 3.2),
            1e-15
        ));
        // Slow or fast, the magnitude is v_flock.
        assert!((self_propulsion(&v(0.01, 0.0), 4.0).norm() - 4.0).abs() < 1e-15);
        assert!((self_propulsion(&v(0.0, -30.0), 4.0) - v(0.0, -4.0)).norm() < 1e-15);
        assert_eq!(self_propulsion(&Vec3::zeros(), 4.0), Vec3::zeros());
    }

    fn msg(sender: u32, pos: [f64; 3], vel: [f64; 3]) -> RadioMsg {
        RadioMsg {
            sender,
            sent_at: 0.0,
            arrived_at: 0.0,
            pos,
            vel,
            ..Default::default()
        }
    }

    #[test]
    fn the_controller_sums_eq_10_with_the_optimised_parameters_by_hand() {
        // Defaults, in a 250 m arena. Agent at 0 moving (4, 0).
        // Self-propulsion: (4, 0).
        // Neighbour 1 at (20, 0) moving (4, 0): repulsion 0.13 · (25.6 − 20) · (−1, 0)
        //   = (−0.728, 0); no velocity difference, no alignment.
        // Neighbour 2 at (0, 86) moving (0, 4): beyond r0_rep; v_ij = |(4, −4)| = 4√2
        //   = 5.656854; tolerated max(0.63, D(86 − 85.3 = 0.7, 4.16, 3.2)): switch at
        //   4.16/3.2² = 0.40625 < 0.7, so sqrt(2 · 4.16 · 0.7 − (4.16/3.2)²)
        //   = sqrt(5.824 − 1.69) = sqrt(4.134) = 2.033224;
        //   0.05 · (5.656854 − 2.033224)/5.656854 · (−4, 4) = 0.0320287 · (−4, 4)
        //   = (−0.128115, 0.128115).
        // Walls 125 m away: D(124.7, 3.02, 3.55) = sqrt(753.188 − 0.72369) = 27.43 exceeds
        //   every |v_i − v_s| (17.6, 9.6, 14.18, 14.18): nothing.
        // Sum: (4 − 0.728 − 0.128115, 0.128115) = (3.143885, 0.128115)
        //   (3.1438853253, 0.1281146747).
        let mut cfg = Config::default();
        cfg.flocking.arena_size = 250.0;
        cfg.agent.controller = "vasarhelyi2018".into();
        let c = Vasarhelyi2018::from_config(&cfg);
        // The section itself, and the walls at ±125 m.
        assert_eq!(c.params, cfg.vasarhelyi);
        assert_eq!(
            c.walls,
            Walls {
                half: 125.0,
                dims: 2
            }
        );
        let mut table = NeighbourTable::new();
        table.merge(
            0,
            &[
                msg(2, [0.0, 86.0, 0.0], [0.0, 4.0, 0.0]),
                msg(1, [20.0, 0.0, 0.0], [4.0, 0.0, 0.0]),
            ],
        );
        let own = Measured {
            t: 0.0,
            pos: Vec3::zeros(),
            vel: v(4.0, 0.0),
            target: v(100.0, 0.0),
        };
        let got = c.desired_velocity(&own, &table);
        assert!(
            close(&got, &v(3.143_885_325_3, 0.128_114_674_7), 1e-9),
            "{got:?}"
        );
        assert_eq!(c.name(), "vasarhelyi2018");
        // The Agent caps the sum at robot.v_max (Eq. 11); the controller does not.
        let fast = Measured {
            vel: v(0.0, 20.0),
            ..own
        };
        let alone = NeighbourTable::new();
        let mut cfg_fast = cfg.clone();
        cfg_fast.vasarhelyi.v_flock = 50.0;
        cfg_fast.flocking.arena_size = 1e6; // walls too far to matter
        let got = Vasarhelyi2018::from_config(&cfg_fast).desired_velocity(&fast, &alone);
        assert!((got - v(0.0, 50.0)).norm() < 1e-12, "{got:?}");
    }
}
