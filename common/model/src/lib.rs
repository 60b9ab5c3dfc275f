//! `swarm-model`: the vocabulary of the model that every swarm crate shares.
//!
//! Configuration and its validation ([`Config`], table-driven by [`config::KEYS`]), the
//! `#[repr(C)]` wire messages exchanged between the world and the agents
//! ([`protocol`]) and the views of an agent's delivered messages ([`delivered`]), the order parameters of the paper (Eq. 11, 12, [`order`]) and those
//! of Vásárhelyi et al. 2018 ([`clusters`], [`arena`], [`order`]), a spatial
//! hash grid ([`grid`]), Appendix B's GPS law as numbers ([`gps_law`]), vector helpers ([`vecmath`]) and deterministic random streams
//! ([`rng`]). It has no IPC and no libc: it builds and tests alone (`cargo test -p
//! swarm-model`); the feature `zero-copy`, which `swarm-ipc` turns on, derives
//! iceoryx2's `ZeroCopySend` on the wire messages.
//!
//! Not for: physics (see `swarm-world`), controllers (see `swarm-agent`), services and
//! processes (see `swarm-ipc`), run files (see `swarm-rundir`).

pub mod aoi;
pub mod arena;
pub mod clusters;
pub mod config;
pub mod delivered;
pub mod gps_law;
pub mod grid;
pub mod order;
pub mod protocol;
pub mod rng;
pub mod vecmath;

pub use config::Config;
pub use vecmath::Vec3;
