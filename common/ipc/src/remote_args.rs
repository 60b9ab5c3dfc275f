//! The bridge role of a run with agents on other machines, in one place and without
//! zenoh: its arguments ([`BridgeArgs`]), built by the supervisor with `to_argv` and read
//! back by the bridge with `parse` (`bridge --run-dir DIR --run-id ID --world-pid PID
//! --ids 1,3 --listen tcp/HOST:PORT --token-file FILE [--zenoh-config FILE]`), and what
//! it reports to the supervisor on its stdout ([`BridgeReport`]).
//! Not for: what the bridge does (see `swarm-remote`), the endpoint (see `endpoint`) or
//! the local roles (see `role_args`).

use crate::endpoint::Endpoint;
use crate::role_args::RoleArgsError;
use crate::run::RunId;
use std::path::PathBuf;

/// The arguments of the bridge role: the world's services of the remote agents `ids`
/// carried over zenoh on `listen`, hellos checked against the token in `token_file`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BridgeArgs {
    /// The run directory, for `config.toml` (which the bridge hands to remote agents).
    pub run_dir: PathBuf,
    pub run_id: RunId,
    /// The world process: the bridge exits when it is gone.
    pub world_pid: u32,
    /// The agents that run on other machines, in increasing order.
    pub ids: Vec<u32>,
    pub listen: Endpoint,
    /// The file that holds the run's token (one line).
    pub token_file: PathBuf,
    /// The user's zenoh configuration file (`swarm run --zenoh-config`), if any.
    pub zenoh_config: Option<PathBuf>,
}

pub(crate) const BRIDGE_USAGE: &str =
    "--run-dir DIR --run-id ID --world-pid PID --ids I,J,.. --listen tcp/HOST:PORT --token-file FILE [--zenoh-config FILE]";

impl BridgeArgs {
    /// Parses the bridge's command line (the supervisor's; the order is free).
    pub fn parse(args: &[String]) -> Result<BridgeArgs, RoleArgsError> {
        let (mut run_dir, mut run_id, mut world_pid, mut ids, mut listen, mut token_file) =
            (None, None, None, None, None, None);
        let mut zenoh_config = None;
        let mut it = args.iter();
        while let Some(a) = it.next() {
            let opt: &'static str = match a.as_str() {
                "--run-dir" => "--run-dir",
                "--run-id" => "--run-id",
                "--world-pid" => "--world-pid",
                "--ids" => "--ids",
                "--listen" => "--listen",
                "--token-file" => "--token-file",
                "--zenoh-config" => "--zenoh-config",
                _ => {
                    return Err(RoleArgsError::Unknown {
                        arg: a.clone(),
                        usage: BRIDGE_USAGE,
                    })
                }
            };
            let value = it.next().ok_or(RoleArgsError::NoValue(opt))?;
            let number = |v: &str| {
                v.parse::<u32>()
                    .map_err(|source| RoleArgsError::NotANumber {
                        arg: opt,
                        value: v.to_string(),
                        source,
                    })
            };
            match opt {
                "--run-dir" => run_dir = Some(PathBuf::from(value)),
                "--run-id" => run_id = Some(RunId::parse(value).map_err(RoleArgsError::RunId)?),
                "--world-pid" => world_pid = Some(number(value)?),
                "--ids" => {
                    ids = Some(
                        value
                            .split(',')
                            .map(number)
                            .collect::<Result<Vec<u32>, _>>()?,
                    )
                }
                "--listen" => {
                    listen = Some(Endpoint::parse(value).map_err(RoleArgsError::Endpoint)?)
                }
                "--zenoh-config" => zenoh_config = Some(PathBuf::from(value)),
                _ => token_file = Some(PathBuf::from(value)),
            }
        }
        Ok(BridgeArgs {
            run_dir: run_dir.ok_or(RoleArgsError::Missing("--run-dir DIR"))?,
            run_id: run_id.ok_or(RoleArgsError::Missing("--run-id ID"))?,
            world_pid: world_pid.ok_or(RoleArgsError::Missing("--world-pid PID"))?,
            ids: ids.ok_or(RoleArgsError::Missing("--ids I,J,.."))?,
            listen: listen.ok_or(RoleArgsError::Missing("--listen tcp/HOST:PORT"))?,
            token_file: token_file.ok_or(RoleArgsError::Missing("--token-file FILE"))?,
            zenoh_config,
        })
    }

    /// The arguments, without the role.
    pub fn to_argv(&self) -> Vec<String> {
        let ids: Vec<String> = self.ids.iter().map(u32::to_string).collect();
        let mut v = vec![
            "--run-dir".to_string(),
            self.run_dir.display().to_string(),
            "--run-id".into(),
            self.run_id.0.clone(),
            "--world-pid".into(),
            self.world_pid.to_string(),
            "--ids".into(),
            ids.join(","),
            "--listen".into(),
            self.listen.to_string(),
            "--token-file".into(),
            self.token_file.display().to_string(),
        ];
        if let Some(f) = &self.zenoh_config {
            v.push("--zenoh-config".into());
            v.push(f.display().to_string());
        }
        v
    }
}

