//! The baseline every lockstep figure of `swarm bench` is judged against: the raw iceoryx2
//! round trip of `swarm-pingpong` waited for three ways — cold (both sides block at once,
//! so an idle vCPU may halt into the hypervisor), warm (both poll, yielding, for 300 µs
//! before blocking, as the lockstep world waits for answers) and busy (poll, never block:
//! the floor) — each repeated, interleaved, with min / median / max of the runs' p50s;
//! interleaved with them, the same program's round trip over zenoh on loopback
//! (`--transport zenoh`: sense- and command-sized payloads), cold and warm, the baseline
//! of the rows with remote agents (absent in a build without the `remote` feature).
//! Also whether other swarm runs share the machine while the bench measures, from the
//! command lines of `/proc` ([`processes`], which the bench also finds its runs by).
//! Not for: the runs being judged (see the parent module).

use serde::Serialize;

/// How many times each way of waiting is measured (but in a smoke test).
pub const REPEATS: usize = 5;

/// The warm wait's polling time: the lockstep world's (`SWARM_SPIN_US` default).
const WARM_SPIN_US: u32 = 300;

/// Min / median / max of repeated measurements.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Spread {
    pub min: f64,
    pub median: f64,
    pub max: f64,
}

impl Spread {
    /// `None` for no values.
    pub fn of(mut v: Vec<f64>) -> Option<Spread> {
        if v.is_empty() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        let n = v.len();
        let median = if n % 2 == 1 {
            v[n / 2]
        } else {
            (v[n / 2 - 1] + v[n / 2]) / 2.0
        };
        Some(Spread {
            min: v[0],
            median,
            max: v[n - 1],
        })
    }
}

/// Round-trip p50s (µs) of the three ways of waiting, each over [`REPEATS`] runs.
#[derive(Debug, Clone, Serialize)]
pub struct Baseline {
    pub cold_us: Spread,
    pub warm_us: Spread,
    pub busy_us: Spread,
    /// Over zenoh on loopback, cold and warm (`None`: not measured, e.g. a build
    /// without the `remote` feature).
    pub zenoh_cold_us: Option<Spread>,
    pub zenoh_warm_us: Option<Spread>,
    pub warm_spin_us: u32,
    pub repeats: usize,
    pub iterations: u32,
}

/// One `swarm-pingpong` run (built next to this executable) with `wait` arguments;
/// its round-trip p50 (µs).
fn pingpong(iterations: u32, wait: &[String]) -> Option<f64> {
    let exe = std::env::current_exe()
        .ok()?
        .with_file_name("swarm-pingpong");
    let out = std::process::Command::new(&exe)
        .args(["--iterations", &iterations.to_string()])
        .args(wait)
        .output()
        .ok()?;
    if !out.status.success() {
        eprintln!(
            "swarm bench: {} failed: {}",
            exe.display(),
            String::from_utf8_lossy(&out.stderr)
        );
        return None;
    }
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).ok()?;
    v["round_trip_us"]["p50"].as_f64()
}

/// Measures the baseline (`None` if `swarm-pingpong` is missing or fails) and prints it;
/// with `zenoh`, the round trip over zenoh too (left out if it fails); each way
/// `repeats` times.
pub fn measure(iterations: u32, zenoh: bool, repeats: usize) -> Option<Baseline> {
    let warm = || vec!["--spin-us".to_string(), WARM_SPIN_US.to_string()];
    let over_zenoh = |mut w: Vec<String>| {
        w.extend(["--transport".to_string(), "zenoh".to_string()]);
        w
    };
    let ways: [Vec<String>; 5] = [
        vec![],
        warm(),
        vec!["--busy".into()],
        over_zenoh(vec![]),
        over_zenoh(warm()),
    ];
    let mut p50s: [Vec<f64>; 5] = Default::default();
    let mut zenoh_ok = zenoh;
    // Interleaved, so that a change of the machine's state hits every way alike.
    for _ in 0..repeats.max(1) {
        for (i, (way, v)) in ways.iter().zip(p50s.iter_mut()).enumerate() {
            if i < 3 {
                v.push(pingpong(iterations, way)?);
            } else if zenoh_ok {
                match pingpong(iterations, way) {
                    Some(p) => v.push(p),
                    None => zenoh_ok = false,
                }
            }
        }
    }
    let [cold, warm, busy, z_cold, z_warm] = p50s.map(Spread::of);
    let (cold, warm, busy) = (cold?, warm?, busy?);
    let (z_cold, z_warm) = if zenoh_ok {
        (z_cold, z_warm)
    } else {
        (None, None)
    };
    let b = Baseline {
        cold_us: cold,
        warm_us: warm,
        busy_us: busy,
        zenoh_cold_us: z_cold,
        zenoh_warm_us: z_warm,
        warm_spin_us: WARM_SPIN_US,
        repeats: repeats.max(1),
        iterations,
    };
    println!(
        "raw iceoryx2 round trip (swarm-pingpong, 64 B, p50 of {iterations} round trips; min / median / max of {} runs):",
        b.repeats
    );
    let row = |name: &str, s: Spread| {
        println!(
            "  {name:<32} {:>8.2} {:>8.2} {:>8.2} us",
            s.min, s.median, s.max
        )
    };
    row("cold (block at once)", cold);
    row(&format!("warm (poll {WARM_SPIN_US} us, then block)"), warm);
    row("busy (poll, never block)", busy);
    if let (Some(zc), Some(zw)) = (z_cold, z_warm) {
        println!(
            "zenoh round trip over loopback tcp (swarm-pingpong --transport zenoh, 112 B there, 144 B back; same runs), and its ratio to iceoryx2's (medians):"
        );
        row("cold (block at once)", zc);
        row(&format!("warm (poll {WARM_SPIN_US} us, then block)"), zw);
        println!(
            "  zenoh / iceoryx2: cold {:.1}x, warm {:.1}x",
            zc.median / cold.median,
            zw.median / warm.median
        );
    } else if zenoh {
        println!("zenoh round trip: swarm-pingpong --transport zenoh failed (a build without the `remote` feature?)");
    }
    Some(b)
}

