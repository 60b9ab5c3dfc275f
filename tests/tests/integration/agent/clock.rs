//! The first draws of our agent's sensor clock for one seed and agent, pinned: the numbers
//! docs/AGENT_PROTOCOL.md §5 quotes for a third party that reproduces our clock model
//! (seed 1, agent 3).

use swarm_agent::clock::SensorClock;
use swarm_model::rng::{stream, Stream};
use swarm_model::Config;

#[test]
fn the_clock_of_agent_3_at_seed_1_draws_the_numbers_the_protocol_page_quotes() {
    // The stream: Xoshiro256++ seeded by seed_from_u64(mix(mix(mix(1) ^ 5) ^ 3)).
    assert_eq!(
        format!("{:?}", stream(1, Stream::Clock, 3)),
        "Xoshiro256PlusPlus { s: [8441995795820462840, 712401576878727411, \
         14926626758347678158, 5928209677466946683] }"
    );
    // The default configuration: phase = u · t_s, the rate error's draw spent on 0 ppm,
    // no jitter: the first tick is the phase.
    let mut cfg = Config::default();
    assert_eq!(cfg.seed, 1);
    let mut c = SensorClock::new(&cfg, 3);
    assert_eq!(c.phase(), 0.06566262518010431);
    assert_eq!(c.period(), 0.2);
    assert_eq!(c.first_tick(), 0.06566262518010431);
    // `clock.drift_ppm = 100`, `clock.jitter = 0.005`: the same phase (the first draw),
    // the period from the second, then one normal per tick handed out: the hello's tick
    // 0 and, served at the step of t = 0.07, tick 1.
    cfg.clock.drift_ppm = 100.0;
    cfg.clock.jitter = 0.005;
    let mut c = SensorClock::new(&cfg, 3);
    assert_eq!(c.phase(), 0.06566262518010431);
    assert_eq!(c.period(), 0.19998246678882356);
    assert_eq!(c.first_tick(), 0.06116186321252086);
    assert_eq!(cfg.time_of(cfg.step_at_or_after(0.06116186321252086)), 0.07);
    assert_eq!(c.next_tick(0.07), 0.25898049143271);
    // A fresh clock (a rejoin, a restart) draws the same numbers again.
    let mut again = SensorClock::new(&cfg, 3);
    assert_eq!(again.first_tick(), 0.06116186321252086);
}
