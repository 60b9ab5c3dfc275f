//! End-to-end tests of free mode (`clock.mode = "free"`): every agent process ticks on
//! its own OS timer, reads its fix from the fixes blackboard and publishes its command
//! without waking anyone; the world paces itself and never waits. Faults done to real
//! processes (a kill; a stop of an agent, brief or past its timeout, or of the world;
//! Ctrl-C; a hostile agent), a viewer, and what `summary.json`'s figures must then say.
//!
//! No wall-time bound is asserted except the hang guards: the figures are checked
//! against each other and against what the clock allows (the world's own lag, the
//! agents' own compute times), not against how fast a loaded machine answers.

use super::view::{assert_terminal_restored, run_id_of, view_command, Tmux};
use serde_json::Value;
use std::path::Path;
use std::process::{Child, Stdio};
use std::time::{Duration, Instant};
use swarm_e2e::process::{
    agent_pid, assert_no_process_of, leftovers_of, next_agent_pid, pids_with, signal, wait_or_kill,
    SIGCONT, SIGINT, SIGKILL, SIGSTOP,
};
use swarm_e2e::run::{
    read, scratch, summary, swarm_cmd, wait_for_event, wait_for_metrics_rows, wait_until_joined,
};
use swarm_e2e::serial::serial;
use swarm_ipc::limits::COMMAND_BUFFER;

/// The defaults the figures are checked against: t_s (s) and dt (s).
const T_S: f64 = 0.2;
const DT: f64 = 0.01;

/// What the checks of a free run need to know of it.
#[derive(Debug, Clone, Copy)]
struct Free {
    agents: u32,
    /// Simulated seconds.
    duration: f64,
    speed: f64,
}

impl Free {
    /// Starts `swarm run --mode free` in `tmp/r` with `extra` options.
    fn start(&self, tmp: &Path, extra: &[&str]) -> Child {
        let agents = self.agents.to_string();
        let duration = self.duration.to_string();
        let speed = format!("clock.speed={}", self.speed);
        let mut args = vec![
            "run",
            "-q",
            "--mode",
            "free",
            "--agents",
            &agents,
            "--duration",
            &duration,
            "--set",
            &speed,
            "--out",
            "r",
        ];
        args.extend_from_slice(extra);
        swarm_cmd(tmp, &args).stderr(Stdio::null()).spawn().unwrap()
    }

