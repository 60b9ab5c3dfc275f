//! A bench run whose agents are remote, over zenoh, yet on this machine: `swarm run
//! --remote all --listen tcp/127.0.0.1:<free port>`, whose standard error is read by a
//! thread for the `swarm agent --connect …` line it prints for each agent; the bench
//! starts every agent with its line (this executable in place of `swarm`), waits for the
//! run, then for its agents (they leave on the world's shutdown), and kills what is left
//! after a deadline.
//! Not for: what the run measures (the parent module reads its summary).

use std::io::Read;
use std::path::Path;
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// Why a run with remote agents failed.
#[derive(Debug, thiserror::Error)]
pub enum RemoteRunError {
    /// A process could not be started or waited for: which.
    #[error("cannot {what}")]
    Spawn {
        what: String,
        #[source]
        source: std::io::Error,
    },
    /// No loopback port to listen on.
    #[error("no free loopback port")]
    Port(#[source] std::io::Error),
    /// The run did not print every agent's line within the deadline, or ended first.
    #[error("the run with {agents} remote agents printed {found} of their lines ({why}); its stderr:\n{stderr}")]
    NoLines {
        agents: u32,
        found: usize,
        why: String,
        stderr: String,
    },
    /// The run ended in failure, or had to be killed.
    #[error("the run with {agents} remote agents failed ({status}); its stderr:\n{stderr}")]
    Failed {
        agents: u32,
        status: String,
        stderr: String,
    },
}

/// `tcp/127.0.0.1:PORT` with a port the system just gave out and took back.
pub fn free_endpoint() -> Result<String, RemoteRunError> {
    let l = std::net::TcpListener::bind("127.0.0.1:0").map_err(RemoteRunError::Port)?;
    let port = l.local_addr().map_err(RemoteRunError::Port)?.port();
    Ok(format!("tcp/127.0.0.1:{port}"))
}

/// What a child wrote on stderr so far, collected by a thread.
fn collect(child: &mut Child) -> Arc<Mutex<String>> {
    let text = Arc::new(Mutex::new(String::new()));
    if let Some(mut pipe) = child.stderr.take() {
        let to = text.clone();
        std::thread::spawn(move || {
            let mut buf = [0u8; 4096];
            while let Ok(n) = pipe.read(&mut buf) {
                if n == 0 {
                    break;
                }
                to.lock()
                    .unwrap_or_else(|p| p.into_inner())
                    .push_str(&String::from_utf8_lossy(&buf[..n]));
            }
        });
    }
    text
}

/// The arguments after `swarm` of every `swarm agent --connect …` line in `stderr`.
fn agent_lines(stderr: &str) -> Vec<Vec<String>> {
    stderr
        .lines()
        .filter_map(|l| {
            let words: Vec<String> = l.split_whitespace().map(String::from).collect();
            (words.len() > 2 && words[0] == "swarm" && words[1] == "agent")
                .then(|| words[1..].to_vec())
        })
        .filter(|w| w.iter().any(|a| a == "--connect"))
        .collect()
}

/// Runs `run` (a `swarm run … --remote all --listen ENDPOINT` of `agents` agents) and
/// its agents, `program` each, started with their printed lines; gives up (killing
/// everything) after `deadline`.
pub fn run(
    mut run: Command,
    agents: u32,
    program: &Path,
    deadline: Duration,
) -> Result<(), RemoteRunError> {
    let started = Instant::now();
    let mut sup = run
        .stdin(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|source| RemoteRunError::Spawn {
            what: "start a run with remote agents".into(),
            source,
        })?;
    let stderr = collect(&mut sup);
    let text = || stderr.lock().unwrap_or_else(|p| p.into_inner()).clone();
    let mut children: Vec<Child> = Vec::new();
    let result = (|| {
        // The lines come together, right after the bridge started.
        let lines = loop {
            let lines = agent_lines(&text());
            if lines.len() >= agents as usize {
                break lines;
            }
            let why = if let Some(status) = sup.try_wait().ok().flatten() {
                Some(format!("it ended: {status}"))
            } else if started.elapsed() > deadline {
                Some("timed out".into())
            } else {
                None
            };
            if let Some(why) = why {
                return Err(RemoteRunError::NoLines {
                    agents,
                    found: lines.len(),
                    why,
                    stderr: text(),
                });
            }
            std::thread::sleep(Duration::from_millis(20));
        };
        for args in &lines {
            let c = Command::new(program)
                .args(args)
                .stdin(Stdio::null())
                .stdout(Stdio::null())
                .spawn()
                .map_err(|source| RemoteRunError::Spawn {
                    what: "start a remote agent".into(),
                    source,
                })?;
            children.push(c);
        }
        let status = wait_until(&mut sup, started + deadline);
        match status {
            Some(s) if s.success() => Ok(()),
            other => Err(RemoteRunError::Failed {
                agents,
                status: other.map_or("killed after the deadline".into(), |s| s.to_string()),
                stderr: text(),
            }),
        }
    })();
    if result.is_err() {
        let _ = sup.kill();
        let _ = sup.wait();
    }
    // The agents leave on the world's shutdown flag; a few seconds for the last ones
    // (none after a failure).
    let grace = Instant::now() + Duration::from_secs(if result.is_ok() { 10 } else { 0 });
    for c in &mut children {
        if wait_until(c, grace).is_none() {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
    result
}

/// The child's exit status if it ends before `at`; `None` (still running) otherwise.
fn wait_until(c: &mut Child, at: Instant) -> Option<ExitStatus> {
    loop {
        match c.try_wait() {
            Ok(Some(s)) => return Some(s),
            Ok(None) if Instant::now() < at => std::thread::sleep(Duration::from_millis(20)),
            _ => return None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_agent_lines_are_found_among_the_others() {
        let err = "swarm: agent(s) 0,1 run on other machines; start each there (with a copy of the token file), within 30 s:\n  \
                   swarm agent --connect tcp/127.0.0.1:7447 --run sw1 --id 0 --token-file /r/remote.token\n  \
                   swarm agent --connect tcp/127.0.0.1:7447 --run sw1 --id 1 --token-file /r/remote.token\n\
                   swarm agent 3: something else\n";
        let lines = agent_lines(err);
        assert_eq!(lines.len(), 2);
        assert_eq!(
            lines[1],
            [
                "agent",
                "--connect",
                "tcp/127.0.0.1:7447",
                "--run",
                "sw1",
                "--id",
                "1",
                "--token-file",
                "/r/remote.token"
            ]
        );
    }
}
