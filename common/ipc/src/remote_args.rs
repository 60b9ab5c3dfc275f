//! The command lines of agents on other machines, in one place and without zenoh: the
//! [`Endpoint`] a bridge listens on and a remote agent connects to (`tcp/HOST:PORT`, the
//! only transport built in), and the bridge role's arguments ([`BridgeArgs`]), built by
//! the supervisor with `to_argv` and read back by the bridge with `parse`:
//! `bridge --run-dir DIR --run-id ID --world-pid PID --ids 1,3 --listen tcp/HOST:PORT
//! --token-file FILE`.
//! Not for: what the bridge does (see `swarm-remote`) or the local roles (see `role_args`).

use crate::role_args::RoleArgsError;
use crate::run::RunId;
use std::path::PathBuf;

/// The endpoint `swarm run --listen` takes by default: nothing beyond this machine.
pub const DEFAULT_LISTEN: &str = "tcp/127.0.0.1:7447";

/// Why an endpoint was refused (bad input); each names what is valid.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum EndpointError {
    /// Not `tcp/…`: the only transport this build carries.
    #[error("{0:?}: only tcp endpoints are built in; give tcp/HOST:PORT, e.g. tcp/127.0.0.1:7447")]
    NotTcp(String),
    /// `tcp/` without `HOST:PORT`.
    #[error("{0:?}: no HOST:PORT after tcp/; give tcp/HOST:PORT, e.g. tcp/127.0.0.1:7447 (IPv6: tcp/[::1]:7447)")]
    NoHostPort(String),
    /// The port is not a number in 1..=65535.
    #[error("{0:?}: the port must be a number from 1 to 65535, e.g. tcp/127.0.0.1:7447")]
    BadPort(String),
}

/// A zenoh endpoint of the tcp transport: `tcp/HOST:PORT`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Endpoint {
    host: String,
    port: u16,
}

impl Endpoint {
    /// Parses `tcp/HOST:PORT` (HOST an address, `[v6 address]` or a name).
    pub fn parse(s: &str) -> Result<Endpoint, EndpointError> {
        let Some(rest) = s.strip_prefix("tcp/") else {
            return Err(EndpointError::NotTcp(s.to_string()));
        };
        let Some((host, port)) = rest.rsplit_once(':') else {
            return Err(EndpointError::NoHostPort(s.to_string()));
        };
        if host.is_empty() || host == "[]" || host.contains('/') {
            return Err(EndpointError::NoHostPort(s.to_string()));
        }
        match port.parse::<u16>() {
            Ok(port) if port > 0 => Ok(Endpoint {
                host: host.to_string(),
                port,
            }),
            _ => Err(EndpointError::BadPort(s.to_string())),
        }
    }

    /// The port.
    pub fn port(&self) -> u16 {
        self.port
    }

    /// Whether only this machine can reach it (127.0.0.0/8, `[::1]`, `localhost`).
    pub fn is_loopback(&self) -> bool {
        self.host == "localhost"
            || self.host == "[::1]"
            || self
                .host
                .parse::<std::net::Ipv4Addr>()
                .is_ok_and(|a| a.is_loopback())
    }
}

impl std::fmt::Display for Endpoint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "tcp/{}:{}", self.host, self.port)
    }
}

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
}

pub(crate) const BRIDGE_USAGE: &str =
    "--run-dir DIR --run-id ID --world-pid PID --ids I,J,.. --listen tcp/HOST:PORT --token-file FILE";

impl BridgeArgs {
    /// Parses the bridge's command line (the supervisor's; the order is free).
    pub fn parse(args: &[String]) -> Result<BridgeArgs, RoleArgsError> {
        let (mut run_dir, mut run_id, mut world_pid, mut ids, mut listen, mut token_file) =
            (None, None, None, None, None, None);
        let mut it = args.iter();
        while let Some(a) = it.next() {
            let opt: &'static str = match a.as_str() {
                "--run-dir" => "--run-dir",
                "--run-id" => "--run-id",
                "--world-pid" => "--world-pid",
                "--ids" => "--ids",
                "--listen" => "--listen",
                "--token-file" => "--token-file",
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
        })
    }

    /// The arguments, without the role.
    pub fn to_argv(&self) -> Vec<String> {
        let ids: Vec<String> = self.ids.iter().map(u32::to_string).collect();
        vec![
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
        ]
    }
}

/// What the bridge tells its supervisor, one line each on its standard output:
/// `admitted ID` or `refused ID|- REASON` (`-`: a hello whose key names no agent).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum BridgeReport {
    /// Agent `id`'s hello was admitted.
    Admitted(u32),
    /// A hello was refused (counted by the supervisor; the first per agent is logged).
    Refused { agent: Option<u32>, reason: String },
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
        }
    }

    /// A line back; `None` if it is none of the two.
    pub fn parse(line: &str) -> Option<BridgeReport> {
        let (kind, rest) = line.split_once(' ')?;
        match kind {
            "admitted" => rest.trim().parse().ok().map(BridgeReport::Admitted),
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
        ] {
            assert_eq!(BridgeReport::parse(&r.to_line()), Some(r));
        }
        assert_eq!(BridgeReport::parse("hello 3"), None);
        assert_eq!(BridgeReport::parse("refused x y"), None);
    }

    use super::*;

    #[test]
    fn endpoints_are_tcp_host_port_and_each_mistake_is_named() {
        let e = Endpoint::parse(DEFAULT_LISTEN).unwrap();
        assert_eq!((e.to_string().as_str(), e.port()), (DEFAULT_LISTEN, 7447));
        assert!(e.is_loopback());
        assert!(Endpoint::parse("tcp/[::1]:9").unwrap().is_loopback());
        assert!(Endpoint::parse("tcp/localhost:9").unwrap().is_loopback());
        assert!(!Endpoint::parse("tcp/0.0.0.0:7447").unwrap().is_loopback());
        assert!(!Endpoint::parse("tcp/board.local:7447").unwrap().is_loopback());
        for (bad, kind) in [
            ("udp/127.0.0.1:7447", "only tcp"),
            ("127.0.0.1:7447", "only tcp"),
            ("tcp/127.0.0.1", "no HOST:PORT"),
            ("tcp/:7447", "no HOST:PORT"),
            ("tcp/127.0.0.1:0", "the port must be"),
            ("tcp/127.0.0.1:70000", "the port must be"),
            ("tcp/127.0.0.1:x", "the port must be"),
        ] {
            let msg = Endpoint::parse(bad).unwrap_err().to_string();
            assert!(msg.contains(kind) && msg.contains("tcp/"), "{bad}: {msg}");
        }
    }

    #[test]
    fn the_bridge_arguments_round_trip_and_each_missing_one_is_named() {
        let b = BridgeArgs {
            run_dir: "/r/a b".into(),
            run_id: RunId("sw12x3f".into()),
            world_pid: 9,
            ids: vec![1, 3],
            listen: Endpoint::parse("tcp/127.0.0.1:7000").unwrap(),
            token_file: "/r/a b/remote.token".into(),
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
    }
}
