//! `swarm completions SHELL` and `swarm man`: the shell completions and the manual
//! pages, both generated from the clap definitions of the command line, so they never
//! drift from it.
//! Not for: the command line itself (see `main.rs` and each command's arguments).

use crate::error::{Result, SwarmError};
use anyhow::anyhow;
use clap::Command;
use std::path::Path;

pub use clap_complete::Shell;

/// `swarm man --out DIR`.
#[derive(Debug, clap::Args)]
pub struct ManArgs {
    /// Write one page per command into DIR (`swarm.1`, `swarm-run.1`, …) instead of
    /// printing the page of `swarm` itself.
    #[arg(long, value_name = "DIR")]
    pub out: Option<std::path::PathBuf>,
}

/// Prints the completion script of `shell` for the command `cmd`.
pub fn completions(shell: Shell, mut cmd: Command) -> Result<()> {
    let name = cmd.get_name().to_string();
    clap_complete::generate(shell, &mut cmd, name, &mut std::io::stdout());
    Ok(())
}

/// Prints the manual page of `cmd`, or writes a page per (visible) subcommand too.
pub fn man(args: &ManArgs, cmd: Command) -> Result<()> {
    match &args.out {
        None => render(&cmd, &mut std::io::stdout())
            .map_err(|e| SwarmError::Failed(anyhow!("cannot write the manual page: {e}"))),
        Some(dir) => write_pages(&cmd, dir),
    }
}

fn render(cmd: &Command, out: &mut dyn std::io::Write) -> std::io::Result<()> {
    clap_mangen::Man::new(cmd.clone()).render(out)
}

/// `dir/swarm.1` and `dir/swarm-<sub>.1` for every visible subcommand.
fn write_pages(cmd: &Command, dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir)
        .map_err(|e| SwarmError::bad(format!("cannot create {}: {e}", dir.display())))?;
    let mut cmd = cmd.clone();
    cmd.build();
    let name = cmd.get_name().to_string();
    let write = |file: String, c: &Command| -> Result<()> {
        let path = dir.join(file);
        let mut buf = Vec::new();
        render(c, &mut buf)
            .and_then(|_| std::fs::write(&path, buf))
            .map_err(|e| SwarmError::Failed(anyhow!("cannot write {}: {e}", path.display())))
    };
    write(format!("{name}.1"), &cmd)?;
    for sub in cmd.get_subcommands().filter(|s| !s.is_hide_set()) {
        let full = format!("{name}-{}", sub.get_name());
        write(format!("{full}.1"), &sub.clone().display_name(full.clone()))?;
    }
    Ok(())
}
