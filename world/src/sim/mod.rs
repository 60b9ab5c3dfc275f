//! The simulation: true states and everything the paper's robot model does to them, as
//! pure state and stages with no clocks, processes or files.
//! Not for: running it (see `run`).

pub mod free;
pub mod gps;
pub mod init;
pub mod newest;
pub mod radio;
pub mod rejection;
pub mod robot;
pub mod stats;
pub mod step;
