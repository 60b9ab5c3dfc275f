//! `swarm-world`: the only place that knows where the robots truly are.
//!
//! Two layers, and every dependency points from `run` to `sim`:
//!
//! | what | where |
//! | --- | --- |
//! | Eq. (1): controller acceleration, a_max, outer noise, Euler–Maruyama | `sim::robot` |
//! | Appendix B: GPS inner noise | `sim::gps` |
//! | radio medium: range r_c, delay t_del, jitter, loss, broadcast semantics | `sim::radio` |
//! | initial conditions | `sim::init` |
//! | the step pipeline (sense, commit commands, integrate, collisions) | `sim::step` ([`World`]) |
//! | why a command is refused | `sim::rejection` ([`Rejection`]) |
//! | the world's counters and snapshots | `sim::stats` |
//! | the step loop shared by the in-process engine and the world process | [`driver`] |
//! | trajectory.csv, metrics.csv, aoi.csv rows (formats: `swarm-rundir`) | `run::record` ([`Recorder`]) |
//! | the time averages of summary.json | `run::averages` |
//! | resume points (`--world-restart`) | `run::resume` ([`ResumePoint`]) |
//! | the world process, its control lines, its report | [`process`], `run::control`, `run::report` |
//! | the true state for viewers (`swarm view`) over iceoryx2 | `run::telemetry` |
//!
//! Not for: controllers (see `swarm-agent`), supervising processes (see `swarm-tools`).

mod run;
mod sim;

pub use run::averages::{AverageSums, RecordStats};
pub use run::control::{ToSupervisor, ToWorld};
pub use run::driver;
pub use run::process;
pub use run::record::{RecordError, Recorder};
pub use run::report::{Health, LatencyHistogram, TransportStats, WorldReport};
pub use run::resume::{ResumeError, ResumePoint, RESUME_FILE};
pub use sim::free::{FreeStats, Taken};
pub use sim::gps::{gps_step, stationary_gps_error, GpsError, GpsParams, GPS_LAMBDA};
pub use sim::init::{initial_state, InitError, TARGET_START_DISTANCE};
pub use sim::radio::{RadioMedium, RadioParams, RadioStats};
pub use sim::rejection::Rejection;
pub use sim::robot::{controller_acceleration, integrate, outer_noise_std, IntegrationParameters};
pub use sim::stats::{metrics_of, Snapshot, WorldStats};
pub use sim::step::{RestoreError, SlotState, World};
pub use swarm_rundir::{Latency, Pacing};
