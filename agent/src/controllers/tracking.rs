//! The paper's collective target-tracking controller (Section 4): Eq. (8)–(10) of
//! [`crate::tracking`] behind the [`Controller`] trait, with the parameters of the
//! `[target]` table and the pair terms of `[flocking]`. Registry name `tracking`; `paper`
//! picks it for `scenario = "target"` and `"hover"`. Not for: the equations themselves
//! (see `tracking` and `pair`).

use crate::controller::{Controller, Measured};
use crate::neighbours::NeighbourTable;
use crate::pair::PairParams;
use crate::tracking::{tracking_velocity, TrackingParams};
use swarm_model::{Config, Vec3};

/// Eq. (10): the saturated attraction to the local centre of mass and the target, and
/// the pair terms.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tracking(pub TrackingParams);

impl Tracking {
    pub fn from_config(cfg: &Config) -> Self {
        Tracking(TrackingParams {
            v0: cfg.target.v0,
            r_com: cfg.target.r_com,
            r_trg: cfg.target.r_trg,
            transition: cfg.target.transition,
            pair: PairParams::from_config(cfg),
        })
    }
}

impl Controller for Tracking {
    fn name(&self) -> &'static str {
        "tracking"
    }

    /// Eq. (10) towards `own.target`.
    fn desired_velocity(&self, own: &Measured, neighbours: &NeighbourTable) -> Vec3 {
        let n = neighbours.iter().map(|n| (&n.pos, &n.vel));
        tracking_velocity(&own.pos, &own.vel, &own.target, n, &self.0)
    }
}
