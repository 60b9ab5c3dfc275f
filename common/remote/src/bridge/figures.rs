//! The bridge's figures at its end: its record as the `"remote"` object of
//! `summary.json` (`swarm_rundir::remote::Remote`), per remote agent and in total: the
//! clock exchanges the agents reported (rtt p50/p99/max, offset last/min/max, in ms) and
//! the commands and clock queries dropped. The hellos refused and the warnings are the
//! supervisor's to add (it counts the first and judges the second against the run).
//! Not for: the statistics themselves (see `clock_sync::ClockStats`).

use super::record::Record;
use crate::clock_sync::{ClockSample, ClockStats};
use std::sync::atomic::Ordering;
use swarm_rundir::remote::{AgentLink, LinkFigures, OffsetMs, Remote, RttMs};

fn link(samples: &[ClockSample], dropped_commands: u64, dropped_clock_queries: u64) -> LinkFigures {
    let stats = ClockStats::of(samples);
    LinkFigures {
        exchanges: samples.len() as u64,
        rtt_ms: stats.map(|s| RttMs {
            p50: s.rtt_p50_ms,
            p99: s.rtt_p99_ms,
            max: s.rtt_max_ms,
        }),
        offset_ms: stats.map(|s| OffsetMs {
            last: s.offset_last_ms,
            min: s.offset_min_ms,
            max: s.offset_max_ms,
        }),
        dropped_commands,
        dropped_clock_queries,
        refused_hellos: 0,
    }
}

/// The figures of `record`, the total's percentiles over every agent's exchanges.
pub(super) fn of(record: &Record) -> Remote {
    let agents: Vec<AgentLink> = record
        .links()
        .map(|(agent, l)| {
            let clock = l.clock();
            AgentLink {
                agent,
                figures: link(
                    &clock.samples,
                    l.dropped_commands.load(Ordering::Relaxed),
                    clock.dropped,
                ),
            }
        })
        .collect();
    let total = link(
        &record.all_samples(),
        agents.iter().map(|a| a.figures.dropped_commands).sum(),
        agents.iter().map(|a| a.figures.dropped_clock_queries).sum(),
    );
    Remote {
        agents,
        total,
        warnings: Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_agent_has_its_figures_and_the_total_takes_every_exchange() {
        let r = Record::new(&[2, 5]);
        let s = |rtt_ms: u64, off_ms: i64| ClockSample {
            rtt_ns: rtt_ms * 1_000_000,
            offset_ns: off_ms * 1_000_000,
        };
        for x in [s(1, -3), s(3, 2)] {
            r.link(2).unwrap().clock().samples.push(x);
            r.add_to_total(x);
        }
        r.link(5).unwrap().dropped_command();
        r.link(5).unwrap().clock().dropped = 4;
        let f = of(&r);
        assert_eq!(f.agents.len(), 2);
        let a = &f.agents[0].figures;
        assert_eq!((f.agents[0].agent, a.exchanges), (2, 2));
        assert_eq!(
            a.rtt_ms,
            Some(RttMs {
                p50: 1.0,
                p99: 3.0,
                max: 3.0
            })
        );
        assert_eq!(
            a.offset_ms,
            Some(OffsetMs {
                last: 2.0,
                min: -3.0,
                max: 2.0
            })
        );
        let b = &f.agents[1].figures;
        assert_eq!((b.exchanges, b.rtt_ms, b.offset_ms), (0, None, None));
        assert_eq!((b.dropped_commands, b.dropped_clock_queries), (1, 4));
        assert_eq!(f.total.exchanges, 2);
        assert_eq!(
            (f.total.dropped_commands, f.total.dropped_clock_queries),
            (1, 4)
        );
        let json = serde_json::to_string(&f).unwrap();
        assert_eq!(serde_json::from_str::<Remote>(&json).unwrap(), f);
    }
}
