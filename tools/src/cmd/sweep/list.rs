//! `swarm sweep --list`: instead of running the pending runs, one self-contained
//! `swarm run` command line per run on standard output — absolute paths, the run's own
//! resolved `config.toml` (written into its run directory now), the engine the sweep
//! would use — for a GNU parallel or SLURM command file. Each line's run directory is
//! exactly the one the sweep would have written, so the same sweep command without
//! `--list` afterwards finds them completed and writes the tables.
//! Not for: running them (the lines are for other tools; see `execute` for ours).

use super::args::SweepArgs;
use super::execute::{completed_before, mine, pending};
use super::plan::Plan;
use crate::error::Result;
use anyhow::Context;
use std::io::Write;
use std::path::{Path, PathBuf};

/// `word` quoted for a POSIX shell: as it is when it needs no quoting, else in single
/// quotes (a `'` inside becomes `'\''`).
pub(super) fn shell_word(word: &str) -> String {
    let plain = !word.is_empty()
        && word
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "_./=:,+-@%".contains(c));
    if plain {
        word.to_string()
    } else {
        format!("'{}'", word.replace('\'', r"'\''"))
    }
}

/// The command line that runs one run of the sweep into `dir`.
fn command_line(exe: &Path, dir: &Path, args: &SweepArgs) -> String {
    let mut words: Vec<String> = vec![
        exe.display().to_string(),
        "run".into(),
        dir.join(swarm_rundir::files::CONFIG).display().to_string(),
        "--out".into(),
        dir.display().to_string(),
        "-q".into(),
    ];
    if args.processes {
        for c in &args.agent_cmd {
            words.push("--agent-cmd".into());
            words.push(c.clone());
        }
    } else {
        words.push("--in-process".into());
    }
    words
        .iter()
        .map(|w| shell_word(w))
        .collect::<Vec<_>>()
        .join(" ")
}

/// Writes each pending run's directory with its `config.toml` (an unfinished earlier
/// attempt's files removed) and prints its command line.
pub(super) fn list(plan: &Plan, args: &SweepArgs) -> Result<()> {
    let exe = std::env::current_exe().context("cannot find my own executable")?;
    let root = std::fs::canonicalize(&plan.dir)
        .with_context(|| format!("cannot resolve {}", plan.dir.display()))?;
    let outcomes = completed_before(plan);
    let mut out = std::io::stdout().lock();
    for i in pending(&outcomes, &mine(plan, args)) {
        let run = &plan.runs[i];
        let rel = run.dir.strip_prefix(&plan.dir).unwrap_or(&run.dir);
        let dir: PathBuf = root.join(rel);
        if dir.exists() {
            std::fs::remove_dir_all(&dir).with_context(|| {
                format!(
                    "cannot remove the unfinished run directory {}",
                    dir.display()
                )
            })?;
        }
        swarm_launch::create_run_dir(Some(&dir), &run.cfg)?;
        if writeln!(out, "{}", command_line(&exe, &dir, args)).is_err() {
            // The reader went away (e.g. `| head`): nothing more to say.
            return Ok(());
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::shell_word;

    #[test]
    fn words_are_quoted_only_when_a_shell_would_split_or_expand_them() {
        assert_eq!(
            shell_word("/runs/a/seed=3/config.toml"),
            "/runs/a/seed=3/config.toml"
        );
        assert_eq!(
            shell_word("flocking.friction=10,agents=20"),
            "flocking.friction=10,agents=20"
        );
        assert_eq!(shell_word("two words"), "'two words'");
        assert_eq!(shell_word("a$b"), "'a$b'");
        assert_eq!(shell_word("it's"), r"'it'\''s'");
        assert_eq!(shell_word(""), "''");
        assert_eq!(shell_word("[1,0,0]"), "'[1,0,0]'");
    }
}
