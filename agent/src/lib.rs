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
//! The [`Agent`] turns a `Sense` sample into a `Command`: it keeps a
//! [`neighbours::NeighbourTable`] and a [`clock::SensorClock`], and asks its
//! [`controller::Controller`] for the desired velocity, which it caps at v_max.
//!
//! A controller is a trait ([`controller`]); the registry [`controllers`] maps each value
//! of `agent.controller` to one:
//!
//! | `agent.controller` | controller |
//! | --- | --- |
//! | `paper` (default) | the paper's for the scenario: `flocking` for `flocking`, `tracking` for `target` and `hover` |
//! | `flocking` | [`controllers::flocking::Flocking`], Eq. (7) |
//! | `tracking` | [`controllers::tracking::Tracking`], Eq. (10) |
//! | `boids` | [`controllers::boids::Boids`], an example that is not the paper's |
//! | `vasarhelyi2018` | [`controllers::vasarhelyi2018::Vasarhelyi2018`], the successor model of Vásárhelyi et al. 2018 (keys of `[vasarhelyi]`) |
//!
//! Adding one is a file in `controllers/` and its row in the registry
//! (docs/ARCHITECTURE.md, *Adding a controller*). A controller from outside the registry
//! (the Python package's agent helper) runs in the same agent process through
//! [`process::main_with`] (and `swarm_remote::run_agent_with` over zenoh).
//!
//! In free mode the agent runs on its own timer over a [`FreeLink`] ([`run_free`]): the
//! local process's is iceoryx2, a remote agent's (crate `swarm-remote`) zenoh.
//!
//! Not for: physics, true positions or
//! transport. The agent only ever sees what its sensors and its radio give it.

pub mod agent;
pub mod clock;
pub mod controller;
pub mod controllers;
mod error;
pub mod flocking;
mod free;
mod free_ipc;
mod free_link;
mod hostile;
pub mod neighbours;
pub mod pair;
mod ports;
pub mod process;
pub mod sigmoid;
pub mod tracking;

pub use agent::Agent;
pub use controller::{Controller, ControllerError};
pub use error::AgentError;
pub use free::{run as run_free, Me as FreeMe};
pub use free_link::FreeLink;
