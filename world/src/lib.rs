//! `swarm-world`: the only place that knows where the robots truly are.
//!
//! | what | where |
//! | --- | --- |
//! | Eq. (1): controller acceleration, a_max, outer noise, Euler–Maruyama | [`robot`] |
//! | Appendix B: GPS inner noise | [`gps`] |
//! | radio medium: range r_c, delay t_del, jitter, loss | [`radio`] |
//! | initial conditions | [`init`] |
//! | the step pipeline (sense, commit commands, integrate, collisions) | [`world`] |
//! | the step loop shared by the in-process engine and the world process | [`driver`] |
//! | trajectory.csv, metrics.csv and the time averages | [`record`] |
//! | the true state for viewers (`swarm view`) over iceoryx2 | [`telemetry`] |
//!
//! Not for: controllers (see `swarm-agent`), transport or files (see `swarm-tools`).

pub mod control;
pub mod driver;
pub mod gps;
pub mod init;
pub mod process;
pub mod radio;
pub mod record;
pub mod report;
pub mod resume;
pub mod robot;
pub mod telemetry;
pub mod world;

pub use world::{Rejection, World};
