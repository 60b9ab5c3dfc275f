//! End-to-end tests of `swarm view`: the real executable in a tmux pseudo-terminal,
//! against real runs (world and agent processes) and recorded run directories.
//! Each test reads the screen as tmux shows it.

use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::Duration;
use swarm_e2e::process::{agent_pid, leftovers_of, pids_with, signal, SIGINT, SIGKILL, SIGTERM};
use swarm_e2e::run::{poll, read, scratch, swarm_bin, swarm_cmd, wait_until_joined, NAMESPACE};
use swarm_e2e::serial::serial;

/// The hang guard of every wait of these tests: it only catches a hang, and is never a
/// bound on how fast the machine is.
const GUARD: Duration = Duration::from_secs(60);

/// A tmux server of its own (its own socket), with one session running `command`;
/// the server is killed when this is dropped. (The free-mode tests drive one too.)
pub(super) struct Tmux {
    socket: String,
}

impl Tmux {
    /// Starts `sh -c command` in a `cols` x `rows` terminal. After the command ends the
    /// shell prints `EXIT=<code>` and the terminal's modes, then waits.
    pub(super) fn start(name: &str, cols: u16, rows: u16, command: &str) -> Tmux {
        let socket = format!("swarm-view-test-{}-{name}", std::process::id());
        let t = Tmux { socket };
        let script = format!(
            "{command}; echo EXIT=$?; stty -a | tr ' ;' '\\n\\n' | grep -E '^-?(icanon|echo)$' | tr '\\n' ' '; echo; sleep 600"
        );
        let ok = t
            .tmux(&[
                "new-session",
                "-d",
                "-x",
                &cols.to_string(),
                "-y",
                &rows.to_string(),
                "-s",
                "v",
                "-e",
                &format!("SWARM_NAMESPACE={NAMESPACE}"),
                "sh",
                "-c",
                &script,
            ])
            .status
            .success();
        assert!(ok, "cannot start tmux (is it installed?)");
        t
    }

    fn tmux(&self, args: &[&str]) -> std::process::Output {
        Command::new("tmux")
            .arg("-L")
            .arg(&self.socket)
            .args(args)
            .stdin(Stdio::null())
            .output()
            .expect("tmux is needed for the view tests (apt-get install tmux)")
    }

    fn screen(&self) -> String {
        String::from_utf8_lossy(&self.tmux(&["capture-pane", "-p", "-t", "v"]).stdout).into_owned()
    }

    pub(super) fn keys(&self, keys: &[&str]) {
        let mut a = vec!["send-keys", "-t", "v"];
        a.extend_from_slice(keys);
        assert!(self.tmux(&a).status.success());
    }

    fn query(&self, format: &str) -> String {
        let out = self.tmux(&["display-message", "-p", "-t", "v", format]);
        String::from_utf8_lossy(&out.stdout).trim().to_string()
    }

    fn resize(&self, cols: u16, rows: u16) {
        let (c, r) = (cols.to_string(), rows.to_string());
        assert!(self
            .tmux(&["resize-window", "-t", "v", "-x", &c, "-y", &r])
            .status
            .success());
    }

    /// Waits (hang guard [`GUARD`]) until the screen satisfies `ok`; returns it, or
    /// panics with the last screen.
    pub(super) fn wait_for(&self, what: &str, ok: impl Fn(&str) -> bool) -> String {
        poll(
            GUARD,
            || format!("screen never showed {what}:\n{}", self.screen()),
            || Some(self.screen()).filter(|s| ok(s)),
        )
    }

    /// Waits for the viewer to exit; returns the screen after it.
    pub(super) fn wait_exit(&self) -> String {
        self.wait_for("the viewer's exit", |s| {
            s.contains("EXIT=") && (s.contains("icanon") || s.contains("echo"))
        })
    }
}

impl Drop for Tmux {
    fn drop(&mut self) {
        let _ = self.tmux(&["kill-server"]);
    }
}

/// The run id of the run supervised by `pid` (once its world created its services).
pub(super) fn run_id_of(pid: u32) -> String {
    let prefix = format!("{NAMESPACE}{pid}x");
    let name = poll(
        GUARD,
        || format!("run of {pid} has no shared memory"),
        || leftovers_of(pid).first().cloned(),
    );
    let name = name.trim_start_matches("/dev/shm/");
    assert!(name.starts_with(&prefix));
    name.split('_').next().unwrap().to_string()
}

