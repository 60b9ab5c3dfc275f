//! Unit tests of the step pipeline: scheduling, rejections, broadcast semantics and
//! radio timing, the age of information.

use super::*;
use crate::sim::gps::gps_step;
use crate::sim::rejection::Rejection;
use rand::RngExt;
use rand_distr::StandardNormal;
use swarm_model::config::{BroadcastAt, Phase};
use swarm_model::protocol::{Broadcast, RadioMsg, SenseHeader, PROTOCOL_VERSION};
use swarm_model::vecmath::arr;

fn quiet(n: u32) -> Config {
    let mut c = Config::default();
    c.agents = n;
    c.robot.gps_sigma = 0.0;
    c.robot.outer_noise = 0.0;
    c.clock.phase = Phase::Sync;
    c
}

fn answer(h: &SenseHeader, v: [f64; 3], next: f64) -> Command {
    Command {
        version: PROTOCOL_VERSION,
        agent: h.agent,
        seq: h.seq,
        desired_vel: v,
        next_tick: next,
        broadcast: Broadcast {
            pos: h.pos,
            vel: h.vel,
            stamp: h.t,
            enabled: 1,
            _reserved: 0,
        },
        tick_at: h.t,
        ..Default::default()
    }
}

#[test]
fn ticks_follow_next_tick_on_the_step_grid() {
    let mut w = World::new(&quiet(2)).unwrap();
    w.join(0, 0.0);
    w.join(1, 0.055);
    let mut due = Vec::new();
    let mut buf = Vec::new();
    let mut seen = Vec::new();
    for _ in 0..30 {
        w.due_agents(&mut due);
        for &id in &due.clone() {
            let h = w.sense(id, &mut buf);
            seen.push((id, h.step));
            w.submit(id, &answer(&h, [0.0; 3], h.t + 0.2)).unwrap();
        }
        w.advance();
    }
    assert_eq!(seen, vec![(0, 0), (1, 6), (0, 20), (1, 26)]);
}

#[test]
fn bad_commands_are_rejected_counted_and_change_nothing() {
    let mut w = World::new(&quiet(2)).unwrap();
    w.join(0, 0.0);
    w.join(1, 0.0);
    let mut buf = Vec::new();
    let h = w.sense(0, &mut buf);
    let before = w.desired()[0];
    type Case = (Command, fn(&Rejection) -> bool);
    let cases: Vec<Case> = vec![
        (
            {
                let mut c = answer(&h, [0.0; 3], 0.2);
                c.version = 9;
                c
            },
            |r| matches!(r, Rejection::Version { .. }),
        ),
        (
            {
                let mut c = answer(&h, [0.0; 3], 0.2);
                c.agent = 1;
                c
            },
            |r| matches!(r, Rejection::WrongAgent { .. }),
        ),
        (
            {
                let mut c = answer(&h, [0.0; 3], 0.2);
                c.seq = 0;
                c
            },
            |r| matches!(r, Rejection::StaleSequence { .. }),
        ),
        (answer(&h, [f64::NAN, 0.0, 0.0], 0.2), |r| {
            matches!(r, Rejection::NonFinite { .. })
        }),
        (answer(&h, [f64::INFINITY, 0.0, 0.0], 0.2), |r| {
            matches!(r, Rejection::NonFinite { .. })
        }),
        (answer(&h, [5.0, 0.0, 0.0], 0.2), |r| {
            matches!(r, Rejection::TooFast { .. })
        }),
        (answer(&h, [0.0, 0.0, 1.0], 0.2), |r| {
            matches!(r, Rejection::OutOfPlane { .. })
        }),
        (answer(&h, [0.0; 3], f64::NAN), |r| {
            matches!(r, Rejection::NonFinite { .. })
        }),
        (answer(&h, [0.0; 3], 1e9), |r| {
            matches!(r, Rejection::BadNextTick { .. })
        }),
        (
            {
                let mut c = answer(&h, [0.0; 3], 0.2);
                c.broadcast.pos[0] = f64::NAN;
                c
            },
            |r| matches!(r, Rejection::NonFinite { .. }),
        ),
    ];
    let n = cases.len() as u64;
    for (c, ok) in cases {
        let r = w.submit(0, &c).unwrap_err();
        assert!(ok(&r), "unexpected rejection {r}");
    }
    assert!(matches!(
        w.submit(7, &answer(&h, [0.0; 3], 0.2)),
        Err(Rejection::UnknownAgent { .. })
    ));
    // Agent 1 was never sensed: nothing is awaited from it.
    let mut c1 = answer(&h, [0.0; 3], 0.2);
    c1.agent = 1;
    assert!(matches!(
        w.submit(1, &c1),
        Err(Rejection::NotAwaiting { .. })
    ));
    assert_eq!(w.stats().rejected_commands, n + 2);
    w.advance();
    assert_eq!(
        w.desired()[0],
        before,
        "the robot keeps its last valid command"
    );
    // The valid answer is still accepted, once.
    w.submit(0, &answer(&h, [1.0, 0.0, 0.0], 0.2))
        .expect("the valid answer is accepted after the refusals");
    assert!(
        w.submit(0, &answer(&h, [1.0, 0.0, 0.0], 0.2)).is_err(),
        "a replay is refused"
    );
}

