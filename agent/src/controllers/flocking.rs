//! The paper's self-propelled flocking controller (Section 3): Eq. (2)–(7) of
//! [`crate::flocking`] behind the [`Controller`] trait, with the parameters of the
//! `[flocking]` table. Registry name `flocking`; `paper` picks it for `scenario =
//! "flocking"`. Not for: the equations themselves (see `flocking` and `pair`).

use crate::controller::{Controller, Measured};
use crate::flocking::{flocking_velocity, FlockingParams};
use crate::neighbours::NeighbourTable;
use crate::pair::PairParams;
use swarm_model::{Config, Vec3};

/// Eq. (7): self-propulsion, shill walls of the square arena and the pair terms.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Flocking(pub FlockingParams);

impl Flocking {
    pub fn from_config(cfg: &Config) -> Self {
        Flocking(FlockingParams {
            v_flock: cfg.flocking.v_flock,
            pair: PairParams::from_config(cfg),
            arena_size: cfg.flocking.arena_size,
            shill: cfg.flocking.shill,
            wall_width: cfg.flocking.wall_width,
            dims: cfg.dims(),
        })
    }
}

impl Controller for Flocking {
    fn name(&self) -> &'static str {
        "flocking"
    }

    /// Eq. (7); the target is not used.
    fn desired_velocity(&self, own: &Measured, neighbours: &NeighbourTable) -> Vec3 {
        let n = neighbours.iter().map(|n| (&n.pos, &n.vel));
        flocking_velocity(&own.pos, &own.vel, n, &self.0)
    }
}
