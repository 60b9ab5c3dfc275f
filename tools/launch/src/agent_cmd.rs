//! External agent programs (`--agent-cmd 'CMD'`, `--agent-cmd 'IDS=CMD'`): which robot's
//! on-board computer is which program, and how such a program is started. The program
//! is a shell command line; the supervisor appends the four arguments of our own agent
//! (`--run-dir DIR --run-id ID --id N --world-pid PID`) and sets the same values in the
//! environment (`SWARM_RUN_DIR`, `SWARM_RUN_ID`, `SWARM_AGENT_ID`, `SWARM_WORLD_PID`,
//! `SWARM_CONFIG`, `SWARM_PROTOCOL_VERSION`); docs/AGENT_PROTOCOL.md §2 is the contract.
//! Not for: supervising the program once it runs (see `supervisor`: it is watched,
//! restarted and stopped exactly like our agents).

pub use crate::error::{AgentCmdError, Problem};
use std::collections::BTreeMap;
use std::os::unix::process::CommandExt;
use std::path::Path;
use std::process::Command;
use swarm_ipc::AgentArgs;

/// The shell an agent command line runs in.
const SHELL: &str = "/bin/sh";

/// Characters after which a command line is more than one simple command (it then runs
/// under the shell as written; a simple one is `exec`ed, so the agent's pid is the
/// program's own).
const SHELL_SYNTAX: &[char] = &[
    ';', '&', '|', '(', ')', '<', '>', '`', '$', '\n', '{', '}', '*', '?', '[', '#', '~',
];

/// The external programs of a run, by agent id; the ids without one run our agent.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct AgentCmds {
    /// The command line of every agent id that has one.
    by_id: BTreeMap<u32, String>,
}

impl AgentCmds {
    /// Parses the `--agent-cmd` arguments of a run of `agents` robots. Each is `CMD` (every
    /// agent not named by another) or `IDS=CMD` with IDS a list of ids and ranges
    /// (`3`, `0-2`, `0,4,7-9`). No id may be named twice, every id must be below `agents`,
    /// and the program a simple command starts must exist.
    pub fn parse(specs: &[String], agents: u32) -> Result<AgentCmds, AgentCmdError> {
        let mut by_id = BTreeMap::new();
        let mut default: Option<&str> = None;
        for spec in specs {
            let (ids, cmd) = split_spec(spec);
            let cmd = cmd.trim();
            let bad = |problem| AgentCmdError {
                spec: spec.clone(),
                problem,
            };
            if cmd.is_empty() {
                return Err(bad(Problem::Empty));
            }
            check_program(cmd).map_err(bad)?;
            match ids {
                None => {
                    if default.is_some() {
                        return Err(bad(Problem::SecondDefault));
                    }
                    default = Some(cmd);
                }
                Some(ids) => {
                    for id in parse_ids(ids, agents).map_err(bad)? {
                        if by_id.insert(id, cmd.to_string()).is_some() {
                            return Err(bad(Problem::NamedTwice(id)));
                        }
                    }
                }
            }
        }
        if let Some(cmd) = default {
            for id in 0..agents {
                by_id.entry(id).or_insert_with(|| cmd.to_string());
            }
        }
        Ok(AgentCmds { by_id })
    }

    /// The command line agent `id` runs, if it is an external program.
    pub fn for_agent(&self, id: u32) -> Option<&str> {
        self.by_id.get(&id).map(String::as_str)
    }

    /// No agent runs an external program.
    pub fn is_empty(&self) -> bool {
        self.by_id.is_empty()
    }
}

/// `IDS=CMD` → (Some(IDS), CMD) when what precedes the first `=` is an id list; else the
/// whole spec is the command (`FOO=1 prog` sets a variable: its left side is no id list).
fn split_spec(spec: &str) -> (Option<&str>, &str) {
    match spec.split_once('=') {
        Some((ids, cmd))
            if !ids.trim().is_empty()
                && ids
                    .trim()
                    .chars()
                    .all(|c| c.is_ascii_digit() || c == ',' || c == '-' || c == ' ') =>
        {
            (Some(ids.trim()), cmd)
        }
        _ => (None, spec),
    }
}

