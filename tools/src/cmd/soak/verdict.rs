//! The verdict of a soak (`soak.json`): each threshold judged from the faults and the
//! health samples: the world never crashed (or recovered as planned), every fault
//! recovered within 2 s, memory did not grow after the warm-up, nothing was left
//! behind.
//! Not for: taking the samples (see `probe`) or injecting the faults (see `faults`).

use super::faults::{Faults, Kill, Stall};
use serde::Serialize;
use swarm_launch::Sample;

/// The limit of the recovery thresholds (s).
pub const RECOVERY_LIMIT_S: f64 = 2.0;
/// The limit of the memory threshold (%).
pub const RSS_GROWTH_LIMIT_PCT: f64 = 5.0;
/// Growth of the world's private memory below this (kB) passes whatever its percentage:
/// after its first few dozen agent restarts the world's heap takes one step of about
/// 1 MB and stays flat after (docs/RELIABILITY.md), which is more than 5 % of a small
/// world's heap but no leak. A leak shows as growth beyond this within a soak.
pub const WORLD_PRIVATE_SLACK_KB: u64 = 2048;

/// One threshold of the verdict.
#[derive(Debug, Clone, Serialize)]
pub struct Threshold {
    pub name: &'static str,
    pub pass: bool,
    pub detail: String,
}

/// Growth (%) of a memory figure `of` from just after warm-up to the end: the medians
/// of the first and of the last three samples after `warmup_s`, taken only from samples
/// with every agent running (a killed agent's successor starts small). Returns the
/// growth, the baseline and the final value; `None` with fewer than two samples.
pub(super) fn growth_pct(
    samples: &[Sample],
    warmup_s: f64,
    of: fn(&Sample) -> u64,
) -> Option<(f64, u64, u64)> {
    let full = samples.iter().map(|s| s.agents_running).max().unwrap_or(0);
    let after: Vec<u64> = samples
        .iter()
        .filter(|s| s.wall_s >= warmup_s && s.agents_running == full)
        .map(of)
        .collect();
    if after.len() < 2 {
        return None;
    }
    let k = (after.len() / 2).clamp(1, 3);
    let median = |v: &[u64]| {
        let mut v = v.to_vec();
        v.sort_unstable();
        v[v.len() / 2]
    };
    let base = median(&after[..k]);
    let last = median(&after[after.len() - k..]);
    let pct = if base == 0 {
        0.0
    } else {
        (last as f64 - base as f64) / base as f64 * 100.0
    };
    Some((pct, base, last))
}

/// `soak.json`.
#[derive(Debug, Clone, Serialize)]
pub(super) struct Verdict {
    pub pass: bool,
    /// "completed", "world killed: stopped", "world died", "failed", "interrupted".
    pub status: String,
    pub message: Option<String>,
    pub agents: u32,
    pub wall_s: f64,
    pub warmup_s: f64,
    pub samples: usize,
    pub hog: bool,
    pub thresholds: Vec<Threshold>,
    pub kills: Vec<Kill>,
    pub stalls: Vec<Stall>,
    pub world_killed_at_s: Option<f64>,
    pub world_recovered_after_s: Option<f64>,
    pub leftover_shm_entries: Vec<String>,
    pub leftover_processes: Vec<u32>,
}

/// How the run of a soak ended, as its verdict judges it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(super) enum RunEnd {
    /// It ran to its end.
    Completed,
    /// Ctrl-C or SIGTERM stopped it.
    Interrupted,
    /// It failed: the error as the user saw it, which soak.json records.
    Failed(String),
}

impl RunEnd {
    /// The `message` of soak.json: none, `"interrupted"`, or the error.
    pub(super) fn message(&self) -> Option<String> {
        match self {
            RunEnd::Completed => None,
            RunEnd::Interrupted => Some("interrupted".to_string()),
            RunEnd::Failed(e) => Some(e.clone()),
        }
    }
}

/// Judges a finished soak from its faults and samples, how its run ended, whether the
/// agents exited by themselves after a killed world, and what the run left behind.
pub(super) fn judge(
    faults: &Faults,
    samples: &[Sample],
    outcome: &RunEnd,
    warmup_s: f64,
    agents_exited_alone: Option<bool>,
    leftover_shm: Vec<String>,
    leftover_procs: Vec<u32>,
) -> Vec<Threshold> {
    let mut t = vec![world_never_crashed(faults, outcome, agents_exited_alone)];
    t.push(recovery(
        "killed_agents_flying_within_2s",
        "killed agents",
        faults.kills.iter().map(|k| k.recovered_after_s).collect(),
    ));
    t.push(recovery(
        "stalled_agents_flying_within_2s_of_sigcont",
        "stalled agents",
        faults.stalls.iter().map(|s| s.recovered_after_s).collect(),
    ));
    t.extend(memory(faults, samples, warmup_s));
    t.push(Threshold {
        name: "nothing_left_after_the_end",
        pass: leftover_shm.is_empty() && leftover_procs.is_empty(),
        detail: format!(
            "{} shared-memory entries and {} processes of the run left",
            leftover_shm.len(),
            leftover_procs.len()
        ),
    });
    t
}

