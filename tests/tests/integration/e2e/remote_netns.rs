//! End-to-end tests of agents on a real second host: two network namespaces joined by a
//! veth pair (`swarm_e2e::netns`), the world, its bridge and its local agents in A
//! (listening on A's address only), the remote agents in B. The pair itself is checked
//! first (it carries traffic, it is removed when dropped, also by a test that panics);
//! then a run whose link is cut mid-run for longer than `clock.agent_timeout`: every
//! robot of the cut side goes on failsafe, no local one does, the world runs on, the
//! remote agents fly again once the link is back, and nothing is left (processes,
//! shared memory, namespaces). Need root; `SWARM_SKIP_NETNS=1` skips them where
//! namespaces cannot be made.

use std::path::Path;
use std::process::Child;
use std::time::{Duration, Instant};
use swarm_e2e::netns::{NetnsPair, Side};
use swarm_e2e::process::{assert_no_process_of, leftovers_of, wait_or_kill};
use swarm_e2e::remote::RemoteRun;
use swarm_e2e::run::{poll, scratch, wait_until_joined};
use swarm_e2e::serial::serial;

#[test]
fn the_namespace_pair_carries_traffic_between_its_sides_only_and_is_removed_even_by_a_panic() {
    let _g = serial();
    let Some(net) = NetnsPair::create() else {
        return;
    };
    let names = net.names();
    assert!(names.iter().all(|n| NetnsPair::exists(n)), "{names:?}");
    // A listener on A's address is reached from B, and not from this host.
    let listener = net.within(Side::A, || {
        std::net::TcpListener::bind((net.addr(Side::A), 0)).unwrap()
    });
    let to = listener.local_addr().unwrap();
    let connect = || std::net::TcpStream::connect_timeout(&to, Duration::from_millis(500));
    assert!(net.within(Side::B, connect).is_ok());
    assert!(connect().is_err(), "{to} is reachable from the host");
    // Cut, B cannot reach it; back up, it can.
    net.link_down();
    assert!(
        net.within(Side::B, connect).is_err(),
        "reached {to} over a cut link"
    );
    net.link_up();
    assert!(net.within(Side::B, connect).is_ok());
    // A process in a namespace, and a test that panics: both namespaces go.
    let mut sleeper = net.command(Side::B, "sleep").arg("600").spawn().unwrap();
    poll(
        Duration::from_secs(10),
        || "the sleeper is not in B".into(),
        || net.pids(Side::B).contains(&sleeper.id()).then_some(()),
    );
    let panicked = std::panic::catch_unwind(std::panic::AssertUnwindSafe(move || {
        let _net = net;
        panic!("a test that fails with the pair in hand");
    }));
    assert!(panicked.is_err());
    assert!(
        names.iter().all(|n| !NetnsPair::exists(n)),
        "{names:?} left"
    );
    // The pair's drop killed what ran in it.
    let status = wait_or_kill(&mut sleeper, Duration::from_secs(10));
    assert!(!status.success(), "{status:?}");
}

/// How long the link stays down: longer than `clock.agent_timeout` (1 s).
const CUT: Duration = Duration::from_secs(4);

#[test]
fn a_partition_in_realtime_puts_the_cut_side_on_failsafe_the_world_runs_on_and_the_agents_fly_again(
) {
    partition("realtime");
}

#[test]
fn a_partition_in_free_mode_puts_the_cut_side_on_failsafe_the_world_runs_on_and_the_agents_fly_again(
) {
    partition("free");
}

/// A 14 s run (at 1×) of 4 agents, 2 and 3 remote in B, in `mode`; the link is cut for
/// [`CUT`] a second after every agent joined.
fn partition(mode: &str) {
    let _g = serial();
    let Some(net) = NetnsPair::create() else {
        return;
    };
    let tmp = scratch();
    let t = tmp.path();
    // Nothing else listens in A: any port will do.
    let endpoint = net.endpoint(Side::A, 7447);
    let args = [
        "run",
        "-q",
        "--mode",
        mode,
        "--agents",
        "4",
        "--duration",
        "14",
        "--seed",
        "5",
        "--out",
        "np",
        "--remote",
        "2-3",
        "--listen",
        &endpoint,
    ];
    let remote = [2u32, 3];
    let local = [0u32, 1];
    let mut run = net.within(Side::A, || RemoteRun::start(t, &args, &[]));
    let agents: Vec<Child> = net.within(Side::B, || {
        remote.iter().map(|&id| run.start_agent(id, None)).collect()
    });
    let dir = t.join("np");
    wait_until_joined(&dir);
    std::thread::sleep(Duration::from_secs(1));
    let before = events(&dir);
    assert!(!before.contains("timed out"), "{before}");

    net.link_down();
    let cut = Instant::now();
    std::thread::sleep(CUT);
    let during = events(&dir);
    net.link_up();
    let up = Instant::now();
    eprintln!("link down {:?}", up - cut);
    let in_cut = &during[before.len()..];
    for id in remote {
        assert!(
            in_cut.contains(&format!("agent {id} timed out: robot on failsafe hover")),
            "remote agent {id} did not go on failsafe during the cut:\n{during}"
        );
    }
    // Back in flight: each remote agent said hello again and the world took it.
    let after = poll(
        Duration::from_secs(30),
        || {
            format!(
                "the remote agents did not rejoin after the link came back:\n{}",
                events(&dir)
            )
        },
        || {
            let ev = events(&dir);
            remote
                .iter()
                .all(|id| {
                    ev[during.len()..].contains(&format!("agent {id} rejoined: robot flies on"))
                })
                .then_some(ev)
        },
    );
    eprintln!("rejoined {:?} after the link came back", up.elapsed());
    let status = wait_or_kill(&mut run.child, Duration::from_secs(120));
    assert!(status.success(), "{status:?}: {}", run.stderr());
    assert!(
        run.stderr().contains("beyond this machine, without TLS"),
        "listening on a non-loopback tcp endpoint is warned about: {}",
        run.stderr()
    );
    for (id, a) in remote.iter().zip(agents) {
        let out = a.wait_with_output().unwrap();
        assert_eq!(
            out.status.code(),
            Some(0),
            "remote agent {id}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let all = events(&dir);
    assert!(all.contains("run completed"), "{all}");
    for id in local {
        assert!(
            !all.contains(&format!("agent {id} timed out")),
            "local agent {id} went on failsafe:\n{all}"
        );
    }
    // No rejoin was taken while the link was down.
    assert!(!in_cut.contains("rejoined"), "{during}");
    assert!(after.len() >= during.len());

    // Nothing left: no process of the run on either side, no shared memory, no
    // namespace.
    assert_no_process_of(
        &dir.display().to_string(),
        Instant::now() + Duration::from_secs(10),
    );
    assert_eq!(leftovers_of(run.child.id()), Vec::<String>::new());
    for side in [Side::A, Side::B] {
        assert_eq!(net.pids(side), Vec::<u32>::new(), "left in {side:?}");
    }
    let names = net.names();
    drop(net);
    assert!(
        names.iter().all(|n| !NetnsPair::exists(n)),
        "{names:?} left"
    );
}

/// The run's events.log so far.
fn events(dir: &Path) -> String {
    std::fs::read_to_string(dir.join("events.log")).unwrap_or_default()
}