/// The simulated time of the newest complete row of `dir/metrics.csv`: how far the run
/// has got, as its world recorded it.
fn recorded_t(dir: &Path) -> Option<f64> {
    let s = std::fs::read_to_string(dir.join("metrics.csv")).ok()?;
    let complete = &s[..s.rfind('\n')?];
    complete.lines().last()?.split(',').next()?.parse().ok()
}

/// Waits (hang guard) until the run in `dir` has recorded simulated time `t`.
fn wait_for_recorded_t(dir: &Path, t: f64) {
    poll(
        GUARD,
        || {
            format!(
                "the run got no further than {:?} s, not to {t} s",
                recorded_t(dir)
            )
        },
        || recorded_t(dir).filter(|&r| r >= t),
    );
}

pub(super) fn view_command(target: &str, extra: &str) -> String {
    format!("'{}' view {target} {extra}", swarm_bin().display())
}

/// A `swarm run` of a test, interrupted (Ctrl-C) if the test ends before it does.
struct Run(Child);

impl Drop for Run {
    fn drop(&mut self) {
        if let Ok(None) = self.0.try_wait() {
            signal(self.0.id(), SIGINT);
            let _ = self.0.wait();
        }
    }
}

fn start_run(cwd: &Path, args: &[&str]) -> Run {
    Run(swarm_cmd(cwd, args)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("spawn swarm run"))
}

/// Characters the view draws for flying agents.
const HEADINGS: [char; 9] = ['→', '↗', '↑', '↖', '←', '↙', '↓', '↘', '•'];

/// Agent glyphs in the map (left of the figures panel, below the title line).
fn agent_glyphs(screen: &str, map_cols: usize) -> usize {
    screen
        .lines()
        .skip(1)
        .map(|l| {
            l.chars()
                .take(map_cols)
                .filter(|c| HEADINGS.contains(c))
                .count()
        })
        .sum()
}

/// The simulated time the panel shows (`t 12.3 / <duration> s`), if it shows one.
fn shown_t(screen: &str, duration: u32) -> Option<f64> {
    let l = screen
        .lines()
        .find(|l| l.contains(&format!(" / {duration} s")))?;
    let i = l.find("t ")?;
    l[i + 2..].split_whitespace().next()?.parse().ok()
}

/// Pids of `swarm view` processes watching run `id`.
fn viewer_pids(id: &str) -> Vec<u32> {
    let bin = swarm_bin().display().to_string();
    pids_with(&["view", id])
        .into_iter()
        .filter(|p| {
            let raw = std::fs::read(format!("/proc/{p}/cmdline")).unwrap_or_default();
            let argv: Vec<&[u8]> = raw.split(|&b| b == 0).collect();
            argv.len() >= 3 && argv[0] == bin.as_bytes() && argv[1] == b"view"
        })
        .collect()
}

/// Every file and directory of a run in /dev/shm, recursively.
fn files_of_run(id: &str) -> Vec<String> {
    fn walk(p: &Path, out: &mut Vec<String>) {
        out.push(p.display().to_string());
        if p.is_dir() {
            if let Ok(d) = std::fs::read_dir(p) {
                for e in d.flatten() {
                    walk(&e.path(), out);
                }
            }
        }
    }
    let mut out = Vec::new();
    for e in std::fs::read_dir("/dev/shm").unwrap().flatten() {
        if e.file_name()
            .to_string_lossy()
            .starts_with(&format!("{id}_"))
        {
            walk(&e.path(), &mut out);
        }
    }
    out.sort();
    out
}

/// The run's files once the run has settled: the same list before and after the run
/// recorded one more simulated second (every agent answered several sense samples, so
/// every connection of the run exists).
fn settled_files_of_run(id: &str, dir: &Path) -> Vec<String> {
    poll(
        GUARD,
        || format!("the files of run {id} never settled"),
        || {
            let t = recorded_t(dir)?;
            let a = files_of_run(id);
            wait_for_recorded_t(dir, t + 1.0);
            (files_of_run(id) == a).then_some(a)
        },
    )
}