/// The other swarm runs on this machine now: the pids of their world processes (any
/// namespace, any user of this machine's `/proc`), except the descendants of `me`.
pub fn other_runs(me: u32) -> Vec<u32> {
    processes()
        .filter(|(pid, args)| is_world(args) && !descends_from(*pid, me))
        .map(|(pid, _)| pid)
        .collect()
}

/// Every process of this machine's `/proc` with its command line, word by word.
pub fn processes() -> impl Iterator<Item = (u32, Vec<String>)> {
    std::fs::read_dir("/proc")
        .into_iter()
        .flatten()
        .flatten()
        .filter_map(|e| {
            let pid = e.file_name().to_str()?.parse::<u32>().ok()?;
            let raw = std::fs::read(e.path().join("cmdline")).ok()?;
            let args = raw
                .split(|b| *b == 0)
                .map(|a| String::from_utf8_lossy(a).into_owned())
                .collect();
            Some((pid, args))
        })
}

/// Whether a command line is a run's world process (`swarm world --run-dir …`, or the
/// thin `swarm-world` binary).
fn is_world(args: &[String]) -> bool {
    args.first().is_some_and(|a| {
        let name = a.rsplit('/').next().unwrap_or(a);
        (name == "swarm" && args.get(1).is_some_and(|r| r == "world")) || name == "swarm-world"
    }) && args.iter().any(|a| a == "--run-dir")
}

/// Whether `pid` is `ancestor` or one of its descendants.
fn descends_from(mut pid: u32, ancestor: u32) -> bool {
    for _ in 0..64 {
        if pid == ancestor {
            return true;
        }
        if pid <= 1 {
            return false;
        }
        let Ok(stat) = std::fs::read_to_string(format!("/proc/{pid}/stat")) else {
            return false;
        };
        // The fields after the command name, which is in parentheses and may hold spaces.
        let Some(rest) = stat.rsplit_once(')').map(|(_, r)| r) else {
            return false;
        };
        match rest.split_whitespace().nth(1).and_then(|p| p.parse().ok()) {
            Some(ppid) => pid = ppid,
            None => return false,
        }
    }
    false
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spread_by_hand() {
        let s = Spread::of(vec![5.0, 1.0, 3.0]).unwrap();
        assert_eq!((s.min, s.median, s.max), (1.0, 3.0, 5.0));
        let s = Spread::of(vec![4.0, 1.0, 2.0, 8.0]).unwrap();
        assert_eq!((s.min, s.median, s.max), (1.0, 3.0, 8.0));
        assert!(Spread::of(vec![]).is_none());
    }

    #[test]
    fn this_process_descends_from_itself_and_its_parent_not_from_a_child() {
        let me = std::process::id();
        assert!(descends_from(me, me));
        assert!(descends_from(me, std::os::unix::process::parent_id()));
        let mut child = std::process::Command::new("sleep")
            .arg("5")
            .spawn()
            .unwrap();
        assert!(descends_from(child.id(), me));
        assert!(!descends_from(me, child.id()));
        let _ = child.kill();
        let _ = child.wait();
    }

    #[test]
    fn world_command_lines_are_told_from_others() {
        let v = |a: &[&str]| a.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        assert!(is_world(&v(&[
            "/x/target/release/swarm",
            "world",
            "--run-dir",
            "/r",
            "--run-id",
            "sw1x2"
        ])));
        assert!(is_world(&v(&["swarm-world", "--run-dir", "/r"])));
        assert!(!is_world(&v(&["/x/swarm", "agent", "--run-dir", "/r"])));
        assert!(!is_world(&v(&["/x/swarm", "run", "--out", "world"])));
        assert!(!is_world(&v(&["/x/notswarm", "world", "--run-dir", "/r"])));
        assert!(!is_world(&v(&[])));
    }
}
