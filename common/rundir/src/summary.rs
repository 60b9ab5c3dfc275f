//! `summary.json`: the figures and counters of one run, written once at its end and read
//! back by sweeps, benches and tests through the same struct, and the list of the
//! summary metrics that sweeps tabulate and plot ([`METRICS`]), once.
//! Not for: computing the figures (the world and its recorder do) or the lines printed
//! at the end of a run (the `swarm` command prints them).

use crate::error::RunDirError;
use crate::files;
use serde::{Deserialize, Serialize};
use std::path::Path;
use swarm_model::aoi::AgeStats;

/// Percentiles of a distribution: sense-to-command latency (µs, wall clock) and, in
/// [`FreeTiming`], the units its field names say.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Latency {
    pub p50: f64,
    pub p99: f64,
    pub max: f64,
}

/// What a free-mode run (`clock.mode = "free"`) measured, agents and world together.
/// `late_ticks` and `agent_ticks` of the summary count free mode's ticks: a tick is late
/// when its command had not taken effect by the agent's next nominal tick (superseded,
/// or taken after it) or the agent skipped it (its timer woke it too late).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FreeTiming {
    /// The agents' timer lateness: actual minus nominal wake instant (wall µs).
    pub timer_late_us: Option<Latency>,
    /// The agents' wake-to-send time (wall µs).
    pub compute_us: Option<Latency>,
    /// A command's age when it took effect: the world step's time minus the agent's tick
    /// time (simulated s).
    pub command_age_s: Option<Latency>,
    /// The age of the fix a command was computed from: tick time minus fix time
    /// (simulated s).
    pub fix_age_s: Option<Latency>,
    /// Valid commands the agents sent (one per tick served); those a full command
    /// buffer dropped while the world was stopped are counted from the gaps in their
    /// sequence numbers, as superseded.
    pub commands: u64,
    /// Commands replaced by a newer one of their agent before they took effect.
    pub superseded: u64,
    /// Ticks the agents skipped because their timers woke them too late.
    pub skipped_ticks: u64,
}

/// How well a realtime world kept to its clock.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Pacing {
    /// Steps that began more than one step duration after their wall-clock start.
    pub behind_steps: u64,
    /// The largest delay of a step's start behind the wall clock (s).
    pub max_lag_s: f64,
}

/// Radio message counts: `sent` counts copies addressed to agents in range.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Messages {
    pub sent: u64,
    pub delivered: u64,
    pub lost: u64,
}

/// The order parameters of Vásárhelyi et al. 2018 (docs/DESIGN.md §7), means over
/// the recorded rows with `t >= steady_after` unless said otherwise; null without
/// such a row. Clusters are the connected components of the graph linking agents at
/// most `radio.range` apart; the arena is the square (cube) of side
/// `flocking.arena_size` centred on the origin.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ConfinedMeans {
    /// Velocity correlation of the pairs within a common cluster (null if no row had
    /// one). Over all pairs it is `psi_scal_mean`.
    #[serde(default)]
    pub vel_corr_cluster_mean: Option<f64>,
    /// Size of the largest cluster as a fraction of N.
    #[serde(default)]
    pub largest_cluster_frac_mean: Option<f64>,
    /// Fraction of the agents alone in their cluster.
    #[serde(default)]
    pub isolated_frac_mean: Option<f64>,
    /// Fraction of the agents outside the arena (of agents × time).
    #[serde(default)]
    pub outside_frac_mean: Option<f64>,
    /// Fraction of the agents outside the arena at one steady row at least.
    #[serde(default)]
    pub outside_ever_frac: Option<f64>,
    /// Distance outside the arena (m): the mean over the agents outside, averaged over
    /// the rows with an agent outside (0 if none was).
    #[serde(default)]
    pub outside_dist_mean: Option<f64>,
    /// The largest distance outside the arena (m) at a steady row (0 if none).
    #[serde(default)]
    pub outside_dist_max: Option<f64>,
    /// Fraction of the N(N−1)/2 pairs closer than `metrics.collision_distance`.
    #[serde(default)]
    pub collision_ratio_mean: Option<f64>,
    /// The minimum pair distance of a row, averaged (m).
    #[serde(default)]
    pub min_dist_mean: Option<f64>,
}