    /// Ticks every agent's clock has in the run: t_s apart, the first in [0, t_s).
    fn ticks(&self) -> f64 {
        self.agents as f64 * self.duration / T_S
    }
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

fn u(v: &Value) -> u64 {
    v.as_u64().unwrap_or_else(|| panic!("not a count: {v}"))
}

/// Waits (hang guard 120 s) for `child` to exit successfully; returns the summary of
/// `dir`, with the checks every completed free run passes (see [`check_free_figures`]).
fn completes(child: &mut Child, dir: &Path) -> Value {
    let status = wait_or_kill(child, Duration::from_secs(120));
    assert!(status.success(), "the free run failed: {status:?}");
    let s = summary(dir);
    assert_eq!(s["status"], "completed", "{s}");
    let dir_s = dir.display().to_string();
    assert_no_process_of(&dir_s, Instant::now() + Duration::from_secs(60));
    let left = leftovers_of(child.id());
    assert!(left.is_empty(), "shared memory left: {left:?}");
    s
}

/// The figures of free mode in `s`, checked against each other and against the clock of
/// run `r`. `min_ticks` is the fewest agent ticks the run's faults leave.
///
/// - Every distribution is ordered: 0 ≤ p50 ≤ p99 ≤ max.
/// - Ticks: each valid command counts its tick and the ticks its agent skipped before
///   it (`agent_ticks = commands + skipped_ticks`); late ticks include the skipped and
///   the superseded. No agent ticks more often than its clock: at most `duration / t_s`
///   ticks each, plus one, plus the ticks of the world's own lag at the end (a late world
///   still reads commands of ticks after the last step).
/// - A command's age at its effect step: it takes effect at the first step whose read
///   comes after it was sent, and its tick time is the instant its agent woke, so the age
///   is under one step plus the agent's compute time (in simulated s), with a margin for
///   the unmeasured send itself.
/// - A fix's age at the tick that read it: the world writes every fix each step after
///   its pacing sleep, so a fix is at most one step plus the world's largest lag old
///   (with the same margin).
/// - The world's latency figure in free mode is the agents' compute time.
/// - Paced: the world's steps follow the wall clock × clock.speed, so the run takes at
///   least its duration / speed (less a step).
fn check_free_figures(s: &Value, r: Free, min_ticks: f64) {
    assert_eq!(s["engine"], "free", "{s}");
    let fr = &s["free"];
    assert!(fr.is_object(), "no free figures: {s}");
    for k in ["timer_late_us", "compute_us", "command_age_s", "fix_age_s"] {
        let l = &fr[k];
        let (p50, p99, max) = (f(&l["p50"]), f(&l["p99"]), f(&l["max"]));
        assert!(
            0.0 <= p50 && p50 <= p99 && p99 <= max && max.is_finite(),
            "free.{k}: {l}"
        );
    }
    assert_eq!(
        s["latency_us"], fr["compute_us"],
        "free mode's latency is the agents' compute time"
    );
    let (commands, skipped, superseded) = (
        u(&fr["commands"]),
        u(&fr["skipped_ticks"]),
        u(&fr["superseded"]),
    );
    let (ticks, late) = (u(&s["agent_ticks"]), u(&s["late_ticks"]));
    assert_eq!(ticks, commands + skipped, "{s}");
    assert!(late >= skipped + superseded, "{s}");
    assert!(superseded <= commands, "{s}");
    let lag = f(&s["pacing"]["max_lag_s"]);
    let max_ticks = r.ticks() + r.agents as f64 * (1.0 + (r.speed * lag / T_S).ceil());
    assert!(
        (min_ticks..=max_ticks).contains(&(ticks as f64)),
        "agent ticks {ticks}, expected {min_ticks}..={max_ticks} ({} agents, {} s, t_s {T_S} s): {s}",
        r.agents,
        r.duration
    );
    let margin = 2.0 * DT + 0.1 * r.speed;
    let compute_s = f(&fr["compute_us"]["max"]) * 1e-6;
    let age = f(&fr["command_age_s"]["max"]);
    assert!(
        age <= DT + r.speed * compute_s + margin,
        "command age {age} s with compute times up to {compute_s} s: {s}"
    );
    let fix_age = f(&fr["fix_age_s"]["max"]);
    assert!(
        fix_age <= DT + r.speed * lag + margin,
        "fix age {fix_age} s with the world at most {lag} s late: {s}"
    );
    assert_eq!(f(&s["sim_s"]), r.duration, "{s}");
    let wall = f(&s["wall_s"]);
    assert!(
        wall >= (r.duration - DT) / r.speed - 0.01,
        "a free run may not outrun its clock: {wall} s for {} s at speed {}",
        r.duration,
        r.speed
    );
}

/// Agent `id`'s speed (m/s) in the last row of the run's trajectory.
pub(super) fn final_speed(dir: &Path, id: u32) -> f64 {
    let text = String::from_utf8(read(dir, "trajectory.csv")).unwrap();
    let row = text
        .lines()
        .rev()
        .find(|l| l.split(',').nth(1) == Some(&id.to_string()))
        .unwrap_or_else(|| panic!("agent {id} is not in the trajectory"));
    let v: Vec<f64> = row.split(',').skip(5).map(|x| x.parse().unwrap()).collect();
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// The simulated time of the first line of `events` containing `needle`.
fn event_t(events: &str, needle: &str) -> f64 {
    let line = events
        .lines()
        .find(|l| l.contains(needle))
        .unwrap_or_else(|| panic!("no {needle:?} in events.log:\n{events}"));
    line.strip_prefix("t=")
        .and_then(|l| l.split_whitespace().next())
        .and_then(|t| t.parse().ok())
        .unwrap_or_else(|| panic!("no time in {line:?}"))
}

#[test]
fn a_free_run_completes_with_consistent_timing_figures() {
    let _g = serial();
    let tmp = scratch();
    let r = Free {
        agents: 4,
        duration: 10.0,
        speed: 2.0,
    };
    // No agent may time out here: the tick count below allows no rejoin.
    let mut child = r.start(tmp.path(), &["--set", "clock.agent_timeout=30"]);
    let dir = tmp.path().join("r");
    let s = completes(&mut child, &dir);
    // The agents' clocks drove the run: `duration / t_s` ticks each, less what a late
    // start or end may lose (never once per world step, which would be 20 times more).
    check_free_figures(&s, r, 0.8 * r.ticks());
    assert_eq!(s["restarts"], 0);
    assert_eq!(s["rejected_commands"], 0);
    let events = String::from_utf8(read(&dir, "events.log")).unwrap();
    assert!(events.contains("all 4 agents joined"), "{events}");
    assert!(!events.contains("timed out"), "{events}");
    // Messages flowed between the robots: radio copies are sent when commands take
    // effect, so the agents' commands were committed.
    assert!(u(&s["messages"]["delivered"]) > 0, "{s}");
    // What was recorded: every 0.1 s, every agent, to the end.
    let records = (r.duration / 0.1).round() as usize + 1;
    assert_eq!(u(&s["records"]) as usize, records, "{s}");
    let traj = String::from_utf8(read(&dir, "trajectory.csv")).unwrap();
    assert_eq!(traj.lines().count(), 1 + records * r.agents as usize);
    assert!(
        traj.lines().last().unwrap().starts_with("10.00,3,"),
        "{traj}"
    );
    let metrics = String::from_utf8(read(&dir, "metrics.csv")).unwrap();
    assert_eq!(metrics.lines().count(), 1 + records);
    assert!(!read(&dir, "aoi.csv").is_empty());
    for id in 0..r.agents {
        let v = final_speed(&dir, id);
        assert!(v > 0.5, "agent {id} does not fly: {v} m/s");
    }
}

#[test]
fn a_free_run_takes_every_world_side_model_choice() {
    // At rest, the messages' own GPS error process, the error moved at ticks from zero,
    // the range tested on arrival, with noise, a delay and loss: the run completes, the
    // robots hear each other and fly off from rest.
    let _g = serial();
    let tmp = scratch();
    let r = Free {
        agents: 4,
        duration: 10.0,
        speed: 2.0,
    };
    let sets = [
        "init.velocity=rest",
        "radio.message_error=independent",
        "robot.gps_update=tick",
        "robot.gps_start=zero",
        "radio.range_test=current",
        "robot.gps_sigma=0.2",
        "radio.delay=0.4",
        "radio.loss=0.1",
        "clock.agent_timeout=30",
    ];
    let args: Vec<&str> = sets.iter().flat_map(|s| ["--set", *s]).collect();
    let mut child = r.start(tmp.path(), &args);
    let dir = tmp.path().join("r");
    let s = completes(&mut child, &dir);
    check_free_figures(&s, r, 0.8 * r.ticks());
    assert_eq!(s["rejected_commands"], 0);
    assert!(u(&s["messages"]["delivered"]) > 0, "{s}");
    assert!(u(&s["messages"]["lost"]) > 0, "{s}");
    let config = String::from_utf8(read(&dir, "config.toml")).unwrap();
    for key in [
        "range_test = \"current\"",
        "gps_update = \"tick\"",
        "velocity = \"rest\"",
    ] {
        assert!(config.contains(key), "{key} not in {config}");
    }
    for id in 0..r.agents {
        let v = final_speed(&dir, id);
        assert!(v > 0.5, "agent {id} does not fly: {v} m/s");
    }
}

#[test]
fn a_killed_free_agent_is_restarted_and_rejoins() {
    let _g = serial();
    let tmp = scratch();
    let r = Free {
        agents: 4,
        duration: 12.0,
        speed: 1.0,
    };
    let mut child = r.start(tmp.path(), &["--set", "clock.agent_timeout=3"]);
    let dir = tmp.path().join("r");
    let victim = agent_pid(&dir, 1);
    wait_for_metrics_rows(&dir, 10);
    signal(victim, SIGKILL);
    let new = next_agent_pid(&dir, 1, victim);
    wait_for_event(&dir, "agent 1 rejoined");
    let s = completes(&mut child, &dir);
    assert_eq!(s["restarts"], 1, "{s}");
    let events = String::from_utf8(read(&dir, "events.log")).unwrap();
    // In this order: the kill, the restart, the new process, its hello taken.
    let at = |needle: &str| {
        events
            .find(needle)
            .unwrap_or_else(|| panic!("events.log lacks {needle:?}:\n{events}"))
    };
    let order = [
        format!("process start agent 1 pid={victim}"),
        "process exit agent 1 signal 9".to_string(),
        "restart agent 1".to_string(),
        format!("process start agent 1 pid={new}"),
        "agent 1 rejoined".to_string(),
    ];
    for w in order.windows(2) {
        assert!(
            at(&w[0]) < at(&w[1]),
            "{:?} before {:?}:\n{events}",
            w[0],
            w[1]
        );
    }
    // It flew on to the end under its new process: never silent again, and its robot
    // is not hovering on failsafe.
    let rejoined = at("agent 1 rejoined");
    assert!(
        !events[rejoined..].contains("agent 1 timed out"),
        "{events}"
    );
    let v = final_speed(&dir, 1);
    assert!(
        v > 0.5,
        "agent 1's robot does not fly after its restart: {v} m/s"
    );
    // The ticks lost are those of agent 1 between its death and its rejoin.
    let gone = event_t(&events, "agent 1 rejoined") - event_t(&events, "process exit agent 1");
    check_free_figures(&s, r, 0.8 * (r.ticks() - gone / T_S - 1.0));
}

#[test]
fn a_stopped_free_agent_times_out_and_rejoins() {
    let _g = serial();
    let tmp = scratch();
    let r = Free {
        agents: 4,
        duration: 10.0,
        speed: 1.0,
    };
    let mut child = r.start(tmp.path(), &["--set", "clock.agent_timeout=0.5"]);
    let dir = tmp.path().join("r");
    let victim = agent_pid(&dir, 2);
    wait_for_metrics_rows(&dir, 5);
    // Stopped until the world gives up on it (0.5 s wall of silence), then let go: its
    // timer fires late, its fix says it was put on failsafe, it says hello again.
    signal(victim, SIGSTOP);
    wait_for_event(&dir, "agent 2 timed out");
    signal(victim, SIGCONT);
    wait_for_event(&dir, "agent 2 rejoined");
    let s = completes(&mut child, &dir);
    assert_eq!(s["restarts"], 0, "stopped, not dead: no restart: {s}");
    let events = String::from_utf8(read(&dir, "events.log")).unwrap();
    assert_eq!(
        events.matches("process start agent 2 ").count(),
        1,
        "the same process rejoined:\n{events}"
    );
    let t_out = event_t(&events, "agent 2 timed out");
    let t_back = event_t(&events, "agent 2 rejoined");
    assert!(t_out < t_back, "{events}");
    // (A loaded machine may stall it again briefly; whatever happens, each time-out is
    // followed by a rejoin and the robot flies at the end.)
    let outs = events.matches("agent 2 timed out").count();
    assert_eq!(outs, events.matches("agent 2 rejoined").count(), "{events}");
    let last = events.rfind("agent 2 rejoined").unwrap();
    assert!(
        last > events.rfind("agent 2 timed out").unwrap(),
        "{events}"
    );
    let v = final_speed(&dir, 2);
    assert!(
        v > 0.5,
        "agent 2's robot does not fly after its rejoin: {v} m/s"
    );
    check_free_figures(&s, r, 0.8 * (r.ticks() - (t_back - t_out) / T_S - 10.0));
}

#[test]
fn a_stopped_world_does_not_stop_the_free_agents_and_catches_up() {
    let _g = serial();
    let tmp = scratch();
    // At speed 2 the 2 s stop lasts 20 ticks of each agent, more than its command buffer
    // holds.
    let r = Free {
        agents: 4,
        duration: 16.0,
        speed: 2.0,
    };
    // The default agent_timeout (1 s wall), shorter than the world's stop: the world must
    // not blame the agents for its own silence.
    let mut child = r.start(tmp.path(), &[]);
    let dir = tmp.path().join("r");
    let dir_s = dir.display().to_string();
    wait_for_metrics_rows(&dir, 10);
    let world = pids_with(&[" world --run-dir", &dir_s]);
    assert_eq!(world.len(), 1);
    // A fault of known size (the sleep is its duration, not a wait for a condition).
    let stall = 2.0;
    signal(world[0], SIGSTOP);
    std::thread::sleep(Duration::from_secs_f64(stall));
    signal(world[0], SIGCONT);
    let s = completes(&mut child, &dir);
    check_free_figures(&s, r, 0.8 * r.ticks());
    let events = String::from_utf8(read(&dir, "events.log")).unwrap();
    assert!(!events.contains("timed out"), "{events}");
    assert_eq!(s["restarts"], 0);
    // The agents ticked on meanwhile, on the last fix the world wrote: the commands of
    // those ticks took effect as the world caught up, computed from fixes nearly the
    // whole stop old (the last tick of the stop is within t_s of its end).
    let fix_age = f(&s["free"]["fix_age_s"]["max"]);
    assert!(
        fix_age >= 0.75 * stall * r.speed,
        "the agents did not tick while the world was stopped: fix age {fix_age} s: {s}"
    );
    // Every tick of the stop is counted: each agent's command buffer kept the newest
    // `COMMAND_BUFFER` commands; the older ones were replaced by newer ones before they
    // could take effect (superseded, so late ticks).
    let stop_ticks = stall * r.speed / T_S;
    let lost = r.agents as f64 * (stop_ticks - 2.0 - COMMAND_BUFFER as f64);
    let superseded = u(&s["free"]["superseded"]) as f64;
    assert!(
        superseded >= lost,
        "{superseded} commands superseded; {stop_ticks} ticks of each agent during the stop, {COMMAND_BUFFER} buffered: {s}"
    );
    // The world caught up step by step: every step of the stop started late.
    let per_step = DT / r.speed;
    let behind = u(&s["pacing"]["behind_steps"]) as f64;
    assert!(
        behind >= 0.75 * stall / per_step,
        "{behind} steps behind after a {stall} s stop: {s}"
    );
    let lag = f(&s["pacing"]["max_lag_s"]);
    assert!(
        lag >= 0.75 * stall,
        "max_lag_s {lag} after a {stall} s stop: {s}"
    );
}

#[test]
fn ctrl_c_stops_a_free_run_keeps_what_was_recorded_and_exits_130() {
    let _g = serial();
    let tmp = scratch();
    let r = Free {
        agents: 4,
        duration: 120.0,
        speed: 1.0,
    };
    let mut child = r.start(tmp.path(), &[]);
    let pid = child.id();
    let dir = tmp.path().join("r");
    let dir_s = dir.display().to_string();
    wait_for_metrics_rows(&dir, 10);
    assert_eq!(
        pids_with(&["--run-dir", &dir_s]).len(),
        5,
        "world + 4 agents"
    );
    signal(pid, SIGINT);
    let status = wait_or_kill(&mut child, Duration::from_secs(120));
    assert_eq!(status.code(), Some(130));
    // The supervisor exits after its processes, and cleans the shared memory.
    assert!(
        pids_with(&["--run-dir", &dir_s]).is_empty(),
        "processes left behind: {:?}",
        pids_with(&["--run-dir", &dir_s])
    );
    assert!(
        leftovers_of(pid).is_empty(),
        "shared memory left: {:?}",
        leftovers_of(pid)
    );
    let s = summary(&dir);
    assert_eq!(s["status"], "interrupted", "{s}");
    assert_eq!(s["engine"], "free", "{s}");
    let sim = f(&s["sim_s"]);
    assert!(0.9 <= sim && sim < r.duration, "{s}");
    // What the run measured until then is kept.
    let fr = &s["free"];
    assert!(u(&fr["commands"]) > 0, "{s}");
    assert_eq!(
        u(&s["agent_ticks"]),
        u(&fr["commands"]) + u(&fr["skipped_ticks"]),
        "{s}"
    );
    let metrics = String::from_utf8(read(&dir, "metrics.csv")).unwrap();
    assert!(metrics.lines().count() > 10, "what was recorded is kept");
    let events = String::from_utf8(read(&dir, "events.log")).unwrap();
    assert!(events.contains("interrupted"), "{events}");
}

#[test]
fn a_hostile_free_agent_is_refused_and_its_valid_commands_are_taken() {
    let _g = serial();
    let tmp = scratch();
    let r = Free {
        agents: 3,
        duration: 8.0,
        speed: 1.0,
    };
    let mut child = r.start(
        tmp.path(),
        &["--hostile", "0", "--set", "clock.agent_timeout=3"],
    );
    let dir = tmp.path().join("r");
    let s = completes(&mut child, &dir);
    check_free_figures(&s, r, 0.8 * r.ticks());
    assert_eq!(s["restarts"], 0);
    // Before each valid command, agent 0 sends 9 malformed ones (8 at its first tick,
    // which has no earlier seq to repeat): all refused, the valid one not. Its ticks are
    // those of its clock (see check_free_figures); a refused valid command would add one
    // rejection per tick and the robot would time out after 3 s, which stops the count.
    let per_agent = r.duration / T_S;
    let lag = f(&s["pacing"]["max_lag_s"]);
    let most = per_agent + 1.0 + (r.speed * lag / T_S).ceil();
    let rejected = u(&s["rejected_commands"]) as f64;
    assert!(
        (9.0 * 0.8 * per_agent - 1.0..=9.0 * most).contains(&rejected),
        "rejected {rejected}, expected 9 per tick of agent 0 (at most {most} ticks): {s}"
    );
    let events = String::from_utf8(read(&dir, "events.log")).unwrap();
    for reason in [
        "desired_vel is not finite",
        "exceeds v_max",
        "claims to be from agent 1",
        "seq 1, expected 2",
        "tick_at is not finite",
        "protocol version",
        "next_tick is not finite",
        "broadcast is not finite",
    ] {
        assert!(
            events.contains(reason),
            "events.log lacks a rejection for {reason:?}:\n{events}"
        );
    }
    // Only agent 0 was refused; nobody went silent; every robot flies.
    let refused: Vec<&str> = events
        .lines()
        .filter(|l| l.contains("rejected command from agent"))
        .collect();
    assert!(!refused.is_empty());
    assert!(
        refused
            .iter()
            .all(|l| l.contains("rejected command from agent 0:")),
        "{events}"
    );
    assert!(!events.contains("timed out"), "{events}");
    for id in 0..r.agents {
        let v = final_speed(&dir, id);
        assert!(v > 0.5, "agent {id}'s robot does not fly: {v} m/s");
    }
}

#[test]
fn a_viewer_of_a_free_run_says_free_and_follows_it() {
    let _g = serial();
    let tmp = scratch();
    let r = Free {
        agents: 3,
        duration: 120.0,
        speed: 1.0,
    };
    let mut child = r.start(tmp.path(), &[]);
    let pid = child.id();
    wait_until_joined(&tmp.path().join("r"));
    let id = run_id_of(pid);
    let tmux = Tmux::start("free", 80, 24, &view_command(&id, ""));
    // The waits on the screen are hang guards.
    let s = tmux.wait_for("a live frame of the free run", |s| {
        s.contains("LIVE") && s.contains("alive 3/3") && s.contains(" / 120 s")
    });
    let mode = s
        .lines()
        .find(|l| l.contains("speed-up"))
        .unwrap_or_else(|| panic!("no speed-up line:\n{s}"));
    assert!(
        mode.trim_end().ends_with(" free"),
        "the clock mode: {mode:?}\n{s}"
    );
    // Time moves on screen: the world publishes its frames in free mode too.
    let t_of = |s: &str| -> Option<f64> {
        let l = s.lines().find(|l| l.contains(" / 120 s"))?;
        let i = l.find("t ")?;
        l[i + 2..].split_whitespace().next()?.parse().ok()
    };
    let t0 = t_of(&s).unwrap();
    tmux.wait_for("time moving on", |s| t_of(s).is_some_and(|t| t > t0 + 0.5));
    tmux.keys(&["q"]);
    assert_terminal_restored(&tmux.wait_exit());
    assert!(
        child.try_wait().unwrap().is_none(),
        "the run goes on without its viewer"
    );
    signal(pid, SIGINT);
    assert_eq!(
        wait_or_kill(&mut child, Duration::from_secs(120)).code(),
        Some(130)
    );
    assert!(leftovers_of(pid).is_empty(), "{:?}", leftovers_of(pid));
}

#[test]
fn a_free_agent_stopped_briefly_skips_ticks_and_says_so() {
    let _g = serial();
    let tmp = scratch();
    let r = Free {
        agents: 3,
        duration: 8.0,
        speed: 1.0,
    };
    // Well below the timeout: the agent is late, not gone.
    let mut child = r.start(tmp.path(), &["--set", "clock.agent_timeout=30"]);
    let dir = tmp.path().join("r");
    let victim = agent_pid(&dir, 1);
    wait_for_metrics_rows(&dir, 10);
    // A fault of known size (the sleep is its duration): 1 s, 5 of its ticks. Its timer
    // fires that late; it serves the tick it woke for and skips those that passed.
    let stop = 1.0;
    signal(victim, SIGSTOP);
    std::thread::sleep(Duration::from_secs_f64(stop));
    signal(victim, SIGCONT);
    let s = completes(&mut child, &dir);
    check_free_figures(&s, r, 0.8 * r.ticks());
    let events = String::from_utf8(read(&dir, "events.log")).unwrap();
    assert!(!events.contains("timed out"), "{events}");
    assert_eq!(s["restarts"], 0);
    let fr = &s["free"];
    let skipped = u(&fr["skipped_ticks"]) as f64;
    assert!(
        skipped >= stop * r.speed / T_S - 2.0,
        "{skipped} ticks skipped after a {stop} s stop: {s}"
    );
    let late_us = f(&fr["timer_late_us"]["max"]);
    assert!(
        late_us >= 0.5 * stop * 1e6,
        "the agent's timer was at most {late_us} µs late after a {stop} s stop: {s}"
    );
    // Skipped ticks are late ticks (check_free_figures: and agent ticks).
    assert!(u(&s["late_ticks"]) as f64 >= skipped, "{s}");
}
