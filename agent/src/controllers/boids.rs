//! An example controller, **not the paper's**: alignment, cohesion and separation in the
//! spirit of Reynolds' boids (1987), kept as small as a controller can be, to show how one
//! is added (docs/ARCHITECTURE.md, *Adding a controller*). Registry name `boids`.
//!
//! `v_i^d = v_flock (v_i + Σ_j v_j) / |v_i + Σ_j v_j|   (alignment: head the way the
//!                                                        neighbourhood moves)
//!        + C_coh (x_CoM − x_i)                         (cohesion: a spring to the local
//!                                                        centre of mass)
//!        + Σ_j v_ij^rep                                (separation: Eq. 3)`
//!
//! with v_flock, D and r_0 from the `[flocking]` table, the local centre of mass of
//! [`crate::tracking::local_centre_of_mass`] (own position included) and the fixed gain
//! [`COHESION_GAIN`]. There is no wall and no target: the flock drifts freely. Not for:
//! reproducing any figure of the paper (use `paper`, `flocking` or `tracking`).

use crate::controller::{Controller, Measured};
use crate::neighbours::NeighbourTable;
use crate::pair::{repulsion, PairParams};
use crate::tracking::local_centre_of_mass;
use swarm_model::vecmath::unit_or_zero;
use swarm_model::{Config, Vec3};

/// C_coh (1/s): how strongly an agent is pulled towards its local centre of mass. Fixed
/// (no configuration key): this controller is an example.
pub const COHESION_GAIN: f64 = 0.1;

/// The example's parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoidsParams {
    /// v_flock (m/s): the speed of the alignment term.
    pub v_flock: f64,
    /// C_coh (1/s).
    pub cohesion: f64,
    /// D and r_0 of the separation (Eq. 3); C_frict and r_min are not used.
    pub pair: PairParams,
}

/// Alignment: `v_flock (v_i + Σ_j v_j) / |v_i + Σ_j v_j|`, zero when the velocities
/// cancel (or all are zero).
pub fn alignment<'a>(
    v_i: &Vec3,
    neighbour_vels: impl Iterator<Item = &'a Vec3>,
    v_flock: f64,
) -> Vec3 {
    let sum = neighbour_vels.fold(*v_i, |s, v| s + v);
    unit_or_zero(&sum) * v_flock
}

/// Cohesion: `C_coh (x_CoM − x_i)`.
#[inline]
pub fn cohesion(x_i: &Vec3, x_com: &Vec3, gain: f64) -> Vec3 {
    (x_com - x_i) * gain
}

/// The example's desired velocity: alignment + cohesion + Σ_j repulsion (Eq. 3), in that
/// order, the sums over the neighbours in the order given. Not yet saturated at v_max.
pub fn boids_velocity<'a, I>(x_i: &Vec3, v_i: &Vec3, neighbours: I, p: &BoidsParams) -> Vec3
where
    I: Iterator<Item = (&'a Vec3, &'a Vec3)> + Clone,
{
    let align = alignment(v_i, neighbours.clone().map(|(_, v)| v), p.v_flock);
    let x_com = local_centre_of_mass(x_i, neighbours.clone().map(|(x, _)| x));
    let separation = neighbours.fold(Vec3::zeros(), |s, (x_j, _)| {
        s + repulsion(&(x_j - x_i), &p.pair)
    });
    align + cohesion(x_i, &x_com, p.cohesion) + separation
}

/// The example controller (registry name `boids`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Boids(pub BoidsParams);

impl Boids {
    pub fn from_config(cfg: &Config) -> Self {
        Boids(BoidsParams {
            v_flock: cfg.flocking.v_flock,
            cohesion: COHESION_GAIN,
            pair: PairParams::from_config(cfg),
        })
    }
}

impl Controller for Boids {
    fn name(&self) -> &'static str {
        "boids"
    }

    /// [`boids_velocity`]; the target is not used.
    fn desired_velocity(&self, own: &Measured, neighbours: &NeighbourTable) -> Vec3 {
        let n = neighbours.iter().map(|n| (&n.pos, &n.vel));
        boids_velocity(&own.pos, &own.vel, n, &self.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use swarm_model::protocol::RadioMsg;

    fn v(x: f64, y: f64) -> Vec3 {
        Vec3::new(x, y, 0.0)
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
    fn two_neighbours_by_hand() {
        // Defaults: v_flock = 2, D = 1, r_0 = 8, C_coh = 0.1.
        // Agent at 0 moving (1, 0). Neighbour 1 at (6, 0) moving (0, 1), neighbour 2 at
        // (0, 12) moving (1, 1).
        // Alignment: Σ v = (2, 2), unit (1, 1)/√2, times 2: (√2, √2) = (1.414214, 1.414214).
        // Cohesion: CoM = ((0 + 6 + 0)/3, (0 + 0 + 12)/3) = (2, 4); 0.1 (2, 4) = (0.2, 0.4).
        // Separation: neighbour 1 at 6 < r_0: D (6 − 8)/6 · (6, 0) = (−2, 0);
        // neighbour 2 at 12 > r_0: 0.
        // Sum: (1.414214 + 0.2 − 2, 1.414214 + 0.4) = (−0.385786, 1.814214)
        //      (√2 − 1.8 = −0.3857864376, √2 + 0.4 = 1.8142135624).
        let c = Boids::from_config(&Config::default());
        let mut table = NeighbourTable::new();
        table.merge(
            0,
            &[
                msg(2, [0.0, 12.0, 0.0], [1.0, 1.0, 0.0]),
                msg(1, [6.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
            ],
        );
        let own = Measured {
            t: 0.0,
            pos: Vec3::zeros(),
            vel: v(1.0, 0.0),
            target: v(100.0, 0.0),
        };
        let got = c.desired_velocity(&own, &table);
        let expect = v(-0.385_786_437_6, 1.814_213_562_4);
        assert!((got - expect).amax() < 1e-9, "{got:?}");
        assert_eq!(c.name(), "boids");
    }

    #[test]
    fn alone_it_keeps_heading_at_v_flock_and_at_rest_it_stays() {
        let p = Boids::from_config(&Config::default()).0;
        let none: [(Vec3, Vec3); 0] = [];
        // Alone: CoM = self, no separation; alignment is v_flock along v_i.
        let got = boids_velocity(
            &v(5.0, 5.0),
            &v(0.0, 3.0),
            none.iter().map(|(x, v)| (x, v)),
            &p,
        );
        assert_eq!(got, v(0.0, 2.0));
        let got = boids_velocity(
            &v(5.0, 5.0),
            &Vec3::zeros(),
            none.iter().map(|(x, v)| (x, v)),
            &p,
        );
        assert_eq!(got, Vec3::zeros());
        // Opposite velocities cancel: no alignment, only cohesion to the pair's midpoint
        // (20 m apart, beyond r_0): 0.1 · (10, 0) = (1, 0).
        let n = [(v(20.0, 0.0), v(-1.0, 0.0))];
        let got = boids_velocity(
            &Vec3::zeros(),
            &v(1.0, 0.0),
            n.iter().map(|(x, v)| (x, v)),
            &p,
        );
        assert_eq!(got, v(1.0, 0.0));
    }
}