/// Waits (hang guard) until the run's files are exactly `expected` again.
fn wait_for_files_of_run(id: &str, expected: &[String]) {
    poll(
        GUARD,
        || {
            format!(
                "viewers left files behind:\nbefore {expected:#?}\nnow {:#?}",
                files_of_run(id)
            )
        },
        || (files_of_run(id) == expected).then_some(()),
    );
}

pub(super) fn assert_terminal_restored(screen: &str) {
    assert!(screen.contains("EXIT=0"), "viewer exit status:\n{screen}");
    assert!(
        screen.contains(" icanon") || screen.contains("icanon "),
        "canonical mode not restored:\n{screen}"
    );
    assert!(!screen.contains("-icanon"), "raw mode left on:\n{screen}");
    assert!(!screen.contains("-echo "), "echo left off:\n{screen}");
}

#[test]
fn view_shows_a_live_run_survives_resizing_and_quits_cleanly() {
    let _g = serial();
    let tmp = scratch();
    let mut run = start_run(
        tmp.path(),
        &[
            "run",
            "-q",
            "--mode",
            "realtime",
            "--set",
            "clock.speed=2",
            "--duration",
            "60",
            "--restart",
            "off",
            "--out",
            "r",
        ],
    );
    let pid = run.0.id();
    wait_until_joined(&tmp.path().join("r"));
    let id = run_id_of(pid);
    let tmux = Tmux::start("live", 80, 24, &view_command(&id, ""));
    let s = tmux.wait_for("a live frame with figures", |s| {
        s.contains("LIVE") && s.contains("ψ_scal") && s.contains("alive 10/10")
    });
    assert_eq!(
        tmux.query("#{alternate_on}"),
        "1",
        "the view uses the alternate screen"
    );
    for needle in [
        &format!("swarm view {id}") as &str,
        "flocking 2D",
        "ψ_vel",
        "min dist",
        "collisions",
        "speed-up x",
        "realtime",
        "restarts 0",
        "late ticks",
        " / 60 s",
        "q quit",
        "p pause",
        "┌",
        "┘",
    ] {
        assert!(s.contains(needle), "{needle:?} not on screen:\n{s}");
    }
    // The 10 agents (a few may share a cell) in the map left of the 26-column panel.
    let n = agent_glyphs(&s, 80 - 26);
    assert!((6..=10).contains(&n), "{n} agent glyphs:\n{s}");
    assert!(s.lines().count() <= 24 && s.lines().all(|l| l.chars().count() <= 80));
    // Time moves on screen.
    let t_of = |s: &str| shown_t(s, 60).unwrap();
    let t0 = t_of(&s);
    tmux.wait_for("time moving on", |s| {
        s.contains(" / 60 s") && t_of(s) > t0 + 0.5
    });
    // Pausing freezes the display, not the run.
    tmux.keys(&["p"]);
    let s = tmux.wait_for("the pause banner", |s| s.contains("DISPLAY PAUSED"));
    let frozen = t_of(&s);
    // The run goes on: its world records 3 simulated seconds beyond the frozen frame
    // (it published every one of them to the viewer), while the screen stays put.
    let ahead = frozen + 3.0;
    wait_for_recorded_t(&tmp.path().join("r"), ahead);
    let s = tmux.screen();
    assert!(s.contains("DISPLAY PAUSED"), "{s}");
    assert_eq!(t_of(&s), frozen, "paused display moved:\n{s}");
    // Unpaused, it shows the run where it is now, beyond where the pause held it.
    tmux.keys(&["p"]);
    tmux.wait_for("the display going on", |s| {
        !s.contains("DISPLAY PAUSED") && t_of(s) >= ahead
    });
    // A large terminal, then a small one again.
    tmux.resize(160, 48);
    let s = tmux.wait_for("the view redrawn at 160x48", |s| {
        s.lines()
            .next()
            .is_some_and(|l| l.trim_end().ends_with("LIVE") && l.chars().count() > 100)
            && s.lines().nth(47).is_some_and(|l| l.contains("q quit"))
    });
    assert!(agent_glyphs(&s, 160 - 26) >= 6, "{s}");
    tmux.resize(80, 24);
    tmux.wait_for("the view redrawn at 80x24", |s| {
        s.lines().nth(23).is_some_and(|l| l.contains("q quit"))
            && s.lines().all(|l| l.chars().count() <= 80)
    });
    // An agent that dies (no restart here) is marked, and counted.
    let victim = agent_pid(&tmp.path().join("r"), 3);
    signal(victim, SIGKILL);
    let s = tmux.wait_for("the dead agent marked", |s| {
        s.contains("alive 9/10") && s.contains("X down 1") && s.contains("(down 1)")
    });
    assert!(
        s.lines()
            .skip(1)
            .any(|l| l.chars().take(80 - 26).any(|c| c == 'X')),
        "no X in the map:\n{s}"
    );
    // Zoom, trails, follow and fit keys keep a drawable view.
    tmux.keys(&["+", "+", "t", "c", "0"]);
    tmux.wait_for("the view after keys", |s| s.contains("LIVE"));
    tmux.keys(&["q"]);
    let s = tmux.wait_exit();
    assert_terminal_restored(&s);
    assert_eq!(tmux.query("#{alternate_on}"), "0", "alternate screen left");
    assert!(
        run.0.try_wait().unwrap().is_none(),
        "the run goes on without its viewer"
    );
    signal(pid, SIGINT);
    assert_eq!(run.0.wait().unwrap().code(), Some(130));
    assert!(leftovers_of(pid).is_empty(), "{:?}", leftovers_of(pid));
}

