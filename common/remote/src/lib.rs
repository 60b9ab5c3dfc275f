//! `swarm-remote`: agents on other machines. The world's per-agent services of the
//! run's remote agents are carried over zenoh (tcp, loopback by default) with the same
//! payload bytes as the iceoryx2 protocol, under one key-expression prefix per run
//! (`swarm/<run id>/agent/<id>/{sense,command,hello,fix,clock}`, module `keys`):
//!
//! * the **bridge** ([`run_bridge`], the hidden role `swarm bridge`, started and
//!   supervised by `swarm run --remote`) takes the remote agents' place on the run's
//!   iceoryx2 services: to the world they are agents like the others, so a lockstep run
//!   over zenoh is the same run, bit for bit; it answers the clock exchange, limits
//!   floods, and says its figures (the `"remote"` object of `summary.json`) at its end;
//! * the **far end** ([`run_agent`], `swarm agent --connect ENDPOINT --run RUN
//!   --id K --token-file F`, [`ConnectArgs`]) is our `swarm_agent::Agent` on another
//!   machine, in every mode (free mode: the local free agent's loop over zenoh), which
//!   rides out a cut link of up to [`JOIN_WAIT`] and joins again; [`run_agent_with`]
//!   runs it with a controller its caller builds (the Python package's agent helper);
//! * the **clock exchange** (NTP style, [`ClockSample`], [`ClockEstimator`],
//!   [`ClockStats`]) measures each remote agent's round-trip time and clock offset; the
//!   far end puts the world's instants on its own clock with it;
//! * the **hello** ([`Hello`], [`Welcome`], [`Refusal`]) admits an agent only with the
//!   run's token ([`read_token`]), run id and one of its remote ids, checked by the
//!   bridge's [`Gate`]; every command must carry the session key of its welcome.
//!
//! Every payload is written and read by module `wire`, field by field, as the bytes of the
//! `#[repr(C)]` messages. Errors are [`RemoteError`] (zenoh's and iceoryx2's kept as
//! sources). This crate is the only one that compiles zenoh, and only the `swarm`
//! binary's `remote` feature pulls it in.
//!
//! Not for: the world or the supervisor (they know the bridge only as a process, its
//! command line, `swarm_ipc::BridgeArgs`, and its reports, `swarm_ipc::BridgeReport`).

mod bridge;
mod clock_sync;
mod connect_args;
mod error;
mod gate;
mod hello;
mod keys;
mod remote_agent;
mod session;
mod token;
mod wire;

pub use bridge::main as run_bridge;
pub use clock_sync::{ClockEstimator, ClockSample, ClockStats};
pub use connect_args::ConnectArgs;
pub use error::{RemoteError, WireError};
pub use gate::Gate;
pub use hello::{Hello, Refusal, Welcome};
pub use remote_agent::{main as run_agent, main_with as run_agent_with, JOIN_WAIT};
pub use session::user_config as read_zenoh_config;
pub use token::read as read_token;
