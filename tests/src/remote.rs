//! Runs with agents on other machines, on this one (loopback only): a free tcp port for
//! `--listen`, and a `swarm run --remote …` whose standard error is collected by a thread
//! (so that the supervisor never blocks on it) and searched for the `swarm agent
//! --connect …` line it prints for each remote agent.

use crate::run::{poll, swarm_bin, NAMESPACE};
use std::io::Read;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// `tcp/127.0.0.1:PORT` with a port the system just gave out and took back.
pub fn free_endpoint() -> String {
    let l = std::net::TcpListener::bind("127.0.0.1:0").expect("bind a loopback port");
    format!("tcp/127.0.0.1:{}", l.local_addr().unwrap().port())
}

/// A supervisor with remote agents, and everything it wrote on stderr so far.
pub struct RemoteRun {
    pub child: Child,
    stderr: Arc<Mutex<String>>,
}

impl RemoteRun {
    /// Starts `swarm args…` in `cwd` (the tests' namespace, `env` added).
    pub fn start(cwd: &Path, args: &[&str], env: &[(&str, &str)]) -> RemoteRun {
        let mut child = Command::new(swarm_bin())
            .args(args)
            .current_dir(cwd)
            .env("SWARM_NAMESPACE", NAMESPACE)
            .envs(env.iter().copied())
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .expect("spawn swarm run");
        let mut pipe = child.stderr.take().unwrap();
        let stderr = Arc::new(Mutex::new(String::new()));
        let to = stderr.clone();
        std::thread::spawn(move || {
            let mut buf = [0u8; 4096];
            while let Ok(n) = pipe.read(&mut buf) {
                if n == 0 {
                    break;
                }
                to.lock()
                    .unwrap()
                    .push_str(&String::from_utf8_lossy(&buf[..n]));
            }
        });
        RemoteRun { child, stderr }
    }

    /// What it wrote on stderr so far.
    pub fn stderr(&self) -> String {
        self.stderr.lock().unwrap().clone()
    }

    /// The arguments after `swarm` of the line it printed for remote agent `id` (hang
    /// guard 60 s).
    pub fn agent_line(&self, id: u32) -> Vec<String> {
        let needle = format!("--id {id} ");
        poll(
            Duration::from_secs(60),
            || format!("no line for agent {id} in:\n{}", self.stderr()),
            || {
                let err = self.stderr();
                let line = err
                    .lines()
                    .find(|l| l.contains("swarm agent --connect") && l.contains(&needle))?;
                let words: Vec<String> = line.split_whitespace().map(String::from).collect();
                (words[0] == "swarm").then(|| words[1..].to_vec())
            },
        )
    }

    /// Starts remote agent `id` as the line says, with `token_file` instead of the one
    /// it names if given; its stderr is piped.
    pub fn start_agent(&self, id: u32, token_file: Option<&Path>) -> Child {
        let mut args = self.agent_line(id);
        if let Some(f) = token_file {
            let at = args.iter().position(|a| a == "--token-file").unwrap();
            args[at + 1] = f.display().to_string();
        }
        Command::new(swarm_bin())
            .args(&args)
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .expect("spawn a remote agent")
    }
}
