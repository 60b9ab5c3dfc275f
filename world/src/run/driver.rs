//! The step loop, shared by the in-process engine and the world process: record,
//! check for the end, let the transport exchange sense samples and commands with the
//! due agents, advance. One loop for both is what makes them agree bit for bit.
//! Not for: how samples travel (an [`Exchange`] decides) or wall-clock pacing (the
//! realtime exchange paces itself).

use crate::run::averages::RecordStats;
use crate::run::record::{RecordError, Recorder};
use crate::sim::step::World;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// How sense samples reach the agents and commands come back.
pub trait Exchange {
    /// Why an exchange failed (`std::convert::Infallible` for one that cannot).
    type Error: std::error::Error + Send + Sync + 'static;

    /// Senses every agent in `due` (sorted by id) and submits the answers that count for
    /// this step. Lockstep transports wait for all of them; realtime ones take what has
    /// arrived by the end of the step.
    fn exchange(&mut self, world: &mut World, due: &[u32]) -> Result<(), Self::Error>;

    /// Polled once per step; `true` ends the run early.
    fn should_stop(&mut self) -> bool;
}

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    Completed,
    Interrupted,
}

impl Status {
    pub fn name(self) -> &'static str {
        match self {
            Status::Completed => "completed",
            Status::Interrupted => "interrupted",
        }
    }
}

/// Why the loop stopped before the end. What was recorded until then is on disk. `E` is
/// the error of the [`Exchange`].
#[derive(Debug, thiserror::Error)]
pub enum LoopError<E: std::error::Error + Send + Sync + 'static> {
    /// The recorder failed (see [`RecordError`]).
    #[error(transparent)]
    Record(#[from] RecordError),
    /// The transport failed to exchange samples and commands with the agents.
    #[error(transparent)]
    Exchange(E),
}

/// What the loop produced.
#[derive(Debug, Clone, PartialEq)]
pub struct LoopResult {
    pub status: Status,
    pub record: RecordStats,
    pub wall_s: f64,
}

/// Runs `world` to its configured duration (or until the exchange says stop),
/// recording every `record.interval`.
pub fn run<X: Exchange>(
    world: &mut World,
    exchange: &mut X,
    recorder: Recorder,
) -> Result<LoopResult, LoopError<X::Error>> {
    let total = world.config().total_steps();
    let started = Instant::now();
    let mut due = Vec::new();
    let mut status = Status::Completed;
    let result = loop {
        let k = world.step();
        if recorder.is_due(k) {
            if let Err(e) = recorder.record(world.snapshot()) {
                break Err(LoopError::Record(e));
            }
        }
        if k >= total {
            break Ok(());
        }
        if exchange.should_stop() {
            status = Status::Interrupted;
            break Ok(());
        }
        world.due_agents(&mut due);
        if let Err(e) = exchange.exchange(world, &due) {
            break Err(LoopError::Exchange(e));
        }
        world.advance();
    };
    let record = recorder.finish()?;
    result?;
    Ok(LoopResult {
        status,
        record,
        wall_s: started.elapsed().as_secs_f64(),
    })
}