#[test]
fn ten_viewers_come_and_go_without_a_trace_and_one_sees_the_run_die() {
    let _g = serial();
    let tmp = scratch();
    let mut run = start_run(
        tmp.path(),
        &[
            "run",
            "-q",
            "--mode",
            "realtime",
            "--set",
            "clock.speed=2",
            "--duration",
            "120",
            "--out",
            "r",
        ],
    );
    let pid = run.0.id();
    let dir = tmp.path().join("r");
    wait_until_joined(&dir);
    let id = run_id_of(pid);
    // The world's and agents' files, before any viewer.
    let before = settled_files_of_run(&id, &dir);
    assert!(!before.is_empty());
    for k in 0..10 {
        let tmux = Tmux::start(&format!("cycle{k}"), 80, 24, &view_command(&id, ""));
        tmux.wait_for("a live frame", |s| {
            s.contains("LIVE") && s.contains("ψ_scal")
        });
        if k == 7 {
            // The terminal goes away (SIGHUP): the viewer lets go all the same.
            let v = viewer_pids(&id);
            assert_eq!(v.len(), 1, "{v:?}");
            drop(tmux);
            poll(
                GUARD,
                || format!("the viewer {} outlived its terminal", v[0]),
                || (!pids_with(&["view", &id]).contains(&v[0])).then_some(()),
            );
            continue;
        }
        if k == 4 {
            // A viewer killed outright leaves its node behind; the next viewer removes it.
            let v = viewer_pids(&id);
            assert_eq!(v.len(), 1, "{v:?}");
            signal(v[0], SIGKILL);
            tmux.wait_for("the killed viewer's end", |s| s.contains("EXIT=137"));
            continue;
        }
        // The others quit with q, or Ctrl-C, or SIGTERM.
        match k % 3 {
            0 => tmux.keys(&["q"]),
            1 => tmux.keys(&["C-c"]),
            _ => signal(viewer_pids(&id)[0], SIGTERM),
        }
        assert_terminal_restored(&tmux.wait_exit());
    }
    // What the viewers' nodes and connections made is gone again (the world drops a
    // connection when it next publishes).
    wait_for_files_of_run(&id, &before);
    // One more watches the world die.
    let tmux = Tmux::start("death", 80, 24, &view_command(&id, ""));
    tmux.wait_for("a live frame", |s| s.contains("LIVE"));
    let dir_s = dir.display().to_string();
    let world = pids_with(&[" world --run-dir", &dir_s]);
    assert_eq!(world.len(), 1);
    signal(world[0], SIGKILL);
    let s = tmux.wait_for("the run's death", |s| s.contains("RUN DIED"));
    assert!(s.contains("world process"), "{s}");
    assert_eq!(run.0.wait().unwrap().code(), Some(1));
    tmux.keys(&["q"]);
    let s = tmux.wait_exit();
    assert_terminal_restored(&s);
    assert!(s.contains("died"), "the viewer says so on exit too:\n{s}");
    assert!(leftovers_of(pid).is_empty(), "{:?}", leftovers_of(pid));
}