/// Whether the world ran to the end, or, killed on purpose, was restarted (or stopped
/// the run with every agent exiting by itself).
fn world_never_crashed(
    faults: &Faults,
    outcome: &RunEnd,
    agents_exited_alone: Option<bool>,
) -> Threshold {
    let world_detail = match (&faults.world_killed_at, outcome) {
        (None, RunEnd::Completed) => (true, "the world ran to the end".to_string()),
        (None, RunEnd::Interrupted) => (
            false,
            "interrupted (Ctrl-C or SIGTERM) before the end: the soak is incomplete".to_string(),
        ),
        (None, RunEnd::Failed(e)) => (false, format!("the run failed: {e}")),
        (Some(at), RunEnd::Completed) => match faults.world_recovered_after_s {
            Some(after) => (
                true,
                format!(
                    "the world was killed on purpose at {at:.1} s and restarted from its resume point; flying again after {after:.2} s"
                ),
            ),
            None => (
                false,
                format!("the world was killed on purpose at {at:.1} s, yet the run went on without a restart"),
            ),
        },
        (Some(at), r) => {
            let alone = agents_exited_alone.unwrap_or(false);
            (
                alone && *r != RunEnd::Completed,
                format!(
                    "the world was killed on purpose at {at:.1} s; the supervisor stopped the run{}",
                    if alone {
                        " and every agent exited by itself"
                    } else {
                        ", but agents had to be stopped by the supervisor"
                    }
                ),
            )
        }
    };
    Threshold {
        name: "world_never_crashed",
        pass: world_detail.0,
        detail: world_detail.1,
    }
}

/// A recovery threshold: every fault of `items` (`None`: never recovered) flying
/// again within [`RECOVERY_LIMIT_S`].
fn recovery(name: &'static str, what: &str, items: Vec<Option<f64>>) -> Threshold {
    let total = items.len();
    let back: Vec<f64> = items.iter().flatten().copied().collect();
    let late = back.iter().filter(|&&s| s > RECOVERY_LIMIT_S).count();
    let max = back.iter().copied().fold(0.0, f64::max);
    Threshold {
        name,
        pass: back.len() == total && late == 0,
        detail: format!(
            "{} of {total} {what} flying again, {late} later than {RECOVERY_LIMIT_S} s; slowest {max:.3} s",
            back.len()
        ),
    }
}