/// `0,4,7-9` → [0, 4, 7, 8, 9], each below `agents`.
pub(crate) fn parse_ids(list: &str, agents: u32) -> Result<Vec<u32>, Problem> {
    let id = |s: &str| {
        s.trim().parse::<u32>().map_err(|_| Problem::NotAnId {
            text: s.to_string(),
            agents,
        })
    };
    let mut out = Vec::new();
    for part in list.split(',') {
        let (lo, hi) = match part.split_once('-') {
            Some((a, b)) => (id(a)?, id(b)?),
            None => {
                let i = id(part)?;
                (i, i)
            }
        };
        if lo > hi {
            return Err(Problem::EmptyRange { lo, hi, agents });
        }
        if hi >= agents {
            return Err(Problem::NoSuchAgent { id: hi, agents });
        }
        out.extend(lo..=hi);
    }
    Ok(out)
}

/// A simple command whose program cannot be found is bad input, found before the run.
/// The program is the first word after the leading `NAME=value` words (which become its
/// environment). Command lines with shell syntax, quoted program names or shell builtins
/// are left to the shell (their failure shows as the agent's exit).
fn check_program(cmd: &str) -> Result<(), Problem> {
    if !is_simple(cmd) {
        return Ok(());
    }
    let (assignments, rest) = split_assignments(cmd);
    let Some(prog) = rest.split_whitespace().next() else {
        return Err(Problem::OnlyAssignments(assignments.to_string()));
    };
    // Quoted or escaped words (a path with spaces) and builtins: the shell's to resolve.
    if prog.contains(['\'', '"', '\\'])
        || matches!(prog, "exec" | "env" | "nice" | "cd" | "." | "command")
    {
        return Ok(());
    }
    let found = if prog.contains('/') {
        is_executable(Path::new(prog))
    } else {
        std::env::var_os("PATH")
            .is_some_and(|p| std::env::split_paths(&p).any(|d| is_executable(&d.join(prog))))
    };
    if found {
        Ok(())
    } else if prog.contains('/') {
        Err(Problem::NotExecutable(prog.to_string()))
    } else {
        Err(Problem::NotInPath(prog.to_string()))
    }
}

/// `FOO=1 BAR='a b' prog x` → (`FOO=1 BAR='a b'`, `prog x`): the leading words of a
/// simple command that are variable assignments (`NAME=value`, NAME a shell name), and
/// the rest. Words are split as the shell splits them: blanks inside quotes or after a
/// backslash do not end a word.
fn split_assignments(cmd: &str) -> (&str, &str) {
    let cmd = cmd.trim_start();
    let mut end = 0; // end of the last assignment word
    let mut rest = cmd;
    loop {
        let word_len = shell_word_len(rest);
        if word_len == 0 || !is_assignment(&rest[..word_len]) {
            break;
        }
        end = cmd.len() - rest.len() + word_len;
        rest = rest[word_len..].trim_start();
    }
    (&cmd[..end], cmd[end..].trim_start())
}

/// The length in bytes of the shell word `s` starts with (`s` starts with no blank).
fn shell_word_len(s: &str) -> usize {
    let mut quote: Option<char> = None;
    let mut escaped = false;
    for (i, c) in s.char_indices() {
        if escaped {
            escaped = false;
        } else if let Some(q) = quote {
            if c == q {
                quote = None;
            } else if c == '\\' && q == '"' {
                escaped = true;
            }
        } else if c == '\\' {
            escaped = true;
        } else if c == '\'' || c == '"' {
            quote = Some(c);
        } else if c.is_whitespace() {
            return i;
        }
    }
    s.len()
}

