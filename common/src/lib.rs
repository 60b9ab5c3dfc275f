//! `swarm-common`: the vocabulary every swarm process shares.
//!
//! Configuration and its validation, the `#[repr(C)]` wire messages exchanged between
//! the world and the agents, the order parameters of the paper (Eq. 11, 12), a spatial
//! hash grid, vector helpers and deterministic random streams.
//!
//! Not for: physics (see `swarm-world`), controllers (see `swarm-agent`), processes or
//! files (see `swarm-tools`).

pub mod config;
pub mod grid;
pub mod ipc;
pub mod order;
pub mod protocol;
pub mod rng;
pub mod signals;
pub mod vecmath;

pub use config::Config;
pub use vecmath::Vec3;
