//! The `"remote"` object of a run's `summary.json` (`swarm_rundir::remote::Remote`):
//! the bridge's figures (the clock exchanges its agents reported, what it dropped), the
//! hellos the supervisor saw refused, and the warnings of what the run's clock cannot
//! hide. Lockstep hides any network (the world waits, the run is the same); realtime
//! and free carry it into the experiment, so an agent is named when half its rtt p99
//! (the one-way delay of a slow exchange, and the uncertainty of its clock offset):
//!
//! * realtime: exceeds a world step of wall time (`clock.dt / clock.speed`): its
//!   answers miss the step they were for;
//! * realtime and free: exceeds the radio delay of wall time (`radio.delay /
//!   clock.speed`): the network adds more age to the information than the radio model's
//!   own delay;
//! * free: exceeds a world step of wall time: its clock offset, and so its ticks on the
//!   world's clock, are uncertain by more than a step.
//!
//! Not for: measuring (the bridge, `swarm-remote`) or reading them (`swarm-rundir`).

use swarm_model::config::{ClockMode, Config};
use swarm_rundir::remote::{AgentLink, LinkFigures, Remote};

/// The warning when the bridge said no figures (it was killed, or died).
pub(crate) const NO_FIGURES: &str =
    "the bridge said no figures at its end (it did not end cleanly): no round-trip times or offsets";

/// The `"remote"` object of a run whose remote agents are `ids`: the bridge's
/// `figures` (`None`: it said none), `refused(id)` hellos refused per agent and
/// `refused_unnamed` that named none, and the warnings of [`warnings`].
pub(crate) fn summary(
    cfg: &Config,
    ids: &[u32],
    figures: Option<Remote>,
    refused: impl Fn(u32) -> u64,
    refused_unnamed: u64,
) -> Remote {
    let said = figures.is_some();
    let mut r = figures.unwrap_or_default();
    let mut agents: Vec<AgentLink> = ids
        .iter()
        .map(|&agent| {
            let figures = r
                .agents
                .iter()
                .find(|a| a.agent == agent)
                .map(|a| a.figures.clone())
                .unwrap_or_default();
            AgentLink { agent, figures }
        })
        .collect();
    for a in &mut agents {
        a.figures.refused_hellos = refused(a.agent);
    }
    r.total.refused_hellos =
        agents.iter().map(|a| a.figures.refused_hellos).sum::<u64>() + refused_unnamed;
    r.agents = agents;
    let mut w = Vec::new();
    if !said {
        w.push(NO_FIGURES.to_string());
    }
    w.extend(warnings(cfg, &r));
    r.warnings = w;
    r
}

/// What each agent's link measured beyond what the run can hide (see the module's doc).
pub(crate) fn warnings(cfg: &Config, r: &Remote) -> Vec<String> {
    let mode = cfg.clock.mode;
    if mode == ClockMode::Lockstep {
        return Vec::new();
    }
    let step_ms = cfg.clock.dt / cfg.clock.speed * 1e3;
    let radio_ms = cfg.radio.delay / cfg.clock.speed * 1e3;
    let mut out = Vec::new();
    for a in &r.agents {
        let LinkFigures {
            rtt_ms: Some(rtt), ..
        } = &a.figures
        else {
            continue;
        };
        let half = rtt.p99 / 2.0;
        let who = format!(
            "remote agent {}: half its rtt p99 ({half:.3} ms of {:.3})",
            a.agent, rtt.p99
        );
        if mode == ClockMode::Realtime && half > step_ms {
            out.push(format!(
                "{who} exceeds a world step (clock.dt / clock.speed = {step_ms:.3} ms): its answers miss their step"
            ));
        }
        if half > radio_ms {
            out.push(format!(
                "{who} exceeds the radio delay (radio.delay / clock.speed = {radio_ms:.3} ms): the network adds more age than the radio model"
            ));
        }
        if mode == ClockMode::Free && half > step_ms {
            out.push(format!(
                "{who} exceeds a world step (clock.dt / clock.speed = {step_ms:.3} ms): its clock offset, and its ticks on the world's clock, are uncertain by more than a step"
            ));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use swarm_rundir::remote::RttMs;

    fn with_rtt(agent: u32, p99: f64) -> AgentLink {
        AgentLink {
            agent,
            figures: LinkFigures {
                exchanges: 3,
                rtt_ms: Some(RttMs {
                    p50: p99 / 2.0,
                    p99,
                    max: p99,
                }),
                ..LinkFigures::default()
            },
        }
    }

    fn cfg(mode: ClockMode) -> Config {
        let mut c = Config::default();
        c.clock.mode = mode;
        (c.clock.dt, c.clock.speed, c.radio.delay) = (0.01, 1.0, 0.1);
        c
    }

    #[test]
    fn every_remote_agent_is_named_with_its_refusals_and_missing_figures_are_a_warning() {
        let c = cfg(ClockMode::Lockstep);
        let r = summary(&c, &[1, 4], None, |id| u64::from(id == 4) * 2, 3);
        assert_eq!(
            r.agents.iter().map(|a| a.agent).collect::<Vec<_>>(),
            vec![1, 4]
        );
        assert_eq!(r.agents[1].figures.refused_hellos, 2);
        assert_eq!(r.total.refused_hellos, 5);
        assert_eq!(r.warnings, vec![NO_FIGURES.to_string()]);
        let said = Remote {
            agents: vec![with_rtt(4, 500.0)],
            ..Remote::default()
        };
        let r = summary(&c, &[1, 4], Some(said), |_| 0, 0);
        assert_eq!(r.agents[1].figures.exchanges, 3);
        assert!(
            r.warnings.is_empty(),
            "lockstep hides any network: {:?}",
            r.warnings
        );
    }

    #[test]
    fn realtime_and_free_warn_of_what_their_clock_cannot_hide() {
        // A step is 10 ms of wall time, the radio delay 100 ms.
        let r = Remote {
            agents: vec![with_rtt(0, 4.0), with_rtt(1, 30.0), with_rtt(2, 300.0)],
            ..Remote::default()
        };
        let rt = warnings(&cfg(ClockMode::Realtime), &r);
        assert_eq!(rt.len(), 3, "{rt:#?}");
        assert!(rt[0].starts_with("remote agent 1: half its rtt p99 (15.000 ms of 30.000)"));
        assert!(rt[0].contains("its answers miss their step"), "{rt:#?}");
        assert!(rt[1].starts_with("remote agent 2") && rt[1].contains("miss their step"));
        assert!(rt[2].starts_with("remote agent 2") && rt[2].contains("radio delay"));
        let free = warnings(&cfg(ClockMode::Free), &r);
        assert_eq!(free.len(), 3, "{free:#?}");
        assert!(free[0].starts_with("remote agent 1") && free[0].contains("uncertain"));
        assert!(free[1].contains("radio delay") && free[2].contains("uncertain"));
        let mut slow = cfg(ClockMode::Free);
        slow.clock.speed = 0.01;
        assert!(warnings(&slow, &r).is_empty(), "a slow run hides 150 ms");
    }
}