#[test]
fn down_agent_hovers_and_is_not_due() {
    let mut w = World::new(&quiet(2)).unwrap();
    w.join(0, 0.0);
    w.set_down(0);
    let mut due = Vec::new();
    w.due_agents(&mut due);
    assert!(due.is_empty());
    assert_eq!(w.desired()[0], Vec3::zeros());
    for _ in 0..2000 {
        w.advance();
    }
    assert!(
        w.velocities()[0].norm() < 1e-6,
        "failsafe hover brings the robot to rest"
    );
}

#[test]
fn age_of_information_by_hand_in_a_sync_case() {
    // Two sync agents, t_s = 0.2 s (20 steps), t_del = 0.3 s (30 steps): a message
    // sent at tick k arrives at k + 30 and is read at the next tick, k + 40. The
    // command takes effect in the step of its tick: every age is 40 steps (0.4 s).
    let mut cfg = quiet(2);
    cfg.radio.delay = 0.3;
    cfg.radio.range = 100.0;
    let mut w = World::new(&cfg).unwrap();
    w.join(0, 0.0);
    w.join(1, 0.0);
    let mut due = Vec::new();
    let mut buf = Vec::new();
    while w.step() < 100 {
        w.due_agents(&mut due);
        for &id in &due.clone() {
            let h = w.sense(id, &mut buf);
            w.submit(id, &answer(&h, [0.0; 3], h.t + 0.2)).unwrap();
        }
        w.advance();
    }
    // Ticks 40, 60, 80 each read one message per agent (ticks 0 and 20 read none).
    let h = w.age_histogram().clone();
    assert_eq!((h.total, h.max_steps, h.sum_steps), (6, 40, 240));
    assert_eq!(h.counts[40], 6);
    // Tick 100: agent 1 answers at once (age 100 - 60), agent 0 five steps late, as
    // a realtime command takes effect at the step it arrives in (age 105 - 60).
    w.due_agents(&mut due);
    assert_eq!(due, vec![0, 1]);
    let h0 = w.sense(0, &mut buf);
    assert_eq!(buf.len(), 1);
    assert_eq!(buf[0].sent_at, 0.6);
    let h1 = w.sense(1, &mut buf);
    w.submit(1, &answer(&h1, [0.0; 3], h1.t + 0.2)).unwrap();
    for _ in 0..5 {
        w.advance();
    }
    w.submit(0, &answer(&h0, [0.0; 3], h0.t + 0.2)).unwrap();
    w.advance();
    let h = w.age_histogram();
    assert_eq!((h.total, h.max_steps), (8, 45));
    assert_eq!((h.counts[40], h.counts[45]), (7, 1));
    let s = h.stats(|k| cfg.time_of(k)).unwrap();
    assert_eq!((s.p50, s.p99, s.max), (0.4, 0.45, 0.45));
    assert_eq!(w.snapshot().aoi, *h);
}

