//! The command lines of a run's two roles, in one place: the supervisor builds them with
//! `to_argv`, the world and agent processes (and the environment of an external agent
//! program) read them back with `parse`. What is on the wire is fixed (external agent
//! programs parse it, docs/AGENT_PROTOCOL.md §2):
//! `world --run-dir DIR --run-id ID [--write-resume] [--resume]` and
//! `agent --run-dir DIR --run-id ID --id N --world-pid PID [--hostile]`.
//! Not for: what a role does with them (see `swarm_world::process`, `swarm_agent::process`)
//! or starting the processes (the supervisor).

use crate::error::IpcError;
use crate::run::RunId;
use std::path::PathBuf;

/// Why a role's command line was refused (always bad input).
#[derive(Debug, thiserror::Error)]
pub enum RoleArgsError {
    /// An option that takes a value came last.
    #[error("{0} needs a value")]
    NoValue(&'static str),
    /// A number option's value is not a whole number.
    #[error("{arg}: {value:?} is not a whole number")]
    NotANumber {
        arg: &'static str,
        value: String,
        #[source]
        source: std::num::ParseIntError,
    },
    /// The `--run-id` value is not a run id.
    #[error("--run-id")]
    RunId(#[source] IpcError),
    /// An argument the role does not take.
    #[error("unknown argument {arg:?}; expected {usage}")]
    Unknown { arg: String, usage: &'static str },
    /// A required option is not there.
    #[error("missing {0}")]
    Missing(&'static str),
    /// Neither `world` nor `agent`.
    #[error("unknown role {0:?}; expected world or agent")]
    UnknownRole(String),
    /// A zenoh endpoint that is not `tcp/HOST:PORT` (the bridge's `--listen`).
    #[error("--listen")]
    Endpoint(#[source] crate::endpoint::EndpointError),
}

/// The arguments of the world role.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct WorldArgs {
    /// The run directory: `config.toml` is read from it, the recorder writes into it.
    pub run_dir: PathBuf,
    pub run_id: RunId,
    /// Write resume points (`resume.json`) as the recorder flushes.
    pub write_resume: bool,
    /// Continue the run from the run directory's resume point.
    pub resume: bool,
}

/// The arguments of an agent role (our agent's; an external program gets the same but
/// `--hostile`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct AgentArgs {
    /// The run directory, for `config.toml`.
    pub run_dir: PathBuf,
    pub run_id: RunId,
    pub id: u32,
    /// The world process: the agent exits when it is gone.
    pub world_pid: u32,
    /// Send malformed commands too (tests of the world's input checks).
    pub hostile: bool,
}

/// A role and its arguments: the whole command line after the executable.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum RoleArgs {
    World(WorldArgs),
    Agent(AgentArgs),
}

const WORLD_USAGE: &str = "--run-dir DIR --run-id ID [--write-resume] [--resume]";
const AGENT_USAGE: &str = "--run-dir DIR --run-id ID --id N --world-pid PID [--hostile]";

/// The options of both roles, as `parse` meets them.
#[derive(Default)]
struct Seen {
    run_dir: Option<PathBuf>,
    run_id: Option<RunId>,
    id: Option<u32>,
    world_pid: Option<u32>,
    flags: Vec<&'static str>,
}

/// Reads `args` taking the value options `values` and the flags `flags`.
fn scan(
    args: &[String],
    values: &[&'static str],
    flags: &[&'static str],
    usage: &'static str,
) -> Result<Seen, RoleArgsError> {
    let mut seen = Seen::default();
    let mut it = args.iter();
    while let Some(a) = it.next() {
        if let Some(&flag) = flags.iter().find(|f| **f == a) {
            seen.flags.push(flag);
            continue;
        }
        let Some(&opt) = values.iter().find(|o| **o == a) else {
            return Err(RoleArgsError::Unknown {
                arg: a.clone(),
                usage,
            });
        };
        let value = it.next().ok_or(RoleArgsError::NoValue(opt))?;
        let number = || {
            value
                .parse::<u32>()
                .map_err(|source| RoleArgsError::NotANumber {
                    arg: opt,
                    value: value.clone(),
                    source,
                })
        };
        match opt {
            "--run-dir" => seen.run_dir = Some(PathBuf::from(value)),
            "--run-id" => seen.run_id = Some(RunId::parse(value).map_err(RoleArgsError::RunId)?),
            "--id" => seen.id = Some(number()?),
            _ => seen.world_pid = Some(number()?),
        }
    }
    Ok(seen)
}

impl WorldArgs {
    /// Parses `--run-dir DIR --run-id ID [--write-resume] [--resume]`.
    pub fn parse(args: &[String]) -> Result<WorldArgs, RoleArgsError> {
        let s = scan(
            args,
            &["--run-dir", "--run-id"],
            &["--write-resume", "--resume"],
            WORLD_USAGE,
        )?;
        Ok(WorldArgs {
            run_dir: s.run_dir.ok_or(RoleArgsError::Missing("--run-dir DIR"))?,
            run_id: s.run_id.ok_or(RoleArgsError::Missing("--run-id ID"))?,
            write_resume: s.flags.contains(&"--write-resume"),
            resume: s.flags.contains(&"--resume"),
        })
    }

    /// The arguments, without the role, in the order the supervisor has always passed them.
    pub fn to_argv(&self) -> Vec<String> {
        let mut v = vec![
            "--run-dir".to_string(),
            self.run_dir.display().to_string(),
            "--run-id".into(),
            self.run_id.0.clone(),
        ];
        if self.write_resume {
            v.push("--write-resume".into());
        }
        if self.resume {
            v.push("--resume".into());
        }
        v
    }
}

impl AgentArgs {
    /// Parses `--run-dir DIR --run-id ID --id N --world-pid PID [--hostile]`.
    pub fn parse(args: &[String]) -> Result<AgentArgs, RoleArgsError> {
        let s = scan(
            args,
            &["--run-dir", "--run-id", "--id", "--world-pid"],
            &["--hostile"],
            AGENT_USAGE,
        )?;
        Ok(AgentArgs {
            run_dir: s.run_dir.ok_or(RoleArgsError::Missing("--run-dir DIR"))?,
            run_id: s.run_id.ok_or(RoleArgsError::Missing("--run-id ID"))?,
            id: s.id.ok_or(RoleArgsError::Missing("--id N"))?,
            world_pid: s
                .world_pid
                .ok_or(RoleArgsError::Missing("--world-pid PID"))?,
            hostile: s.flags.contains(&"--hostile"),
        })
    }

    /// The arguments, without the role: the four of every agent (an external program's
    /// too), then `--hostile` if set.
    pub fn to_argv(&self) -> Vec<String> {
        let mut v = vec![
            "--run-dir".to_string(),
            self.run_dir.display().to_string(),
            "--run-id".into(),
            self.run_id.0.clone(),
            "--id".into(),
            self.id.to_string(),
            "--world-pid".into(),
            self.world_pid.to_string(),
        ];
        if self.hostile {
            v.push("--hostile".into());
        }
        v
    }
}

impl RoleArgs {
    /// Parses a role's command line: its name (`world` or `agent`) and its arguments.
    pub fn parse(role: &str, args: &[String]) -> Result<RoleArgs, RoleArgsError> {
        match role {
            "world" => WorldArgs::parse(args).map(RoleArgs::World),
            "agent" => AgentArgs::parse(args).map(RoleArgs::Agent),
            other => Err(RoleArgsError::UnknownRole(other.to_string())),
        }
    }

    /// The command line after the executable: the role, then its arguments.
    pub fn to_argv(&self) -> Vec<String> {
        let (role, mut rest) = match self {
            RoleArgs::World(w) => ("world", w.to_argv()),
            RoleArgs::Agent(a) => ("agent", a.to_argv()),
        };
        rest.insert(0, role.to_string());
        rest
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::chain;

    fn argv(a: &[&str]) -> Vec<String> {
        a.iter().map(|s| s.to_string()).collect()
    }

    fn world(write_resume: bool, resume: bool) -> WorldArgs {
        WorldArgs {
            run_dir: "/r/a b".into(),
            run_id: RunId("sw12x3f".into()),
            write_resume,
            resume,
        }
    }

    fn agent(hostile: bool) -> AgentArgs {
        AgentArgs {
            run_dir: "/r".into(),
            run_id: RunId("sw1x2".into()),
            id: 4,
            world_pid: 9,
            hostile,
        }
    }

    #[test]
    fn every_role_round_trips_and_the_wire_stays_as_it_was() {
        for (w, r) in [(false, false), (true, false), (false, true), (true, true)] {
            let x = RoleArgs::World(world(w, r));
            let v = x.to_argv();
            assert_eq!(RoleArgs::parse(&v[0], &v[1..]).unwrap(), x);
        }
        for h in [false, true] {
            let x = RoleArgs::Agent(agent(h));
            let v = x.to_argv();
            assert_eq!(RoleArgs::parse(&v[0], &v[1..]).unwrap(), x);
        }
        // What the supervisor has always passed, and external programs read.
        assert_eq!(
            RoleArgs::World(world(true, true)).to_argv().join(" "),
            "world --run-dir /r/a b --run-id sw12x3f --write-resume --resume"
        );
        assert_eq!(
            agent(false).to_argv().join(" "),
            "--run-dir /r --run-id sw1x2 --id 4 --world-pid 9"
        );
        assert_eq!(
            RoleArgs::Agent(agent(true)).to_argv().join(" "),
            "agent --run-dir /r --run-id sw1x2 --id 4 --world-pid 9 --hostile"
        );
        // The order is free on input.
        let a = AgentArgs::parse(&argv(&[
            "--id",
            "4",
            "--hostile",
            "--world-pid",
            "9",
            "--run-id",
            "sw1x2",
            "--run-dir",
            "/r",
        ]))
        .unwrap();
        assert_eq!(a, agent(true));
    }

    #[test]
    fn each_bad_argument_is_named() {
        let full = [
            "--run-dir",
            "/r",
            "--run-id",
            "sw1x2",
            "--id",
            "4",
            "--world-pid",
            "9",
        ];
        let agent_err = |a: &[&str]| chain(&AgentArgs::parse(&argv(a)).unwrap_err());
        for (i, missing) in ["--run-dir DIR", "--run-id ID", "--id N", "--world-pid PID"]
            .iter()
            .enumerate()
        {
            let mut a = full.to_vec();
            a.drain(2 * i..2 * i + 2);
            assert_eq!(agent_err(&a), format!("missing {missing}"));
        }
        assert_eq!(
            agent_err(&["--run-dir", "/r", "--id", "x"]),
            "--id: \"x\" is not a whole number: caused by invalid digit found in string"
        );
        assert_eq!(
            agent_err(&["--world-pid", "-1"]),
            "--world-pid: \"-1\" is not a whole number: caused by invalid digit found in string"
        );
        assert_eq!(agent_err(&["--run-dir"]), "--run-dir needs a value");
        assert_eq!(
            agent_err(&["--run-id", "SW1"]),
            "--run-id: caused by run id \"SW1\" is not of the form <namespace><pid>x<hex>"
        );
        assert_eq!(
            agent_err(&["--resume"]),
            format!("unknown argument \"--resume\"; expected {AGENT_USAGE}")
        );
        let e = WorldArgs::parse(&argv(&[
            "--run-dir",
            "/r",
            "--run-id",
            "sw1x2",
            "--id",
            "3",
        ]))
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            format!("unknown argument \"--id\"; expected {WORLD_USAGE}")
        );
        let e = WorldArgs::parse(&argv(&["--run-dir", "/r"])).unwrap_err();
        assert_eq!(e.to_string(), "missing --run-id ID");
        let e = RoleArgs::parse("hog", &[]).unwrap_err();
        assert_eq!(
            e.to_string(),
            "unknown role \"hog\"; expected world or agent"
        );
    }
}
