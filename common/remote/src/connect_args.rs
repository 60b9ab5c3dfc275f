//! The command line of our agent on another machine: `swarm agent --connect ENDPOINT
//! --run RUN --id K --token-file F`, exactly what `swarm run --remote` prints for each
//! remote agent, and optionally `--zenoh-config FILE` (anything else zenoh can do). Every
//! mistake names what is valid (bad input, exit 2).
//! Not for: the local agent role (`swarm_ipc::AgentArgs`).

use crate::error::RemoteError;
use std::path::PathBuf;
use swarm_ipc::{Endpoint, RunId};

/// What `swarm agent --connect …` takes.
const USAGE: &str =
    "swarm agent --connect tcp/HOST:PORT --run RUN --id K --token-file FILE [--zenoh-config FILE]";

/// The arguments of a remote agent.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ConnectArgs {
    /// The world's endpoint (its `swarm run --listen`).
    pub connect: Endpoint,
    /// The run id the world printed.
    pub run: String,
    pub id: u32,
    /// The file that holds the run's token.
    pub token_file: PathBuf,
    /// A zenoh configuration file (JSON5) for the session: TLS, routers, scouting…
    pub zenoh_config: Option<PathBuf>,
}

impl ConnectArgs {
    /// Whether an agent's command line is a remote agent's (it has `--connect`).
    pub fn wanted(args: &[String]) -> bool {
        args.iter().any(|a| a == "--connect")
    }

    /// Parses the arguments after `swarm agent` (the order is free).
    pub fn parse(args: &[String]) -> Result<ConnectArgs, RemoteError> {
        let usage = |what: String| RemoteError::Usage(format!("{what}; usage: {USAGE}"));
        let (mut connect, mut run, mut id, mut token_file) = (None, None, None, None);
        let mut zenoh_config = None;
        let mut it = args.iter();
        while let Some(a) = it.next() {
            let opt = a.as_str();
            if !matches!(
                opt,
                "--connect" | "--run" | "--id" | "--token-file" | "--zenoh-config"
            ) {
                return Err(usage(format!("unknown argument {a:?}")));
            }
            let value = it
                .next()
                .ok_or_else(|| usage(format!("{opt} needs a value")))?;
            match opt {
                "--connect" => {
                    connect =
                        Some(Endpoint::parse(value).map_err(|e| usage(format!("--connect {e}")))?)
                }
                "--run" => {
                    let r = RunId::parse(value).map_err(|e| usage(format!("--run: {e}")))?;
                    run = Some(r.0)
                }
                "--id" => {
                    id = Some(value.parse::<u32>().map_err(|_| {
                        usage(format!("--id {value:?}: not an agent id (0, 1, 2, …)"))
                    })?)
                }
                "--zenoh-config" => zenoh_config = Some(PathBuf::from(value)),
                _ => token_file = Some(PathBuf::from(value)),
            }
        }
        let missing = |what: &str| usage(format!("missing {what}"));
        Ok(ConnectArgs {
            connect: connect.ok_or_else(|| missing("--connect tcp/HOST:PORT"))?,
            run: run.ok_or_else(|| missing("--run RUN"))?,
            id: id.ok_or_else(|| missing("--id K"))?,
            token_file: token_file.ok_or_else(|| missing("--token-file FILE"))?,
            zenoh_config,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn argv(a: &str) -> Vec<String> {
        a.split_whitespace().map(String::from).collect()
    }

    #[test]
    fn the_printed_line_parses_and_each_mistake_is_named() {
        let a = ConnectArgs::parse(&argv(
            "--connect tcp/127.0.0.1:7447 --run sw12x3f --id 2 --token-file /r/remote.token",
        ))
        .unwrap();
        assert_eq!(
            (a.connect.to_string().as_str(), a.run.as_str(), a.id),
            ("tcp/127.0.0.1:7447", "sw12x3f", 2)
        );
        assert_eq!(a.zenoh_config, None);
        let z = ConnectArgs::parse(&argv(
            "--zenoh-config /r/z.json5 --connect tcp/127.0.0.1:7447 --run sw12x3f --id 2 --token-file t",
        ))
        .unwrap();
        assert_eq!(z.zenoh_config, Some(PathBuf::from("/r/z.json5")));
        assert!(ConnectArgs::wanted(&argv("--id 2 --connect x")));
        assert!(!ConnectArgs::wanted(&argv("--run-dir /r --id 2")));
        for (line, says) in [
            (
                "--connect udp/1.2.3.4:1 --run sw1x2 --id 0 --token-file t",
                "only tcp",
            ),
            ("--connect tcp/h:1 --run SW --id 0 --token-file t", "--run"),
            (
                "--connect tcp/h:1 --run sw1x2 --id x --token-file t",
                "--id \"x\"",
            ),
            (
                "--connect tcp/h:1 --run sw1x2 --token-file t",
                "missing --id K",
            ),
            (
                "--connect tcp/h:1 --run sw1x2 --id 0",
                "missing --token-file",
            ),
            (
                "--connect tcp/h:1 --run sw1x2 --id 0 --world-pid 3",
                "unknown argument",
            ),
            (
                "--connect tcp/h:1 --run sw1x2 --id 0 --token-file t --zenoh-config",
                "--zenoh-config needs a value",
            ),
        ] {
            let e = ConnectArgs::parse(&argv(line)).unwrap_err();
            assert!(e.is_bad_input());
            let msg = e.to_string();
            assert!(
                msg.contains(says) && msg.contains("usage: swarm agent --connect"),
                "{line}: {msg}"
            );
        }
    }
}