/// What the bridge tells its supervisor, one line each on its standard output:
/// `admitted ID` or `refused ID|- REASON` (`-`: a hello whose key names no agent), and
/// once, at its end, `figures JSON` (the `"remote"` object of `summary.json` as the
/// bridge measured it: `swarm_rundir::remote::Remote`, kept as text here).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum BridgeReport {
    /// Agent `id`'s hello was admitted.
    Admitted(u32),
    /// A hello was refused (counted by the supervisor; the first per agent is logged).
    Refused { agent: Option<u32>, reason: String },
    /// The bridge's figures at its end (one line of JSON, not parsed here).
    Figures(String),
}

impl BridgeReport {
    /// The line, without its newline.
    pub fn to_line(&self) -> String {
        match self {
            BridgeReport::Admitted(id) => format!("admitted {id}"),
            BridgeReport::Refused { agent, reason } => match agent {
                Some(id) => format!("refused {id} {reason}"),
                None => format!("refused - {reason}"),
            },
            BridgeReport::Figures(json) => format!("figures {json}"),
        }
    }

    /// A line back; `None` if it is none of the three.
    pub fn parse(line: &str) -> Option<BridgeReport> {
        let (kind, rest) = line.split_once(' ')?;
        match kind {
            "admitted" => rest.trim().parse().ok().map(BridgeReport::Admitted),
            "figures" if !rest.contains('\n') => Some(BridgeReport::Figures(rest.to_string())),
            "refused" => {
                let (who, reason) = rest.split_once(' ')?;
                let agent = match who {
                    "-" => None,
                    id => Some(id.parse().ok()?),
                };
                Some(BridgeReport::Refused {
                    agent,
                    reason: reason.to_string(),
                })
            }
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_bridge_reports_round_trip() {
        for r in [
            BridgeReport::Admitted(3),
            BridgeReport::Refused {
                agent: Some(1),
                reason: "wrong token".into(),
            },
            BridgeReport::Refused {
                agent: None,
                reason: "not a hello".into(),
            },
            BridgeReport::Figures(r#"{"agents":[],"total":{}}"#.into()),
        ] {
            assert_eq!(BridgeReport::parse(&r.to_line()), Some(r));
        }
        assert_eq!(BridgeReport::parse("hello 3"), None);
        assert_eq!(BridgeReport::parse("refused x y"), None);
    }

    use super::*;

    #[test]
    fn the_bridge_arguments_round_trip_and_each_missing_one_is_named() {
        let b = BridgeArgs {
            run_dir: "/r/a b".into(),
            run_id: RunId("sw12x3f".into()),
            world_pid: 9,
            ids: vec![1, 3],
            listen: Endpoint::parse("tcp/127.0.0.1:7000").unwrap(),
            token_file: "/r/a b/remote.token".into(),
            zenoh_config: None,
        };
        let v = b.to_argv();
        assert_eq!(
            v.join(" "),
            "--run-dir /r/a b --run-id sw12x3f --world-pid 9 --ids 1,3 --listen tcp/127.0.0.1:7000 --token-file /r/a b/remote.token"
        );
        assert_eq!(BridgeArgs::parse(&v).unwrap(), b);
        let e = BridgeArgs::parse(&v[..10]).unwrap_err();
        assert_eq!(e.to_string(), "missing --token-file FILE");
        let mut bad = v.clone();
        bad[7] = "1,x".into();
        assert!(BridgeArgs::parse(&bad)
            .unwrap_err()
            .to_string()
            .starts_with("--ids: \"x\""));
        let with = BridgeArgs {
            zenoh_config: Some("/etc/z.json5".into()),
            ..b
        };
        let v = with.to_argv();
        assert_eq!(v[12..], ["--zenoh-config", "/etc/z.json5"]);
        assert_eq!(BridgeArgs::parse(&v).unwrap(), with);
    }
}