/// `NAME=value` with NAME a shell variable name (a letter or `_`, then letters, digits
/// and `_`).
fn is_assignment(word: &str) -> bool {
    let Some((name, _)) = word.split_once('=') else {
        return false;
    };
    let mut chars = name.chars();
    chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

fn is_executable(p: &Path) -> bool {
    use std::os::unix::fs::PermissionsExt;
    std::fs::metadata(p).is_ok_and(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
}

fn is_simple(cmd: &str) -> bool {
    !cmd.contains(SHELL_SYNTAX)
}

/// The process of an external agent: `/bin/sh -c '[exec ]CMD "$@"' sh ARGS...` with
/// ARGS our agent's arguments (`args.to_argv()`: `--run-dir DIR --run-id ID --id N
/// --world-pid PID`) and their values in the environment too. A simple command is
/// `exec`ed (unless it says `exec` itself; its leading `NAME=value` words go before the
/// `exec`, so they are the program's environment), so the pid the supervisor watches and
/// signals is the program's.
pub fn external(cmd: &str, args: &AgentArgs) -> Command {
    let script = if is_simple(cmd) {
        let (assignments, rest) = split_assignments(cmd);
        match (assignments, rest.split_whitespace().next()) {
            (_, Some("exec")) => format!("{cmd} \"$@\""),
            ("", _) => format!("exec {cmd} \"$@\""),
            // `exec FOO=1 prog` would run a program named `FOO=1`; `FOO=1 exec prog`
            // execs prog with FOO=1 in its environment.
            (assignments, _) => format!("{assignments} exec {rest} \"$@\""),
        }
    } else {
        format!("{cmd} \"$@\"")
    };
    let mut c = Command::new(SHELL);
    c.arg("-c").arg(script).arg("sh").args(args.to_argv());
    c.env(
        "SWARM_CONFIG",
        args.run_dir.join(swarm_rundir::files::CONFIG),
    )
    .env("SWARM_RUN_DIR", &args.run_dir)
    .env("SWARM_RUN_ID", &args.run_id.0)
    .env("SWARM_AGENT_ID", args.id.to_string())
    .env("SWARM_WORLD_PID", args.world_pid.to_string());
    c.env(
        "SWARM_PROTOCOL_VERSION",
        swarm_model::protocol::PROTOCOL_VERSION.to_string(),
    );
    crate::role::isolate(&mut c);
    // SAFETY: prctl(PR_SET_PDEATHSIG) is an async-signal-safe syscall (no allocation); it
    // survives the exec, so the program gets SIGTERM if the supervisor dies without
    // stopping it.
    unsafe {
        c.pre_exec(|| {
            swarm_ipc::sys::term_with_parent();
            Ok(())
        });
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(specs: &[&str], n: u32) -> Result<AgentCmds, AgentCmdError> {
        AgentCmds::parse(&specs.iter().map(|s| s.to_string()).collect::<Vec<_>>(), n)
    }

    #[test]
    fn one_command_for_every_agent() {
        let c = parse(&["true --flag"], 3).unwrap();
        assert_eq!(c.by_id.keys().copied().collect::<Vec<_>>(), vec![0, 1, 2]);
        assert_eq!(c.for_agent(2), Some("true --flag"));
        assert_eq!(c.for_agent(3), None);
    }

    #[test]
    fn subsets_mix_with_our_agents_and_a_default() {
        let c = parse(&["0-2=true a", "5,7=false"], 10).unwrap();
        assert_eq!(
            c.by_id.keys().copied().collect::<Vec<_>>(),
            vec![0, 1, 2, 5, 7]
        );
        assert_eq!(c.for_agent(1), Some("true a"));
        assert_eq!(c.for_agent(7), Some("false"));
        assert_eq!(c.for_agent(3), None);
        let c = parse(&["1=false", "true"], 3).unwrap();
        assert_eq!(c.for_agent(0), Some("true"));
        assert_eq!(c.for_agent(1), Some("false"));
    }

    #[test]
    fn a_variable_assignment_is_a_command_not_an_id_list() {
        let c = parse(&["FOO=1 true"], 2).unwrap();
        assert_eq!(c.for_agent(0), Some("FOO=1 true"));
    }

    #[test]
    fn leading_assignments_are_the_programs_environment_and_it_must_exist() {
        assert_eq!(split_assignments("FOO=1 prog x"), ("FOO=1", "prog x"));
        assert_eq!(
            split_assignments("  A_1='x y'  B=\"p q\" C=a\\ b prog"),
            ("A_1='x y'  B=\"p q\" C=a\\ b", "prog")
        );
        assert_eq!(split_assignments("prog A=1"), ("", "prog A=1"));
        assert_eq!(split_assignments("1A=1 prog"), ("", "1A=1 prog"));
        // The program after the assignments is checked like any other.
        let e = parse(&["FOO=1 no-such-program-here"], 2)
            .unwrap_err()
            .to_string();
        assert!(e.contains("no-such-program-here is not in PATH"), "{e}");
        let e = parse(&["1=FOO=1 BAR=2"], 2).unwrap_err().to_string();
        assert!(e.contains("only sets variables"), "{e}");
        // It runs with the variables set and our four arguments, and is exec'd: its
        // `$$` is the pid of the process the supervisor started.
        let dir = std::env::temp_dir().join(format!("swarm-agent-cmd-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let prog = dir.join("show");
        std::fs::write(
            &prog,
            "#!/bin/sh\nprintf '%s|%s|%s|%s' \"$FOO\" \"$BAR\" \"$$\" \"$*\"\n",
        )
        .unwrap();
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&prog, std::fs::Permissions::from_mode(0o755)).unwrap();
        let line = format!("FOO='a b' BAR=2 {}", prog.display());
        let c = parse(&[line.as_str()], 1).unwrap();
        let child = external(c.for_agent(0).unwrap(), &agent_args())
            .stdout(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        let pid = child.id();
        let out = child.wait_with_output().unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
        assert_eq!(
            String::from_utf8_lossy(&out.stdout),
            format!("a b|2|{pid}|--run-dir /r --run-id sw1x2 --id 4 --world-pid 9")
        );
    }

    #[test]
    fn bad_specs_say_what_is_wrong() {
        let e = parse(&["0-12=true"], 10).unwrap_err().to_string();
        assert!(e.contains("no agent 12") && e.contains("0..10"), "{e}");
        let e = parse(&["3-1=true"], 10).unwrap_err().to_string();
        assert!(e.contains("range 3-1 is empty"), "{e}");
        let e = parse(&["0-2=true", "2=false"], 10).unwrap_err().to_string();
        assert!(e.contains("agent 2 already has a command"), "{e}");
        let e = parse(&["true", "false"], 10).unwrap_err().to_string();
        assert!(e.contains("second command for every agent"), "{e}");
        let e = parse(&["1="], 10).unwrap_err().to_string();
        assert!(e.contains("the command is empty"), "{e}");
        let e = parse(&["1,,2=true"], 10).unwrap_err().to_string();
        assert!(e.contains("is not an agent id"), "{e}");
        let e = parse(&["no-such-program-here x"], 2)
            .unwrap_err()
            .to_string();
        assert!(e.contains("no-such-program-here is not in PATH"), "{e}");
        let e = parse(&["./nope/agent.py"], 2).unwrap_err().to_string();
        assert!(e.contains("does not exist or is not executable"), "{e}");
    }

    #[test]
    fn shell_lines_are_left_to_the_shell() {
        assert!(parse(&["cd /tmp && no-such-program-here"], 2).is_ok());
        // A quoted path (one with spaces, say) is the shell's to resolve, and runs.
        let c = parse(&["0='/bin/echo' quoted"], 1).unwrap();
        let out = external(c.for_agent(0).unwrap(), &agent_args())
            .output()
            .unwrap();
        assert_eq!(
            String::from_utf8_lossy(&out.stdout),
            "quoted --run-dir /r --run-id sw1x2 --id 4 --world-pid 9\n"
        );
    }

    /// Our agent's four arguments, as the supervisor passes them.
    fn agent_args() -> AgentArgs {
        AgentArgs {
            run_dir: "/r".into(),
            run_id: swarm_ipc::RunId("sw1x2".into()),
            id: 4,
            world_pid: 9,
            hostile: false,
        }
    }

    #[test]
    fn the_program_gets_our_agents_arguments_and_environment() {
        let args = agent_args();
        let out = external("printf '%s|' \"$SWARM_AGENT_ID\" \"$SWARM_CONFIG\"", &args)
            .output()
            .unwrap();
        assert_eq!(
            String::from_utf8_lossy(&out.stdout),
            "4|/r/config.toml|--run-dir|/r|--run-id|sw1x2|--id|4|--world-pid|9|"
        );
        // A command that says `exec` itself is not `exec`ed twice (`exec exec` fails).
        let out = external("exec echo", &args).output().unwrap();
        assert_eq!(
            String::from_utf8_lossy(&out.stdout),
            "--run-dir /r --run-id sw1x2 --id 4 --world-pid 9\n"
        );
        let out = external("echo", &args).output().unwrap();
        assert_eq!(
            String::from_utf8_lossy(&out.stdout),
            "--run-dir /r --run-id sw1x2 --id 4 --world-pid 9\n"
        );
    }

    #[test]
    fn every_variable_it_sets_is_documented_in_the_protocol_page() {
        let page = include_str!("../../../docs/AGENT_PROTOCOL.md");
        let args = agent_args();
        let c = external("true", &args);
        let vars: Vec<String> = c
            .get_envs()
            .map(|(k, _)| k.to_string_lossy().into_owned())
            .collect();
        assert_eq!(vars.len(), 6, "{vars:?}");
        for v in vars {
            assert!(
                page.contains(&format!("`{v}`")),
                "{v} is not in docs/AGENT_PROTOCOL.md"
            );
        }
        assert!(page.contains(
            "/bin/sh -c 'exec CMD \"$@\"' sh --run-dir DIR --run-id ID --id N --world-pid PID"
        ));
        let listed: Vec<String> = SHELL_SYNTAX
            .iter()
            .filter(|c| **c != '\n')
            .map(|c| c.to_string())
            .collect();
        let listed = format!("``{}`` or a newline", listed.join(" "));
        assert!(page.contains(&listed), "{listed} is not on the page");
    }
}