#[test]
fn age_of_information_keeps_the_newest_message_per_sender() {
    // Agent 1 ticks every step, agent 0 every 20 steps; t_del = 5 steps. At step 20
    // agent 0 reads agent 1's messages sent at steps 0..=15: only the newest (age 5)
    // is what the agent's table keeps, so only it counts. Agent 1 reads agent 0's
    // tick-0 message at step 5 (age 5).
    let mut cfg = quiet(2);
    cfg.radio.delay = 0.05;
    let mut w = World::new(&cfg).unwrap();
    w.join(0, 0.0);
    w.join(1, 0.0);
    let mut buf = Vec::new();
    let mut due = Vec::new();
    while w.step() <= 20 {
        w.due_agents(&mut due);
        for &id in &due.clone() {
            let h = w.sense(id, &mut buf);
            if id == 0 && h.step == 20 {
                assert_eq!(buf.len(), 16);
            }
            let next = if id == 1 { h.t + 0.01 } else { h.t + 0.2 };
            w.submit(id, &answer(&h, [0.0; 3], next)).unwrap();
        }
        w.advance();
    }
    let h = w.age_histogram();
    assert_eq!((h.total, h.counts[5], h.max_steps), (2, 2, 5));
}

/// Drives `w` for `steps` steps: every due agent is sensed and answers at once with
/// desired velocity 0 and its next tick `t_s` later; `seen` gets (agent, header,
/// messages) of every sense.
fn drive(w: &mut World, steps: u64, seen: &mut Vec<(u32, SenseHeader, Vec<RadioMsg>)>) {
    let mut due = Vec::new();
    let mut buf = Vec::new();
    let t_s = w.config().robot.sensor_period;
    for _ in 0..steps {
        w.due_agents(&mut due);
        for &id in &due.clone() {
            let h = w.sense(id, &mut buf);
            seen.push((id, h, buf.clone()));
            w.submit(id, &answer(&h, [0.0; 3], h.t + t_s))
                .expect("a prompt answer is accepted");
        }
        w.advance();
    }
}

#[test]
fn a_zero_delay_copy_reaches_a_tick_one_step_later() {
    // Agent 0 ticks at step 0, agent 1 at step 1; with t_del = 0 agent 1's sense at
    // step 1 holds agent 0's copy of step 0, under both broadcast semantics. (The
    // copy used to go into the wheel slot of step 0 after step 0's deliveries were
    // out, and so arrived at step 2.)
    for at in [BroadcastAt::Sense, BroadcastAt::Command] {
        let mut cfg = quiet(2);
        cfg.radio.delay = 0.0;
        cfg.radio.broadcast_at = at;
        let mut w = World::new(&cfg).unwrap();
        w.set_state(0, Vec3::zeros(), Vec3::zeros());
        w.set_state(1, Vec3::new(10.0, 0.0, 0.0), Vec3::zeros());
        w.join(0, 0.0);
        w.join(1, 0.01);
        let mut seen = Vec::new();
        drive(&mut w, 2, &mut seen);
        let (id, h, msgs) = &seen[1];
        assert_eq!((*id, h.step), (1, 1), "{at:?}");
        assert_eq!(msgs.len(), 1, "{at:?}: agent 1 at step 1 got {msgs:?}");
        assert_eq!((msgs[0].sender, msgs[0].sent_at), (0, 0.0), "{at:?}");
    }
}

/// Ages (in steps) of every message used by an n-agent sync run with t_del = `delay`.
fn sync_ages(at: BroadcastAt, delay: f64, steps: u64) -> AgeHistogram {
    let mut cfg = quiet(4);
    cfg.radio.delay = delay;
    cfg.radio.broadcast_at = at;
    let mut w = World::new(&cfg).unwrap();
    for i in 0..4 {
        w.set_state(i, Vec3::new(5.0 * i as f64, 0.0, 0.0), Vec3::zeros());
        w.join(i, 0.0);
    }
    drive(&mut w, steps, &mut Vec::new());
    w.age_histogram().clone()
}