/// The memory thresholds: total RSS, and the world's private RSS (with its slack),
/// grown less than [`RSS_GROWTH_LIMIT_PCT`] after the warm-up.
fn memory(faults: &Faults, samples: &[Sample], warmup_s: f64) -> Vec<Threshold> {
    let mut t = Vec::new();
    let memory = [
        (
            "rss_growth_after_warmup_below_5pct",
            "total RSS (world, supervisor, agents)",
            Sample::rss_total_kb as fn(&Sample) -> u64,
        ),
        (
            "world_private_rss_growth_after_warmup_below_5pct_or_2mb",
            "the world's private RSS",
            |s: &Sample| s.rss_world_anon_kb,
        ),
    ];
    for (k, (name, what, of)) in memory.into_iter().enumerate() {
        let slack = if k == 1 { WORLD_PRIVATE_SLACK_KB } else { 0 };
        t.push(match growth_pct(samples, warmup_s, of) {
            Some((pct, base, last)) => Threshold {
                name,
                pass: pct < RSS_GROWTH_LIMIT_PCT || last < base + slack,
                detail: format!(
                    "{what}: {:.1} MB after warm-up, {:.1} MB at the end: {pct:+.2} % (limit {RSS_GROWTH_LIMIT_PCT} %{})",
                    base as f64 / 1024.0,
                    last as f64 / 1024.0,
                    if slack > 0 {
                        format!(" or {} MB", slack / 1024)
                    } else {
                        String::new()
                    }
                ),
            },
            None => Threshold {
                name,
                pass: faults.world_killed_at.is_some(),
                detail: format!(
                    "fewer than two samples after the warm-up of {warmup_s:.0} s: not judged{}",
                    if faults.world_killed_at.is_some() {
                        " (the run was stopped early on purpose)"
                    } else {
                        "; use a longer --duration or a shorter --sample"
                    }
                ),
            },
        });
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cmd::soak::args::SoakArgs;
    use crate::config_args::ConfigArgs;
    use swarm_model::Config;
    use swarm_world::{Health, Pacing};

    fn sample(wall_s: f64, rss: u64) -> Sample {
        Sample {
            wall_s,
            rss_world_kb: rss,
            rss_world_anon_kb: rss / 2,
            rss_world_shmem_kb: 0,
            rss_supervisor_kb: 0,
            rss_agents_sum_kb: 0,
            rss_agents_max_kb: 0,
            fds: 0,
            shm_bytes: 0,
            shm_files: 0,
            agents_running: 0,
            restarts: 0,
            late_tick_rate: 0.0,
            health: Health {
                t: wall_s,
                world: Default::default(),
                radio: Default::default(),
                collisions: 0,
                latency_us: None,
                pacing: Pacing::default(),
                active: 0,
            },
        }
    }

    #[test]
    fn rss_growth_compares_medians_after_warmup() {
        // Warm-up samples (10 and 20 s) are ignored; then 100,101,99 ... 104,106,105.
        let s: Vec<Sample> = [(10.0, 10), (20.0, 50), (30.0, 100), (40.0, 101), (50.0, 99)]
            .into_iter()
            .chain([(60.0, 104), (70.0, 106), (80.0, 105)])
            .map(|(t, r)| sample(t, r))
            .collect();
        let (pct, base, last) = growth_pct(&s, 25.0, Sample::rss_total_kb).unwrap();
        assert_eq!((base, last), (100, 105));
        assert!((pct - 5.0).abs() < 1e-12);
        assert!(growth_pct(&s[..3], 25.0, Sample::rss_total_kb).is_none());
        // The world's private memory is judged on its own (half of rss_world here).
        let (pct, base, _) = growth_pct(&s, 25.0, |s| s.rss_world_anon_kb).unwrap();
        assert_eq!(base, 50);
        assert!((pct - 4.0).abs() < 1e-12, "{pct}");
        // Shrinking memory is negative growth.
        let s: Vec<Sample> = [(1.0, 200), (2.0, 100)].map(|(t, r)| sample(t, r)).to_vec();
        assert_eq!(growth_pct(&s, 0.0, Sample::rss_total_kb).unwrap().0, -50.0);
        // Samples with an agent missing (just killed) are left out.
        let mut s: Vec<Sample> = [(1.0, 100), (2.0, 80), (3.0, 100)]
            .map(|(t, r)| sample(t, r))
            .to_vec();
        for x in &mut s {
            x.agents_running = 10;
        }
        s[1].agents_running = 9;
        s[1].rss_world_kb = 1;
        assert_eq!(growth_pct(&s, 0.0, Sample::rss_total_kb).unwrap().0, 0.0);
    }

    /// What `judge` sees of a soak: its faults (a kill every 5 s) and its samples.
    struct Judged {
        faults: Faults,
        samples: Vec<Sample>,
    }

    fn judged() -> Judged {
        let args = SoakArgs {
            cfg: ConfigArgs::default(),
            sample: 1.0,
            kill_every: Some(5.0),
            stall_every: None,
            stall_for: 3.0,
            hog: false,
            world_kill_at: None,
            world_restart: false,
            warmup: None,
            agent_cmd: Vec::new(),
            out: None,
            quiet: true,
        };
        Judged {
            faults: Faults::new(&args, &Config::default()),
            samples: Vec::new(),
        }
    }

    fn verdict(s: &Judged, name: &str) -> Threshold {
        judge(
            &s.faults,
            &s.samples,
            &RunEnd::Completed,
            0.0,
            None,
            vec![],
            vec![],
        )
        .into_iter()
        .find(|t| t.name == name)
        .unwrap()
    }

    #[test]
    fn the_verdict_judges_each_threshold() {
        let mut s = judged();
        let kill = |r: Option<f64>| Kill {
            agent: 1,
            at_s: 5.0,
            recovered_after_s: r,
        };
        s.faults.kills = vec![kill(Some(0.3)), kill(Some(1.9))];
        assert!(verdict(&s, "killed_agents_flying_within_2s").pass);
        s.faults.kills.push(kill(Some(2.1)));
        let t = verdict(&s, "killed_agents_flying_within_2s");
        assert!(
            !t.pass && t.detail.contains("1 later than 2 s"),
            "{}",
            t.detail
        );
        s.faults.kills = vec![kill(None)];
        assert!(!verdict(&s, "killed_agents_flying_within_2s").pass);
        // The world's private heap: a 1 MB step on 8 MB passes, 3 MB does not.
        let private = "world_private_rss_growth_after_warmup_below_5pct_or_2mb";
        let mut at = |anon: [u64; 4]| {
            s.samples = anon
                .iter()
                .enumerate()
                .map(|(k, &a)| {
                    let mut x = sample(k as f64, 100_000);
                    x.rss_world_anon_kb = a;
                    x
                })
                .collect();
            verdict(&s, private).pass
        };
        assert!(at([8192, 8192, 9216, 9216]));
        assert!(!at([8192, 8192, 11264, 11264]));
        // A large world: 5 % counts, not the slack.
        assert!(at([100_000, 100_000, 104_000, 104_000]));
        assert!(!at([100_000, 100_000, 106_000, 106_000]));
        // Leftovers fail the last threshold.
        let t = judge(
            &s.faults,
            &s.samples,
            &RunEnd::Completed,
            0.0,
            None,
            vec!["/dev/shm/x".into()],
            vec![],
        );
        assert!(
            !t.iter()
                .find(|t| t.name == "nothing_left_after_the_end")
                .unwrap()
                .pass
        );
        // An unplanned world death fails the first.
        let t = judge(
            &s.faults,
            &s.samples,
            &RunEnd::Failed("the world process died".into()),
            0.0,
            None,
            vec![],
            vec![],
        );
        assert!(
            !t[0].pass && t[0].detail.contains("died"),
            "{}",
            t[0].detail
        );
    }
}
