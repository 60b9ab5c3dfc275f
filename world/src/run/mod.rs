//! Running the simulation: the step loop shared by the in-process engine and the world
//! process, the recorder and its time averages, resume points, the world process with
//! its control channel and telemetry.
//! Not for: the model (see `sim`).

pub mod averages;
mod awaited;
pub mod control;
pub mod driver;
mod error;
mod exchange;
mod free;
mod free_state;
mod ports;
pub mod process;
pub mod record;
mod rejection_row;
pub mod report;
pub mod resume;
mod sense_port;
mod supervisor_link;
pub mod telemetry;
mod timing;