/// What the world's recorder measured for `summary.json`, filled row by row as it
/// records and handed over whole: [`Summary`] embeds its two parts where their keys are
/// written (`order` after `seed`, `more` after `world_restarts`) and its `rows` as
/// `records`. The world process sends it to the supervisor in its report and a resume
/// point keeps it, as one object: `rows`, then the keys of both parts.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct RecordStats {
    /// Rows recorded (one per recorded instant, as in `metrics.csv`).
    pub rows: u64,
    #[serde(flatten)]
    pub order: OrderMeans,
    #[serde(flatten)]
    pub more: MoreMeans,
}

/// The steady-state means of the paper's order parameters and the smallest distance of
/// the run: the first figures of `summary.json`, null without a recorded row at `t >=
/// steady_after` (the minimum: without a recorded pair of agents).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct OrderMeans {
    /// ψ_scal averaged over the recorded rows with `t >= steady_after`.
    pub psi_scal_mean: Option<f64>,
    /// ψ_vel (m/s), averaged likewise.
    pub psi_vel_mean: Option<f64>,
    /// The mean nearest-neighbour distance (m), averaged likewise.
    pub mean_nn_dist_mean: Option<f64>,
    /// The smallest pair distance (m) over every recorded row of the run.
    pub min_dist_min: Option<f64>,
}

/// The recorder's other figures, written after the counters: target tracking, the age
/// of information and the order parameters of Vásárhelyi et al. 2018.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct MoreMeans {
    /// First recorded time at which every agent was within 2 r_CoM of the target.
    pub target_reached_s: Option<f64>,
    /// Means over the flocking state of target tracking: `steady_after <= t <
    /// target_reached_s` (to the end if the target is never reached; null if the flock
    /// starts there, as in the hover scenario).
    #[serde(default)]
    pub psi_scal_flocking_mean: Option<f64>,
    #[serde(default)]
    pub psi_vel_flocking_mean: Option<f64>,
    /// Age of the radio information the committed commands were computed from: effect
    /// time minus emission time, per sender the newest message of each sense sample
    /// (`aoi.csv` holds the histogram), up to the last recorded instant. Null if no
    /// message was heard.
    #[serde(default)]
    pub age_of_information_s: Option<AgeStats>,
    /// The order parameters of Vásárhelyi et al. 2018, each a key of its own (see
    /// [`ConfinedMeans`]).
    #[serde(flatten)]
    pub confined: ConfinedMeans,
}

/// Everything `summary.json` holds, in the order it is written. Keys that were added
/// after the first version read as their default when a run of an older version lacks
/// them, so that a sweep can go on in a directory an older build began.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// "completed" or "interrupted".
    pub status: String,
    /// "in-process", "lockstep" or "realtime".
    pub engine: String,
    pub scenario: String,
    pub agents: u32,
    pub seed: u64,
    /// The recorder's steady-state means (see [`RecordStats`]).
    #[serde(flatten)]
    pub order: OrderMeans,
    pub collisions: u64,
    pub agent_ticks: u64,
    pub late_ticks: u64,
    pub latency_us: Option<Latency>,
    /// Realtime only: steps that began after their wall-clock deadline, and the worst lag.
    #[serde(default)]
    pub pacing: Option<Pacing>,
    pub messages: Messages,
    pub rejected_commands: u64,
    pub restarts: u64,
    /// World processes restarted from a resume point (`--world-restart`).
    #[serde(default)]
    pub world_restarts: u32,
    /// The recorder's other figures (see [`RecordStats`]).
    #[serde(flatten)]
    pub more: MoreMeans,
    #[serde(default)]
    pub steady_after: f64,
    /// The recorder's `rows`.
    #[serde(default)]
    pub records: u64,
    pub sim_s: f64,
    pub wall_s: f64,
    pub speedup: f64,
    /// Free mode only (absent otherwise).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub free: Option<FreeTiming>,
    /// Which build of swarm wrote this, how it was called, when and where (absent in
    /// files written before it existed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub provenance: Option<crate::provenance::Provenance>,
    /// Runs with agents on other machines only (absent otherwise): their links'
    /// figures (see [`crate::remote`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub remote: Option<crate::remote::Remote>,
}