#[test]
fn eight_viewers_watch_one_run_at_once_a_ninth_is_told_why_not_and_all_leave_no_trace() {
    let _g = serial();
    let tmp = scratch();
    // Three agents, 100 simulated seconds at speed 4: 25 s of wall time at the least,
    // room for nine viewers to come and go while it runs.
    let mut run = start_run(
        tmp.path(),
        &[
            "run",
            "-q",
            "--mode",
            "realtime",
            "--agents",
            "3",
            "--set",
            "clock.speed=4",
            "--duration",
            "100",
            "--out",
            "r",
        ],
    );
    let pid = run.0.id();
    let dir = tmp.path().join("r");
    wait_until_joined(&dir);
    let id = run_id_of(pid);
    let before = settled_files_of_run(&id, &dir);
    let t_of = |s: &str| shown_t(s, 100);
    // Each of the eight, the others attached, shows frames whose time moves on.
    let all_live = |viewers: &[Tmux]| {
        for (k, v) in viewers.iter().enumerate() {
            let s = v.wait_for(&format!("viewer {k}'s live frame"), |s| {
                s.contains("LIVE") && s.contains("alive 3/3") && t_of(s).is_some()
            });
            let t0 = t_of(&s).unwrap();
            v.wait_for(&format!("viewer {k}'s time moving on"), |s| {
                t_of(s).is_some_and(|t| t > t0)
            });
        }
    };
    let viewers: Vec<Tmux> = (0..8)
        .map(|k| Tmux::start(&format!("eight{k}"), 80, 24, &view_command(&id, "")))
        .collect();
    all_live(&viewers);
    assert_eq!(viewer_pids(&id).len(), 8, "{:?}", viewer_pids(&id));
    // A ninth is refused with the limit named, exit 1 (a failure, not bad input),
    // before it touched the terminal. A wide terminal keeps the message on one line.
    let ninth = Tmux::start("ninth", 250, 24, &view_command(&id, ""));
    let s = ninth.wait_exit();
    assert!(s.contains("EXIT=1"), "the ninth viewer's exit status:\n{s}");
    assert!(
        s.contains(&format!(
            "swarm: run {id} has 8 viewers already, the most that can watch a run at once"
        )),
        "{s}"
    );
    assert!(!s.contains("panic"), "{s}");
    assert!(!s.contains("-icanon"), "the ninth left raw mode on:\n{s}");
    assert_eq!(ninth.query("#{alternate_on}"), "0");
    drop(ninth);
    // The eight did not notice.
    all_live(&viewers);
    assert_eq!(viewer_pids(&id).len(), 8, "{:?}", viewer_pids(&id));
    for v in &viewers {
        v.keys(&["q"]);
    }
    for v in &viewers {
        assert_terminal_restored(&v.wait_exit());
    }
    assert!(viewer_pids(&id).is_empty(), "{:?}", viewer_pids(&id));
    // Every viewer's node and connection, the refused one's too, is gone.
    wait_for_files_of_run(&id, &before);
    // The run went on without them, and goes on to its end.
    assert!(
        run.0.try_wait().unwrap().is_none() && recorded_t(&dir).is_some_and(|t| t < 100.0),
        "the run ended while viewers still watched it (25 s for nine viewers: a hang?)"
    );
    let status = poll(
        Duration::from_secs(120),
        || "the run did not end: a hang".to_string(),
        || run.0.try_wait().unwrap(),
    );
    assert!(status.success(), "{status:?}");
    let sum = swarm_e2e::run::summary(&dir);
    assert_eq!(sum["status"], "completed", "{sum}");
    assert_eq!(recorded_t(&dir), Some(100.0));
    assert!(leftovers_of(pid).is_empty(), "{:?}", leftovers_of(pid));
}