#[test]
fn broadcast_at_sense_with_sync_clocks_gives_age_exactly_t_del() {
    // The paper's x_j(t − t_del): t_del = 0 is the neighbours' fix of the same
    // instant (age 0), t_del = 1 s their fix of exactly 1 s ago (100 steps).
    for (delay, age) in [(0.0, 0), (1.0, 100)] {
        let h = sync_ages(BroadcastAt::Sense, delay, 401);
        assert!(h.total > 0);
        assert_eq!(
            (h.counts[age], h.max_steps),
            (h.total, age as u64),
            "t_del = {delay}: every message used has age {age} steps"
        );
    }
    // Broadcast at command: a zero-delay message waits for the next tick, t_s.
    let h = sync_ages(BroadcastAt::Command, 0.0, 401);
    assert_eq!((h.counts[20], h.max_steps), (h.total, 20));
}

#[test]
fn with_zero_delay_a_sync_sense_holds_every_neighbours_fix_of_that_instant() {
    let mut cfg = quiet(3);
    cfg.robot.gps_sigma = 0.5;
    cfg.radio.delay = 0.0;
    let mut w = World::new(&cfg).unwrap();
    for i in 0..3 {
        w.join(i, 0.0);
    }
    let mut seen = Vec::new();
    drive(&mut w, 21, &mut seen);
    // Steps 0 and 20: each agent holds the two others' fixes sensed in that step.
    assert_eq!(seen.len(), 6);
    for (id, h, msgs) in &seen {
        let senders: Vec<u32> = msgs.iter().map(|m| m.sender).collect();
        let others: Vec<u32> = (0..3).filter(|j| j != id).collect();
        assert_eq!(senders, others, "agent {id} at step {}", h.step);
        for m in msgs {
            let (_, theirs, _) = seen
                .iter()
                .find(|(j, o, _)| *j == m.sender && o.step == h.step)
                .unwrap();
            assert_eq!((m.pos, m.vel, m.sent_at), (theirs.pos, theirs.vel, h.t));
        }
    }
}

#[test]
fn range_is_decided_at_send_time() {
    // t_del = 1 s. Agent 0 sends at step 0 from the origin: agent 1 is 40 m away (in
    // range) and leaves to 500 m right after; agent 2 is 500 m away and comes to
    // 10 m right after. At step 100 agent 1 holds the copy, agent 2 does not.
    for at in [BroadcastAt::Sense, BroadcastAt::Command] {
        let mut cfg = quiet(3);
        cfg.radio.broadcast_at = at;
        let mut w = World::new(&cfg).unwrap();
        let far = Vec3::new(500.0, 0.0, 0.0);
        w.set_state(0, Vec3::zeros(), Vec3::zeros());
        w.set_state(1, Vec3::new(40.0, 0.0, 0.0), Vec3::zeros());
        w.set_state(2, far, Vec3::zeros());
        w.join(0, 0.0);
        w.join(1, 1.0);
        w.join(2, 1.0);
        let mut seen = Vec::new();
        drive(&mut w, 1, &mut seen);
        w.set_state(1, far, Vec3::zeros());
        w.set_state(2, Vec3::new(10.0, 0.0, 0.0), Vec3::zeros());
        drive(&mut w, 100, &mut seen);
        let at100 = |a: u32| {
            let (_, _, m) = seen
                .iter()
                .find(|(j, h, _)| *j == a && h.step == 100)
                .unwrap();
            m.iter().map(|m| (m.sender, m.sent_at)).collect::<Vec<_>>()
        };
        assert_eq!(
            at100(1),
            vec![(0, 0.0)],
            "{at:?}: left range after the send"
        );
        assert_eq!(at100(2), vec![], "{at:?}: entered range after the send");
    }
}

