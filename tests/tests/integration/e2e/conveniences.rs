//! End-to-end tests of the conveniences of the `swarm` command: the progress line on a
//! terminal (in tmux) and its absence elsewhere, did-you-mean for keys and values, the
//! warning for a steady state after the end, shell completions and manual pages, and the
//! log level of every process (`-v`, `SWARM_LOG`).

use super::view::Tmux;
use swarm_e2e::run::{scratch, swarm_bin, swarm_cmd};
use swarm_e2e::serial::serial;

/// `swarm args` in `cwd` (the tests' namespace), its output captured.
fn output(cwd: &std::path::Path, args: &[&str]) -> std::process::Output {
    swarm_cmd(cwd, args).output().unwrap()
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// On a terminal `swarm run` shows simulated time, speed-up and ETA while it runs, and
/// clears the line before the summary; piped, or with -q, it says nothing of it.
#[test]
fn the_progress_line_is_shown_on_a_terminal_only() {
    let _g = serial();
    let tmp = scratch();
    // Long enough to be seen (a few seconds in-process at N = 200), short for a test.
    let cmd = format!(
        "cd {} && {} run --in-process --agents 200 --set init.size=100 --set flocking.arena_size=450 --duration 300 --set record.interval=0 --out p",
        tmp.path().display(),
        swarm_bin().display()
    );
    let t = Tmux::start("progress", 150, 20, &cmd);
    let screen = t.wait_for("the progress line", |s| {
        s.contains("x real time") && s.contains("ETA") && s.contains("/ 300.0 s")
    });
    assert!(screen.contains("t = "), "{screen}");
    let screen = t.wait_for("the end of the run", |s| s.contains("EXIT="));
    assert!(
        screen.contains("EXIT=0") && screen.contains("completed in-process run"),
        "{screen}"
    );
    assert!(
        !screen.contains("ETA"),
        "the line is cleared at the end:\n{screen}"
    );

    // Not a terminal: stdout is the summary alone, stderr is empty.
    let out = output(
        tmp.path(),
        &[
            "run",
            "--in-process",
            "--agents",
            "5",
            "--duration",
            "20",
            "--set",
            "record.steady_after=0",
            "--out",
            "q",
        ],
    );
    assert!(out.status.success());
    assert!(
        !text(&out.stdout).contains("ETA") && text(&out.stderr).is_empty(),
        "{}",
        text(&out.stderr)
    );
}

/// A misspelt key or value is answered with the likely one, in the file and in --set.
#[test]
fn misspellings_get_a_suggestion_and_exit_2() {
    let tmp = scratch();
    let out = output(tmp.path(), &["run", "--set", "flocking.frcition=3"]);
    assert_eq!(out.status.code(), Some(2));
    let e = text(&out.stderr);
    assert!(
        e.contains("unknown key `flocking.frcition`; did you mean `flocking.friction`?"),
        "{e}"
    );
    std::fs::write(tmp.path().join("c.toml"), "[clock]\nmode = \"realtme\"\n").unwrap();
    let out = output(tmp.path(), &["run", "c.toml"]);
    assert_eq!(out.status.code(), Some(2));
    let e = text(&out.stderr);
    assert!(
        e.contains("did you mean \"realtime\"?") && e.contains("lockstep, realtime, free"),
        "{e}"
    );
    assert!(!tmp.path().join("runs").exists(), "nothing written");
}

/// A run whose steady state starts after its end is warned of before it runs, and its
/// summary says why the means are empty instead of a bare `-`.
#[test]
fn a_steady_state_after_the_end_is_explained() {
    let tmp = scratch();
    let out = output(
        tmp.path(),
        &[
            "run",
            "--in-process",
            "--agents",
            "3",
            "--duration",
            "30",
            "--out",
            "w",
        ],
    );
    assert!(out.status.success());
    let (o, e) = (text(&out.stdout), text(&out.stderr));
    assert!(e.contains("warning: record.steady_after = 60 s is not before the end of the run (duration = 30 s)"), "{e}");
    assert!(
        o.contains("psi_scal -") && o.contains("(no means: record.steady_after = 60 s"),
        "{o}"
    );
    // -q: nothing but errors.
    let out = output(
        tmp.path(),
        &[
            "run",
            "-q",
            "--in-process",
            "--agents",
            "3",
            "--duration",
            "30",
            "--out",
            "wq",
        ],
    );
    assert!(out.status.success() && out.stderr.is_empty() && out.stdout.is_empty());
}

/// Completions for the usual shells and manual pages come from the clap definitions.
#[test]
fn completions_and_manual_pages_describe_the_command_line() {
    let tmp = scratch();
    for (shell, marker) in [
        ("bash", "complete -F _swarm"),
        ("zsh", "#compdef swarm"),
        ("fish", "complete -c swarm"),
    ] {
        let out = output(tmp.path(), &["completions", shell]);
        assert!(out.status.success(), "{shell}");
        let s = text(&out.stdout);
        assert!(s.contains(marker), "{shell}: no `{marker}`");
        for word in ["sweep", "--shard", "--agent-cmd"] {
            assert!(s.contains(word), "{shell} completions lack {word}");
        }
    }
    let out = output(tmp.path(), &["completions", "tcsh"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("bash"),
        "the valid shells are named"
    );

    let out = output(tmp.path(), &["man"]);
    let page = text(&out.stdout);
    assert!(
        out.status.success() && page.contains(".TH swarm 1") && page.contains("sweep"),
        "{page}"
    );
    let out = output(tmp.path(), &["man", "--out", "man"]);
    assert!(out.status.success());
    let run = std::fs::read_to_string(tmp.path().join("man/swarm-run.1")).unwrap();
    assert!(
        run.contains(".TH swarm-run 1") && run.contains("agent\\-cmd"),
        "{run}"
    );
    let sweep = std::fs::read_to_string(tmp.path().join("man/swarm-sweep.1")).unwrap();
    assert!(sweep.contains("shard"));
    assert!(
        !tmp.path().join("man/swarm-world.1").exists(),
        "internal roles have no page"
    );
}

/// `-v` and `SWARM_LOG` make every process of a run say more on stderr; a bad level is
/// bad input.
#[test]
fn the_log_level_reaches_every_process() {
    let _g = serial();
    let tmp = scratch();
    let out = output(
        tmp.path(),
        &[
            "-v",
            "run",
            "-q",
            "--agents",
            "2",
            "--duration",
            "2",
            "--out",
            "v",
        ],
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    let e = text(&out.stderr);
    assert!(
        e.contains("] info: created the services of 2 agents"),
        "{e}"
    );
    assert!(
        e.contains("swarm[world ") && e.contains("every agent said hello"),
        "{e}"
    );
    assert!(!e.contains("debug:"), "-v is info only:\n{e}");

    let out = swarm_cmd(
        tmp.path(),
        &[
            "run",
            "-q",
            "--agents",
            "2",
            "--duration",
            "2",
            "--out",
            "d",
        ],
    )
    .env("SWARM_LOG", "debug")
    .output()
    .unwrap();
    assert!(out.status.success());
    let e = text(&out.stderr);
    assert!(
        e.contains("swarm[supervisor ") && e.contains("debug: t=0.000"),
        "{e}"
    );
    assert!(
        e.contains("swarm[agent 1 ") && e.contains("said hello"),
        "{e}"
    );

    // Unset: nothing at all.
    let out = swarm_cmd(
        tmp.path(),
        &[
            "run",
            "-q",
            "--agents",
            "2",
            "--duration",
            "2",
            "--out",
            "n",
        ],
    )
    .env_remove("SWARM_LOG")
    .output()
    .unwrap();
    assert!(
        out.status.success() && out.stderr.is_empty(),
        "{}",
        text(&out.stderr)
    );

    let out = swarm_cmd(tmp.path(), &["run", "--agents", "2", "--out", "b"])
        .env("SWARM_LOG", "loud")
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let e = text(&out.stderr);
    assert!(
        e.contains("SWARM_LOG=\"loud\"") && e.contains("error, warn, info, debug, trace"),
        "{e}"
    );
    assert!(!tmp.path().join("b").exists());
}
