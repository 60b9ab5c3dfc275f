//! Agents on other machines (`swarm run --remote IDS --listen ENDPOINT [--token-file
//! F] [--zenoh-config FILE]`), as the launch layer sees them: which ids, the endpoint,
//! the run's token and its file, the user's zenoh configuration file, the line each
//! remote agent is started with, and the bridge process's command line. The bridge itself (zenoh) is `swarm-remote`'s, re-executed as the hidden role
//! `swarm bridge`: this crate never compiles zenoh.
//! Not for: carrying the services (see `swarm-remote`) or supervising the bridge (see
//! `supervisor`).

use crate::error::{LaunchError, Result};
use std::io::Write;
use std::os::unix::fs::OpenOptionsExt;
use std::path::{Path, PathBuf};
use swarm_ipc::{BridgeArgs, Endpoint, RunId};

/// The file the supervisor writes the run's token into, in the run directory.
pub const TOKEN_FILE: &str = "remote.token";

/// The remote agents of a run.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RemoteAgents {
    /// Their ids, increasing.
    ids: Vec<u32>,
    listen: Endpoint,
    /// The token file the user gave; `None`: a fresh token in the run directory.
    token_file: Option<PathBuf>,
    /// The user's zenoh configuration file for the bridge (absolute), if any.
    zenoh_config: Option<PathBuf>,
}

impl RemoteAgents {
    /// `--remote IDS` (`all`, or ids and ranges as for `--agent-cmd`: `3`, `0-2`,
    /// `0,4,7-9`) of a run of `agents`, listening on `listen` (`tcp/HOST:PORT`), with
    /// the token of `token_file` if given (it must hold one).
    pub fn parse(
        ids: &str,
        agents: u32,
        listen: &str,
        token_file: Option<&Path>,
    ) -> Result<RemoteAgents> {
        let bad = |problem| LaunchError::RemoteIds {
            spec: ids.to_string(),
            problem,
        };
        let list = if ids.trim() == "all" {
            (0..agents).collect()
        } else {
            let mut v = crate::agent_cmd::parse_ids(ids, agents).map_err(bad)?;
            v.sort_unstable();
            if let Some(w) = v.windows(2).find(|w| w[0] == w[1]) {
                return Err(bad(crate::agent_cmd::Problem::NamedTwice(w[0])));
            }
            v
        };
        let listen = Endpoint::parse(listen).map_err(LaunchError::Listen)?;
        if let Some(f) = token_file {
            read_token(f)?;
        }
        Ok(RemoteAgents {
            ids: list,
            listen,
            token_file: token_file.map(Path::to_path_buf),
            zenoh_config: None,
        })
    }

    /// The bridge's session starts from the zenoh configuration file `path` (JSON5, as
    /// zenoh reads it; see `swarm_remote`'s session for what the run sets on top). It
    /// must exist (bad input); its content is checked by the front end that has zenoh,
    /// and again by the bridge.
    pub fn with_zenoh_config(mut self, path: &Path) -> Result<RemoteAgents> {
        let abs = std::fs::canonicalize(path).map_err(|source| LaunchError::ZenohConfigFile {
            path: path.to_path_buf(),
            source,
        })?;
        self.zenoh_config = Some(abs);
        Ok(self)
    }

    /// The user's zenoh configuration file, if any.
    pub fn zenoh_config(&self) -> Option<&Path> {
        self.zenoh_config.as_deref()
    }

    /// Whether agent `id` runs on another machine.
    pub fn has(&self, id: u32) -> bool {
        self.ids.binary_search(&id).is_ok()
    }

    pub fn ids(&self) -> &[u32] {
        &self.ids
    }

    pub fn listen(&self) -> &Endpoint {
        &self.listen
    }

    /// The run's token file: the user's, or a fresh token written to `dir/remote.token`
    /// (mode 0600, only its owner can read it).
    pub(crate) fn token_file(&self, dir: &Path) -> Result<PathBuf> {
        if let Some(f) = &self.token_file {
            return std::fs::canonicalize(f).map_err(|source| LaunchError::TokenFile {
                path: f.clone(),
                source,
            });
        }
        let path = dir.join(TOKEN_FILE);
        let mut random = [0u8; 16];
        let made = std::fs::File::open("/dev/urandom")
            .and_then(|mut f| std::io::Read::read_exact(&mut f, &mut random))
            .and_then(|()| {
                let hex: String = random.iter().map(|b| format!("{b:02x}")).collect();
                let mut f = std::fs::OpenOptions::new()
                    .write(true)
                    .create_new(true)
                    .mode(0o600)
                    .open(&path)?;
                writeln!(f, "{hex}")
            });
        made.map_err(|source| LaunchError::WriteToken {
            path: path.clone(),
            source,
        })?;
        Ok(path)
    }