#[test]
fn a_message_carries_the_senders_fix_of_its_tick() {
    // GPS error on, large: the copy agent 1 reads at step 100 holds agent 0's sensed
    // fix of step 0, not its true state then, nor its fix or state at delivery.
    for at in [BroadcastAt::Sense, BroadcastAt::Command] {
        let mut cfg = quiet(2);
        cfg.robot.gps_sigma = 0.5;
        cfg.radio.broadcast_at = at;
        let mut w = World::new(&cfg).unwrap();
        w.set_state(1, Vec3::new(10.0, 0.0, 0.0), Vec3::zeros());
        let true0 = (arr(&w.positions()[0]), arr(&w.velocities()[0]));
        w.join(0, 0.0);
        w.join(1, 1.0);
        let mut seen = Vec::new();
        drive(&mut w, 100, &mut seen);
        let true100 = (arr(&w.positions()[0]), arr(&w.velocities()[0]));
        drive(&mut w, 1, &mut seen);
        let fix = |a: u32, k: u64| {
            let (_, h, _) = seen
                .iter()
                .find(|(j, h, _)| *j == a && h.step == k)
                .unwrap();
            (h.pos, h.vel)
        };
        let (_, _, msgs) = seen.iter().find(|(j, _, _)| *j == 1).unwrap();
        assert_eq!(msgs.len(), 1, "{at:?}");
        let got = (msgs[0].pos, msgs[0].vel);
        assert_eq!(got, fix(0, 0), "{at:?}");
        assert_ne!(got, true0, "{at:?}");
        assert_ne!(got, true100, "{at:?}");
        assert_ne!(got, fix(0, 100), "{at:?}");
    }
}

#[test]
fn late_commands_are_counted() {
    let mut w = World::new(&quiet(1)).unwrap();
    w.join(0, 0.0);
    let mut buf = Vec::new();
    let h = w.sense(0, &mut buf);
    for _ in 0..25 {
        w.advance();
    }
    // The answer arrives at step 25, after its next tick (step 20) was due.
    w.submit(0, &answer(&h, [0.0; 3], 0.2)).unwrap();
    w.advance();
    assert_eq!(w.stats().late_ticks, 1);
    assert_eq!(w.next_step_of(0), Some(26));
}

#[test]
fn a_sensed_fix_is_the_true_state_plus_the_gps_error_process() {
    // The error process rebuilt independently from its law and its stream: the
    // stationary draw at t = 0, then one Euler–Maruyama step (Appendix B) per world step
    // with the next dims normals of the robot's own GPS stream. Every fix the world
    // hands out over 60 s is true state + that error, to the bit.
    let mut cfg = quiet(3);
    cfg.robot.gps_sigma = 0.005;
    cfg.robot.outer_noise = 0.2;
    cfg.seed = 9;
    let dims = cfg.dims();
    let p = GpsParams::from_sigma(cfg.robot.gps_sigma);
    let mut rng: Vec<SimRng> = (0..3).map(|i| stream(cfg.seed, Stream::Gps, i)).collect();
    let mut err: Vec<GpsError> = rng
        .iter_mut()
        .map(|r| stationary_gps_error(&p, dims, r))
        .collect();
    let mut w = World::new(&cfg).unwrap();
    for i in 0..3 {
        w.join(i, 0.0);
    }
    let (mut due, mut buf, mut checked) = (Vec::new(), Vec::new(), 0);
    while w.step() < 6000 {
        w.due_agents(&mut due);
        for &id in &due.clone() {
            let h = w.sense(id, &mut buf);
            let i = id as usize;
            let e = &err[i];
            assert_eq!(h.pos, arr(&(w.positions()[i] + e.pos)), "step {}", h.step);
            assert_eq!(h.vel, arr(&(w.velocities()[i] + e.vel)), "step {}", h.step);
            assert_ne!(e.pos, Vec3::zeros());
            checked += 1;
            w.submit(id, &answer(&h, [0.0; 3], h.t + 0.2)).unwrap();
        }
        w.advance();
        for (e, r) in err.iter_mut().zip(&mut rng) {
            let mut z = [0.0; 3];
            for x in z.iter_mut().take(dims) {
                *x = r.sample(StandardNormal);
            }
            gps_step(e, &p, cfg.clock.dt, &z, dims);
        }
    }
    assert_eq!(checked, 3 * 300);
}