#[test]
fn a_lockstep_run_is_byte_identical_with_a_viewer_attached_and_replays() {
    let _g = serial();
    let tmp = scratch();
    let args = |out: &'static str| {
        vec![
            "run",
            "-q",
            "--duration",
            "1500",
            "--set",
            "radio.loss=0.1",
            "--set",
            "clock.jitter=0.02",
            // A byte-equality check must not depend on how fast a loaded machine
            // answers: no agent may time out (1 s wall by default).
            "--set",
            "clock.agent_timeout=600",
            "--out",
            out,
        ]
    };
    let mut run = start_run(tmp.path(), &args("watched"));
    let pid = run.0.id();
    wait_until_joined(&tmp.path().join("watched"));
    let id = run_id_of(pid);
    let tmux = Tmux::start("lockstep", 80, 24, &view_command(&id, ""));
    // How long the run takes depends on the machine's load: wait for it to end (a hung
    // run fails here), then for the viewer to show that end.
    let status = poll(
        Duration::from_secs(300),
        || "the watched run did not end: a hang".to_string(),
        || run.0.try_wait().unwrap(),
    );
    assert!(status.success());
    let s = tmux.wait_for("the end of the watched run", |s| s.contains("RUN ENDED"));
    assert!(s.contains("RUN ENDED (completed)"), "{s}");
    assert!(
        s.contains("t 1500.0 / 1500 s"),
        "the last frame is shown:\n{s}"
    );
    assert!(s.contains("lockstep"), "{s}");
    tmux.keys(&["q"]);
    let s = tmux.wait_exit();
    assert_terminal_restored(&s);
    assert!(s.contains(&format!("run {id} ended (completed)")), "{s}");
    assert!(leftovers_of(pid).is_empty(), "{:?}", leftovers_of(pid));
    let mut ip = args("alone");
    ip.insert(2, "--in-process");
    let out = swarm_cmd(tmp.path(), &ip).output().unwrap();
    assert!(out.status.success());
    for f in ["trajectory.csv", "metrics.csv"] {
        assert!(
            read(&tmp.path().join("watched"), f) == read(&tmp.path().join("alone"), f),
            "{f} of the watched run differs from the in-process run"
        );
    }

    // Replay of the same directory: plays, seeks to the end and back.
    let dir = tmp.path().join("watched");
    let tmux = Tmux::start(
        "replay",
        80,
        24,
        &view_command(&format!("'{}'", dir.display()), "--speed 2"),
    );
    let s = tmux.wait_for("the replay", |s| s.contains("REPLAY playing x2"));
    assert!(s.contains("space play") && s.contains("seek"), "{s}");
    assert!(agent_glyphs(&s, 80 - 26) >= 6, "{s}");
    tmux.keys(&["End"]);
    tmux.wait_for("the end", |s| {
        s.contains("t 1500.0 / 1500 s") && s.contains("REPLAY paused")
    });
    tmux.keys(&["Home"]);
    tmux.wait_for("the start", |s| s.contains("t 0.0 / 1500 s"));
    tmux.keys(&["Right", "Right"]);
    tmux.wait_for("a seek by 10 s", |s| s.contains("t 10.0 / 1500 s"));
    tmux.keys(&["]", " "]);
    tmux.wait_for("faster play", |s| s.contains("REPLAY playing x4"));
    tmux.keys(&["q"]);
    assert_terminal_restored(&tmux.wait_exit());
}

#[test]
fn bad_targets_exit_2_and_say_what_is_valid() {
    let _g = serial();
    let tmp = scratch();
    let cases: &[(&[&str], &str)] = &[
        (
            &["view", "nosuchthing"],
            "neither a run directory nor a run id",
        ),
        (&["view", "etoe1x1"], "run etoe1x1 is not active"),
        (&["view", "."], "not a run directory"),
        (&["view", "--speed", "0", "."], "--speed 0"),
    ];
    for (args, needle) in cases {
        let out = swarm_cmd(tmp.path(), args).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
    // No run at all in a namespace of its own.
    let out = Command::new(swarm_bin())
        .args(["view"])
        .env("SWARM_NAMESPACE", "viewnone")
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("no run is active") && err.contains("swarm run"),
        "{err}"
    );
}
