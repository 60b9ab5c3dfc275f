//! `swarm-agent`: one robot's on-board computer.
//!
//! Where the paper's equations live:
//!
//! | equation | function |
//! | --- | --- |
//! | Eq. (2) self-propulsion | [`flocking::self_propulsion`] |
//! | Eq. (3) repulsion | [`pair::repulsion`] |
//! | Eq. (4) viscous friction | [`pair::viscous_friction`] |
//! | Eq. (5) shill wall, R̃ | [`flocking::shill_wall`], [`flocking::arena_edge_distance`] |
//! | Eq. (6) sigmoid | [`sigmoid::sigmoid`] |
//! | Eq. (7) flocking desired velocity | [`flocking::flocking_velocity`] |
//! | Eq. (8) target attraction | [`tracking::target_attraction`] |
//! | Eq. (9) saturation at v_0 | [`tracking::saturated_attraction`] |
//! | Eq. (10) tracking desired velocity | [`tracking::tracking_velocity`] |
//!
//! The [`Agent`] wires them to a [`neighbours::NeighbourTable`] and a
//! [`clock::SensorClock`]: it turns a `Sense` sample into a `Command`. Not for: physics,
//! true positions or transport. The agent only ever sees what its sensors and its radio
//! give it.

pub mod agent;
pub mod clock;
pub mod controller;
pub mod controllers;
pub mod flocking;
mod free;
pub mod neighbours;
pub mod pair;
pub mod process;
pub mod sigmoid;
pub mod tracking;

pub use agent::Agent;