    /// The line that starts remote agent `id` on its machine.
    pub fn agent_line(&self, run: &RunId, id: u32, token_file: &Path) -> String {
        format!(
            "swarm agent --connect {} --run {} --id {id} --token-file {}",
            self.listen,
            run.0,
            token_file.display()
        )
    }

    /// The bridge's arguments for run `run` in `dir`, whose world is `world_pid`.
    pub(crate) fn bridge_args(
        &self,
        dir: &Path,
        run: &RunId,
        world_pid: u32,
        token_file: &Path,
    ) -> BridgeArgs {
        BridgeArgs {
            run_dir: dir.to_path_buf(),
            run_id: run.clone(),
            world_pid,
            ids: self.ids.clone(),
            listen: self.listen.clone(),
            token_file: token_file.to_path_buf(),
            zenoh_config: self.zenoh_config.clone(),
        }
    }
}

/// A token file the user gave must hold a token (its first line, not empty).
fn read_token(path: &Path) -> Result<()> {
    let text = std::fs::read_to_string(path).map_err(|source| LaunchError::TokenFile {
        path: path.to_path_buf(),
        source,
    })?;
    if text.lines().next().unwrap_or("").trim().is_empty() {
        return Err(LaunchError::EmptyToken(path.to_path_buf()));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_are_all_or_a_list_and_mistakes_are_bad_input() {
        let r = RemoteAgents::parse("all", 3, "tcp/127.0.0.1:7447", None).unwrap();
        assert_eq!(r.ids(), &[0, 1, 2]);
        let r = RemoteAgents::parse("4,0-1", 6, "tcp/127.0.0.1:7447", None).unwrap();
        assert_eq!(r.ids(), &[0, 1, 4]);
        assert!(r.has(4) && !r.has(2));
        for (ids, listen, says) in [
            ("5", "tcp/127.0.0.1:7447", "no agent 5 (agents are 0..3"),
            ("0,0", "tcp/127.0.0.1:7447", "agent 0 already"),
            ("x", "tcp/127.0.0.1:7447", "is not an agent id"),
            ("0", "udp/127.0.0.1:7447", "only tcp"),
        ] {
            let e = RemoteAgents::parse(ids, 3, listen, None).unwrap_err();
            assert!(e.is_bad_input(), "{e}");
            let msg = swarm_ipc::chain(&e);
            assert!(msg.contains(says), "{ids} {listen}: {msg}");
        }
        let e = RemoteAgents::parse("0", 3, DEFAULT, Some(Path::new("/no/such/file"))).unwrap_err();
        assert!(
            e.is_bad_input() && e.to_string().contains("/no/such/file"),
            "{e}"
        );
    }

    const DEFAULT: &str = swarm_ipc::DEFAULT_LISTEN;

    #[test]
    fn a_fresh_token_is_written_for_its_owner_only_and_named_in_the_agent_line() {
        use std::os::unix::fs::PermissionsExt;
        let dir = std::env::temp_dir().join(format!("swarm-remote-token-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let r = RemoteAgents::parse("1", 2, DEFAULT, None).unwrap();
        let f = r.token_file(&dir).unwrap();
        let mode = std::fs::metadata(&f).unwrap().permissions().mode() & 0o777;
        let token = std::fs::read_to_string(&f).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
        assert_eq!(mode, 0o600);
        assert_eq!(token.trim().len(), 32);
        assert!(token.trim().chars().all(|c| c.is_ascii_hexdigit()));
        let run = RunId("sw1x2".into());
        assert_eq!(
            r.agent_line(&run, 1, &f),
            format!(
                "swarm agent --connect tcp/127.0.0.1:7447 --run sw1x2 --id 1 --token-file {}",
                f.display()
            )
        );
    }
}