/// A summary metric that sweeps tabulate (`sweep.csv`, `sweep-summary.csv`) and plot,
/// with the accessor that reads it from a [`Summary`]: an entry cannot lack one.
#[derive(Debug, Clone, Copy)]
pub struct Metric {
    /// Column name in the sweep files, figure name `<key>.png`.
    pub key: &'static str,
    /// Axis label of its figure.
    pub label: &'static str,
    /// Its value in a run's summary (`None` where the run has none).
    pub value: fn(&Summary) -> Option<f64>,
}

impl Metric {
    /// This metric's value for the run `s` summarises.
    pub fn of(&self, s: &Summary) -> Option<f64> {
        (self.value)(s)
    }
}

/// The summary metrics of a sweep, in column order (new ones are appended, so that
/// readers of the older columns keep working).
pub const METRICS: [Metric; 19] = [
    Metric {
        key: "psi_scal_mean",
        label: "ψ_scal, time average",
        value: |s| s.order.psi_scal_mean,
    },
    Metric {
        key: "psi_vel_mean",
        label: "ψ_vel, time average (m/s)",
        value: |s| s.order.psi_vel_mean,
    },
    Metric {
        key: "mean_nn_dist_mean",
        label: "mean nearest-neighbour distance, time average (m)",
        value: |s| s.order.mean_nn_dist_mean,
    },
    Metric {
        key: "min_dist_min",
        label: "minimum distance over the run (m)",
        value: |s| s.order.min_dist_min,
    },
    Metric {
        key: "collisions",
        label: "collisions (count)",
        value: |s| Some(s.collisions as f64),
    },
    Metric {
        key: "target_reached_s",
        label: "time to reach the target (s)",
        value: |s| s.more.target_reached_s,
    },
    Metric {
        key: "psi_scal_flocking_mean",
        label: "ψ_scal, average over the flocking state",
        value: |s| s.more.psi_scal_flocking_mean,
    },
    Metric {
        key: "psi_vel_flocking_mean",
        label: "ψ_vel, average over the flocking state (m/s)",
        value: |s| s.more.psi_vel_flocking_mean,
    },
    Metric {
        key: "aoi_mean_s",
        label: "age of information, mean (s)",
        value: |s| s.more.age_of_information_s.map(|a| a.mean),
    },
    Metric {
        key: "aoi_p99_s",
        label: "age of information, 99th percentile (s)",
        value: |s| s.more.age_of_information_s.map(|a| a.p99),
    },
    Metric {
        key: "vel_corr_cluster_mean",
        label: "velocity correlation within clusters, time average",
        value: |s| s.more.confined.vel_corr_cluster_mean,
    },
    Metric {
        key: "largest_cluster_frac_mean",
        label: "largest cluster / N, time average",
        value: |s| s.more.confined.largest_cluster_frac_mean,
    },
    Metric {
        key: "isolated_frac_mean",
        label: "isolated agents / N, time average",
        value: |s| s.more.confined.isolated_frac_mean,
    },
    Metric {
        key: "outside_frac_mean",
        label: "agents outside the arena / N, time average",
        value: |s| s.more.confined.outside_frac_mean,
    },
    Metric {
        key: "outside_ever_frac",
        label: "agents ever outside the arena / N",
        value: |s| s.more.confined.outside_ever_frac,
    },
    Metric {
        key: "outside_dist_mean",
        label: "distance outside the arena, mean (m)",
        value: |s| s.more.confined.outside_dist_mean,
    },
    Metric {
        key: "outside_dist_max",
        label: "distance outside the arena, max (m)",
        value: |s| s.more.confined.outside_dist_max,
    },
    Metric {
        key: "collision_ratio_mean",
        label: "pairs in collision / all pairs, time average",
        value: |s| s.more.confined.collision_ratio_mean,
    },
    Metric {
        key: "min_dist_mean",
        label: "minimum distance, time average (m)",
        value: |s| s.more.confined.min_dist_mean,
    },
];

/// The number of [`METRICS`] that `sweep.csv` names in its fixed columns
/// (`sweep::RUN_COLUMNS`); it appends the later ones after them.
pub const METRICS_IN_RUN_COLUMNS: usize = 10;

impl Summary {
    /// The value of metric `METRICS[i]` for this run (`None` if it has none, or if there
    /// is no such metric).
    pub fn metric(&self, i: usize) -> Option<f64> {
        METRICS.get(i)?.of(self)
    }