// The world-side model choices (`init.velocity`, `radio.message_error`,
// `robot.gps_update`, `robot.gps_start`), each against its default.

/// Three robots 10 m apart on a line, noise as given, every one joined at t = 0.
fn three(f: impl FnOnce(&mut Config)) -> World {
    let mut c = quiet(3);
    f(&mut c);
    let mut w = World::new(&c).unwrap();
    for i in 0..3 {
        w.set_state(i, Vec3::new(10.0 * i as f64, 0.0, 0.0), Vec3::zeros());
        w.join(i, 0.0);
    }
    w
}

#[test]
fn at_rest_nobody_moves_until_commanded() {
    use swarm_model::config::InitVelocity;
    let at = |v: InitVelocity| {
        let mut c = quiet(4);
        c.init.velocity = v;
        World::new(&c).unwrap()
    };
    let (flock, mut rest) = (at(InitVelocity::Flock), at(InitVelocity::Rest));
    // Same seed: the same positions, only the velocities differ.
    assert_eq!(flock.positions(), rest.positions());
    assert!(flock
        .velocities()
        .iter()
        .all(|v| (v.norm() - 2.0).abs() < 1e-12));
    let start = rest.positions().to_vec();
    for _ in 0..5 {
        rest.advance();
    }
    assert!(rest.velocities().iter().all(|v| *v == Vec3::zeros()));
    assert!(rest.desired().iter().all(|v| *v == Vec3::zeros()));
    assert_eq!(rest.positions(), &start[..]);
}

#[test]
fn independent_errors_are_one_per_sender_seen_alike_by_all_and_not_its_own() {
    use swarm_model::config::MessageError;
    for independent in [false, true] {
        let mut w = three(|c| {
            c.robot.gps_sigma = 0.005;
            c.radio.delay = 0.0;
            if independent {
                c.radio.message_error = MessageError::Independent;
            }
        });
        let (mut m1, mut m2) = (Vec::new(), Vec::new());
        // Sensing 1 first puts every due robot's message on the air (zero delay).
        let h1 = w.sense(1, &mut m1);
        let h2 = w.sense(2, &mut m2);
        let h0 = w.sense(0, &mut Vec::new());
        let of0 = |m: &Vec<RadioMsg>| *m.iter().find(|m| m.sender == 0).unwrap();
        let (a, b) = (of0(&m1), of0(&m2));
        assert_eq!(
            (a.pos, a.vel),
            (b.pos, b.vel),
            "both observers see one message"
        );
        let own = (h0.pos, h0.vel);
        if independent {
            let e = w.gps_msg[0];
            assert_eq!(a.pos, arr(&(w.positions()[0] + e.pos)));
            assert_eq!(a.vel, arr(&(w.velocities()[0] + e.vel)));
            assert_ne!((a.pos, a.vel), own, "not the sender's own fix");
            assert_ne!(e, w.gps[0]);
            // Nor is robot 1's error robot 2's.
            assert_ne!(w.gps_msg[1], w.gps_msg[2]);
        } else {
            assert_eq!((a.pos, a.vel), own);
            assert!(w.gps_msg.is_empty());
        }
        let _ = (h1, h2);
    }
}

