//! The controller: what an agent computes at each sensor tick. Given what the robot
//! measured of itself, where the target is and its neighbour table, a controller returns
//! the desired velocity; the [`Agent`](crate::Agent) then caps it at v_max and sends it.
//!
//! A controller is built once per agent from the [`Config`](swarm_model::Config) (its
//! parameters are fixed for the run, the dimension among them) and is a pure function
//! of its inputs afterwards: `&self`, no state carried from one tick to the next, so
//! equal inputs give bit-equal outputs in every engine. The name-to-constructor table is
//! [`crate::controllers`]. A controller built outside the registry (the Python package's,
//! which calls a Python object) may fail at a tick ([`Controller::try_desired_velocity`],
//! [`ControllerError`]): the agent then stops. Not for: the v_max saturation, the clock,
//! the neighbour table's upkeep (see `agent`) or choosing a controller by name (see
//! `controllers`).

use crate::neighbours::NeighbourTable;
use swarm_model::Vec3;

/// What an agent knows of itself at a sensor tick, besides its neighbours.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measured {
    /// The tick's simulated time on the agent's clock (s): the neighbours' `sent_at` and
    /// `arrived_at` are on the same time line.
    pub t: f64,
    /// x_i: the measured (GPS) position (m).
    pub pos: Vec3,
    /// v_i: the measured velocity (m/s).
    pub vel: Vec3,
    /// x_trg: the target's position as sensed (m).
    pub target: Vec3,
}

/// One robot's control law: the desired velocity at a tick.
///
/// Implementations read only their arguments and their parameters. The neighbour table
/// iterates in ascending sender id, so a sum over it runs in a fixed order (float
/// addition is not associative: the order is part of determinism).
pub trait Controller: std::fmt::Debug + Send + Sync {
    /// The name this controller has in the registry (`agent.controller`).
    fn name(&self) -> &'static str;

    /// The desired velocity `v_i^d` for the measured state `own` and the neighbours heard,
    /// before the Agent saturates it at v_max. Must be finite for finite inputs.
    fn desired_velocity(&self, own: &Measured, neighbours: &NeighbourTable) -> Vec3;

    /// What the [`Agent`](crate::Agent) calls: the desired velocity, or why there is
    /// none, which ends the agent (its ports closed, exit 1). The registry's controllers
    /// never fail (the default calls [`Controller::desired_velocity`]); one that calls
    /// into another language (a Python controller that raised or returned a wrong value)
    /// does.
    fn try_desired_velocity(
        &self,
        own: &Measured,
        neighbours: &NeighbourTable,
    ) -> Result<Vec3, ControllerError> {
        Ok(self.desired_velocity(own, neighbours))
    }
}

/// Why a controller gave no desired velocity, or could not be built.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ControllerError {
    /// The controller could not be built from the run's configuration (its words).
    #[error("cannot build the controller: {0}")]
    Build(String),
    /// The controller failed at a tick (its words: what it raised or returned).
    #[error("the controller failed: {0}")]
    Failed(String),
}