    /// Writes `dir/summary.json` (pretty-printed, one trailing newline).
    pub fn write(&self, dir: &Path) -> Result<(), RunDirError> {
        let path = dir.join(files::SUMMARY);
        let text = serde_json::to_string_pretty(self).map_err(|e| RunDirError::Json {
            path: path.clone(),
            detail: e.to_string(),
        })?;
        std::fs::write(&path, text + "\n").map_err(RunDirError::io(&path))
    }

    /// Reads `dir/summary.json`; numbers come back exactly as written.
    pub fn read(dir: &Path) -> Result<Summary, RunDirError> {
        let path = dir.join(files::SUMMARY);
        let text = std::fs::read_to_string(&path).map_err(RunDirError::io(&path))?;
        serde_json::from_str(&text).map_err(|e| RunDirError::Json {
            path,
            detail: e.to_string(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn example() -> Summary {
        Summary {
            status: "completed".into(),
            engine: "lockstep".into(),
            scenario: "flocking".into(),
            agents: 10,
            seed: 3,
            order: OrderMeans {
                psi_scal_mean: Some(0.1 + 0.2),
                psi_vel_mean: Some(1.0 / 3.0),
                mean_nn_dist_mean: None,
                min_dist_min: Some(5e-324),
            },
            collisions: 7,
            agent_ticks: 30_000,
            late_ticks: 0,
            latency_us: Some(Latency {
                p50: 12.5,
                p99: 80.25,
                max: 1e3,
            }),
            pacing: None,
            messages: Messages {
                sent: 9,
                delivered: 8,
                lost: 1,
            },
            rejected_commands: 0,
            restarts: 1,
            world_restarts: 0,
            more: MoreMeans {
                target_reached_s: None,
                psi_scal_flocking_mean: Some(0.9),
                psi_vel_flocking_mean: None,
                age_of_information_s: Some(AgeStats {
                    count: 4,
                    mean: 1.05,
                    p50: 1.0,
                    p90: 1.2,
                    p99: 1.2,
                    max: 1.2,
                }),
                confined: ConfinedMeans {
                    vel_corr_cluster_mean: Some(0.95),
                    largest_cluster_frac_mean: Some(0.9),
                    isolated_frac_mean: Some(0.05),
                    outside_frac_mean: Some(0.01),
                    outside_ever_frac: Some(0.4),
                    outside_dist_mean: Some(1.5),
                    outside_dist_max: Some(4.25),
                    collision_ratio_mean: Some(0.0),
                    min_dist_mean: None,
                },
            },
            steady_after: 60.0,
            records: 6001,
            sim_s: 600.0,
            wall_s: 0.123456789,
            speedup: 600.0 / 0.123456789,
            free: None,
            provenance: Some(crate::provenance::Provenance {
                swarm_version: "0.1.0".into(),
                git_commit: crate::provenance::UNKNOWN.into(),
                git_dirty: None,
                command_line: vec!["swarm".into(), "run".into()],
                started_utc: "2026-12-17T00:00:00Z".into(),
                host: "h".into(),
                cpu_model: "c".into(),
                cores: 2,
            }),
            remote: None,
        }
    }

    #[test]
    fn a_written_summary_reads_back_exactly() {
        let dir = tempfile::tempdir().unwrap();
        let s = example();
        s.write(dir.path()).unwrap();
        let text = std::fs::read_to_string(dir.path().join("summary.json")).unwrap();
        assert!(
            text.starts_with("{\n  \"status\": \"completed\",\n  \"engine\""),
            "{text}"
        );
        assert!(text.ends_with("}\n"));
        assert_eq!(Summary::read(dir.path()).unwrap(), s);
    }

    /// The keys of a JSON object text in the order written (the top level only).
    fn keys_in_order(text: &str) -> Vec<String> {
        text.lines()
            .filter_map(|l| l.strip_prefix("  \""))
            .map(|l| l[..l.find('"').unwrap()].to_string())
            .collect()
    }

    #[test]
    fn summary_keys_keep_their_order_with_the_recorded_figures_embedded() {
        let dir = tempfile::tempdir().unwrap();
        example().write(dir.path()).unwrap();
        let text = std::fs::read_to_string(dir.path().join("summary.json")).unwrap();
        let want = "status engine scenario agents seed psi_scal_mean psi_vel_mean \
            mean_nn_dist_mean min_dist_min collisions agent_ticks late_ticks latency_us \
            pacing messages rejected_commands restarts world_restarts target_reached_s \
            psi_scal_flocking_mean psi_vel_flocking_mean age_of_information_s \
            vel_corr_cluster_mean largest_cluster_frac_mean isolated_frac_mean \
            outside_frac_mean outside_ever_frac outside_dist_mean outside_dist_max \
            collision_ratio_mean min_dist_mean steady_after records sim_s wall_s speedup \
            provenance";
        assert_eq!(
            keys_in_order(&text),
            want.split_whitespace().collect::<Vec<_>>()
        );
        // The recorder's object: its rows, then the keys of both parts in the same order.
        let st = RecordStats {
            rows: 3,
            order: example().order,
            more: example().more,
        };
        let json = serde_json::to_string_pretty(&st).unwrap();
        let got = keys_in_order(&json);
        assert_eq!(got[0], "rows");
        assert_eq!(
            got[1..5],
            [
                "psi_scal_mean",
                "psi_vel_mean",
                "mean_nn_dist_mean",
                "min_dist_min"
            ]
        );
        assert_eq!(got[5..], keys_in_order(&text)[18..31]);
        assert_eq!(serde_json::from_str::<RecordStats>(&json).unwrap(), st);
    }

    #[test]
    fn metrics_in_column_order_with_the_age_of_information() {
        let s = example();
        let got: Vec<Option<f64>> = (0..METRICS.len()).map(|i| s.metric(i)).collect();
        assert_eq!(
            got,
            vec![
                Some(0.30000000000000004),
                Some(1.0 / 3.0),
                None,
                Some(5e-324),
                Some(7.0),
                None,
                Some(0.9),
                None,
                Some(1.05),
                Some(1.2),
                Some(0.95),
                Some(0.9),
                Some(0.05),
                Some(0.01),
                Some(0.4),
                Some(1.5),
                Some(4.25),
                Some(0.0),
                None
            ]
        );
        // Every metric carries its accessor (an entry without one does not compile), and
        // each reads the key of summary.json it is named after, where there is one (all
        // but the age of information's, whose keys are inside `age_of_information_s`).
        let json = serde_json::to_value(&s).unwrap();
        for m in METRICS {
            match json.get(m.key) {
                Some(v) => assert_eq!(m.of(&s), v.as_f64(), "{}", m.key),
                None => assert!(m.key.starts_with("aoi_"), "{}", m.key),
            }
        }
        let mut keys: Vec<&str> = METRICS.iter().map(|m| m.key).collect();
        keys.sort_unstable();
        keys.dedup();
        assert_eq!(keys.len(), METRICS.len(), "metric keys are unique");
        assert_eq!(s.metric(METRICS.len()), None);
    }

    #[test]
    fn an_older_summary_without_the_newer_keys_reads_with_defaults() {
        let dir = tempfile::tempdir().unwrap();
        let mut v = serde_json::to_value(example()).unwrap();
        let o = v.as_object_mut().unwrap();
        for k in [
            "pacing",
            "world_restarts",
            "psi_scal_flocking_mean",
            "psi_vel_flocking_mean",
            "age_of_information_s",
            "steady_after",
            "records",
            "vel_corr_cluster_mean",
            "largest_cluster_frac_mean",
            "isolated_frac_mean",
            "outside_frac_mean",
            "outside_ever_frac",
            "outside_dist_mean",
            "outside_dist_max",
            "collision_ratio_mean",
            "min_dist_mean",
        ] {
            o.remove(k);
        }
        std::fs::write(dir.path().join("summary.json"), v.to_string()).unwrap();
        let s = Summary::read(dir.path()).unwrap();
        assert_eq!(
            (s.records, s.more.age_of_information_s, s.metric(8)),
            (0, None, None)
        );
        assert_eq!(s.order.psi_scal_mean, Some(0.30000000000000004));
        assert_eq!(
            (s.more.confined.outside_dist_max, s.metric(18)),
            (None, None)
        );
        std::fs::write(dir.path().join("summary.json"), "{\"status\": 3}").unwrap();
        let e = Summary::read(dir.path()).unwrap_err().to_string();
        assert!(e.contains("summary.json"), "{e}");
    }
}