#[test]
fn an_independent_command_broadcast_carries_the_worlds_message_of_its_fix() {
    use swarm_model::config::MessageError;
    let mut w = three(|c| {
        c.robot.gps_sigma = 0.005;
        c.radio.delay = 0.5;
        c.radio.broadcast_at = BroadcastAt::Command;
        c.radio.message_error = MessageError::Independent;
    });
    let mut buf = Vec::new();
    let h = w.sense(0, &mut buf);
    let e = w.gps_msg[0];
    let want = (
        arr(&(w.positions()[0] + e.pos)),
        arr(&(w.velocities()[0] + e.vel)),
    );
    for id in 1..3 {
        let hi = w.sense(id, &mut buf);
        w.submit(id, &answer(&hi, [0.0; 3], 10.0)).unwrap();
    }
    // The agent broadcasts its own fix; the world replaces it.
    w.submit(0, &answer(&h, [0.0; 3], 10.0)).unwrap();
    for _ in 0..50 {
        w.advance();
    }
    let mut got = Vec::new();
    w.radio.take_inbox(1, &mut got);
    let m = got.iter().find(|m| m.sender == 0).unwrap();
    assert_eq!((m.pos, m.vel), want);
    assert_ne!((m.pos, m.vel), (h.pos, h.vel));
    assert_eq!(m.sent_at, 0.0);
}

#[test]
fn under_tick_the_gps_error_holds_between_fixes_and_moves_at_each() {
    use swarm_model::config::{GpsUpdate, MessageError};
    for tick in [false, true] {
        let mut w = three(|c| {
            c.robot.gps_sigma = 0.005;
            c.radio.message_error = MessageError::Independent;
            if tick {
                c.robot.gps_update = GpsUpdate::Tick;
            }
        });
        let mut buf = Vec::new();
        let mut seen = vec![(w.gps[0], w.gps_msg[0])];
        for _ in 0..45 {
            let mut due = Vec::new();
            w.due_agents(&mut due);
            for &id in &due {
                let h = w.sense(id, &mut buf);
                w.submit(id, &answer(&h, [0.0; 3], h.t + 0.2)).unwrap();
            }
            w.advance();
            seen.push((w.gps[0], w.gps_msg[0]));
        }
        // seen[k] is the error after step k − 1; fixes are at steps 0, 20, 40.
        for k in 1..seen.len() {
            let moved = seen[k] != seen[k - 1];
            let both = seen[k].0 != seen[k - 1].0 && seen[k].1 != seen[k - 1].1;
            let fix_in_step = (k - 1) % 20 == 0 && k > 1;
            if tick {
                assert_eq!(moved, fix_in_step, "after step {}", k - 1);
                assert!(!fix_in_step || both, "both processes move at a fix");
            } else {
                assert!(both, "every step moves both, after step {}", k - 1);
            }
        }
        if tick {
            // The fix at t = 0 found no time passed: the start held until t = 0.2 s.
            assert_eq!(seen[0], seen[20]);
            // At step 20 the error moved by one Euler step of 0.2 s from the start.
            let p = w.gps_p;
            let mut e = seen[0].0;
            let mut rng = stream(w.cfg.seed, Stream::Gps, 0);
            let _ = crate::sim::gps::stationary_gps_error(&p, 2, &mut rng);
            let z = [rng.sample(StandardNormal), rng.sample(StandardNormal), 0.0];
            gps_step(&mut e, &p, 0.2, &z, 2);
            assert_eq!(seen[21].0, e);
        }
    }
}

#[test]
fn a_zero_start_is_exactly_zero_and_the_stationary_one_is_not() {
    use swarm_model::config::{GpsStart, MessageError};
    for zero in [false, true] {
        let w = three(|c| {
            c.robot.gps_sigma = 0.005;
            c.radio.message_error = MessageError::Independent;
            if zero {
                c.robot.gps_start = GpsStart::Zero;
            }
        });
        let all_zero = w
            .gps
            .iter()
            .chain(&w.gps_msg)
            .all(|e| *e == crate::sim::gps::GpsError::default());
        assert_eq!(all_zero, zero);
        if !zero {
            assert!(w.gps.iter().chain(&w.gps_msg).all(|e| e.pos.x != 0.0));
        }
    }
}
