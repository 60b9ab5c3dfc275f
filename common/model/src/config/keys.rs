//! The table of every configuration key: its dotted name, its kind and its valid range
//! (the single source of validation), and how a range is shown in an error.
//! Not for: checking values against it (see `validate`).

use std::fmt;

/// What kind of value a key takes, with its valid range.
#[derive(Debug, Clone, Copy)]
pub enum Kind {
    /// A finite number in `lo..hi`; `lo_open`/`hi_open` exclude the bound.
    Float {
        lo: f64,
        hi: f64,
        lo_open: bool,
        hi_open: bool,
    },
    /// An integer in `lo..=hi`.
    Int { lo: i64, hi: i64 },
    /// One of these strings.
    Choice(&'static [&'static str]),
    /// An array of three finite numbers, each within `±max_abs`.
    Vec3 { max_abs: f64 },
}

/// One configuration key: its dotted name, kind, and what it means.
#[derive(Debug, Clone, Copy)]
pub struct KeySpec {
    pub key: &'static str,
    pub kind: Kind,
    pub meaning: &'static str,
}

const fn closed(lo: f64, hi: f64) -> Kind {
    Kind::Float {
        lo,
        hi,
        lo_open: false,
        hi_open: false,
    }
}

const fn positive(hi: f64) -> Kind {
    Kind::Float {
        lo: 0.0,
        hi,
        lo_open: true,
        hi_open: false,
    }
}

/// Smallest length (m) accepted for r_min, R and the two sigmoid widths: below about
/// 1e-150 m their squares underflow and Eq. (4) or the sigmoids would divide by zero.
pub const LENGTH_FLOOR: f64 = 1e-3;

/// The values of `agent.controller`: `paper`, then every controller of the agent crate's
/// registry (`swarm_agent::controllers::REGISTRY`, whose unit test checks that the two
/// lists agree name for name).
pub const CONTROLLERS: &[&str] = &["paper", "flocking", "tracking", "boids", "vasarhelyi2018"];

/// Every configuration key with its valid range: the single source of validation.
pub const KEYS: &[KeySpec] = &[
    KeySpec {
        key: "scenario",
        kind: Kind::Choice(&["flocking", "target", "hover"]),
        meaning: "experiment",
    },
    KeySpec {
        key: "agents",
        kind: Kind::Int { lo: 1, hi: 100_000 },
        meaning: "N",
    },
    KeySpec {
        key: "duration",
        kind: positive(1e7),
        meaning: "simulated seconds",
    },
    KeySpec {
        key: "seed",
        kind: Kind::Int {
            lo: 0,
            hi: i64::MAX,
        },
        meaning: "random seed",
    },
    KeySpec {
        key: "robot.tau_ctrl",
        kind: positive(1e3),
        meaning: "τ_CTRL, Eq. 1",
    },
    KeySpec {
        key: "robot.a_max",
        kind: positive(1e3),
        meaning: "a_max, Eq. 1",
    },
    KeySpec {
        key: "robot.v_max",
        kind: positive(1e3),
        meaning: "v_max",
    },
    KeySpec {
        key: "robot.sensor_period",
        kind: positive(1e3),
        meaning: "t_s",
    },
    KeySpec {
        key: "robot.gps_sigma",
        kind: closed(0.0, 1e3),
        meaning: "σ_s, App. B",
    },
    KeySpec {
        key: "robot.outer_noise",
        kind: closed(0.0, 1e3),
        meaning: "σ, Eq. 1",
    },
    KeySpec {
        key: "robot.gps_update",
        kind: Kind::Choice(&["step", "tick"]),
        meaning: "when the GPS error moves on",
    },
    KeySpec {
        key: "robot.gps_start",
        kind: Kind::Choice(&["stationary", "zero"]),
        meaning: "GPS error at t=0",
    },
    KeySpec {
        key: "radio.range",
        kind: closed(0.0, 1e6),
        meaning: "r_c",
    },
    KeySpec {
        key: "radio.delay",
        kind: closed(0.0, 1e3),
        meaning: "t_del",
    },
    KeySpec {
        key: "radio.jitter",
        kind: closed(0.0, 1e3),
        meaning: "delay jitter",
    },
    KeySpec {
        key: "radio.loss",
        kind: closed(0.0, 1.0),
        meaning: "loss probability",
    },
    KeySpec {
        key: "radio.neighbour_timeout",
        kind: positive(1e6),
        meaning: "neighbour table timeout",
    },
    KeySpec {
        key: "radio.broadcast_at",
        kind: Kind::Choice(&["sense", "command"]),
        meaning: "when a broadcast leaves",
    },
    KeySpec {
        key: "radio.message_error",
        kind: Kind::Choice(&["own", "independent"]),
        meaning: "GPS error a message carries",
    },
    KeySpec {
        key: "radio.range_test",
        kind: Kind::Choice(&["send", "current"]),
        meaning: "range at send or at arrival",
    },
    KeySpec {
        key: "flocking.v_flock",
        kind: closed(0.0, 1e3),
        meaning: "v_flock, Eq. 2",
    },
    KeySpec {
        key: "flocking.repulsion",
        kind: closed(0.0, 1e3),
        meaning: "D, Eq. 3",
    },
    KeySpec {
        key: "flocking.r0",
        kind: closed(0.0, 1e4),
        meaning: "r_0, Eq. 3",
    },
    KeySpec {
        key: "flocking.friction",
        kind: closed(0.0, 1e6),
        meaning: "C_frict, Eq. 4",
    },
    KeySpec {
        key: "flocking.r_min",
        kind: closed(LENGTH_FLOOR, 1e4),
        meaning: "r_min, Eq. 4",
    },
    KeySpec {
        key: "flocking.arena_size",
        kind: closed(LENGTH_FLOOR, 1e7),
        meaning: "R, Eq. 5",
    },
    KeySpec {
        key: "flocking.shill",
        kind: closed(0.0, 1e3),
        meaning: "C_shill, Eq. 5",
    },
    KeySpec {
        key: "flocking.wall_width",
        kind: closed(LENGTH_FLOOR, 1e4),
        meaning: "d, Eq. 5-6",
    },
    KeySpec {
        key: "vasarhelyi.v_flock",
        kind: closed(0.0, 1e3),
        meaning: "v_flock, Vásárhelyi 2018 Eq. 10",
    },
    KeySpec {
        key: "vasarhelyi.r0_rep",
        kind: closed(0.0, 1e4),
        meaning: "r_0^rep, Vásárhelyi 2018 Eq. 2",
    },
    KeySpec {
        key: "vasarhelyi.p_rep",
        kind: closed(0.0, 1e3),
        meaning: "p^rep, Vásárhelyi 2018 Eq. 2",
    },
    KeySpec {
        key: "vasarhelyi.r0_frict",
        kind: closed(-1e4, 1e4),
        meaning: "r_0^frict, Vásárhelyi 2018 Eq. 4",
    },
    KeySpec {
        key: "vasarhelyi.c_frict",
        kind: closed(0.0, 1e3),
        meaning: "C^frict, Vásárhelyi 2018 Eq. 6",
    },
    KeySpec {
        key: "vasarhelyi.v_frict",
        kind: closed(0.0, 1e3),
        meaning: "v^frict, Vásárhelyi 2018 Eq. 4",
    },
    KeySpec {
        key: "vasarhelyi.p_frict",
        kind: closed(0.0, 1e3),
        meaning: "p^frict, Vásárhelyi 2018 Eq. 4-5",
    },
    KeySpec {
        key: "vasarhelyi.a_frict",
        kind: closed(0.0, 1e3),
        meaning: "a^frict, Vásárhelyi 2018 Eq. 4-5",
    },
    KeySpec {
        key: "vasarhelyi.r0_shill",
        kind: closed(-1e4, 1e4),
        meaning: "r_0^shill, Vásárhelyi 2018 Eq. 8",
    },
    KeySpec {
        key: "vasarhelyi.v_shill",
        kind: closed(0.0, 1e3),
        meaning: "v^shill, Vásárhelyi 2018 Eq. 9",
    },
    KeySpec {
        key: "vasarhelyi.p_shill",
        kind: closed(0.0, 1e3),
        meaning: "p^shill, Vásárhelyi 2018 Eq. 8",
    },
    KeySpec {
        key: "vasarhelyi.a_shill",
        kind: closed(0.0, 1e3),
        meaning: "a^shill, Vásárhelyi 2018 Eq. 8",
    },
    KeySpec {
        key: "vasarhelyi.magnitude",
        kind: Kind::Choice(&["cap", "rescale"]),
        meaning: "bound of |v_d|, Vásárhelyi 2018 Eq. 11 (cap) or robotsim (rescale)",
    },
    KeySpec {
        key: "vasarhelyi.v_rep",
        kind: closed(0.0, 1e3),
        meaning: "per-pair repulsion cap V_Rep (robotsim), 0 = none (Eq. 2)",
    },
    KeySpec {
        key: "target.v0",
        kind: closed(0.0, 1e3),
        meaning: "v_0, Eq. 8-9",
    },
    KeySpec {
        key: "target.r_com",
        kind: closed(0.0, 1e6),
        meaning: "r_CoM, Eq. 8",
    },
    KeySpec {
        key: "target.r_trg",
        kind: closed(0.0, 1e6),
        meaning: "r_trg, Eq. 8",
    },
    KeySpec {
        key: "target.transition",
        kind: closed(LENGTH_FLOOR, 1e4),
        meaning: "d, Eq. 8",
    },
    KeySpec {
        key: "target.position",
        kind: Kind::Vec3 { max_abs: 1e7 },
        meaning: "x_trg at t=0",
    },
    KeySpec {
        key: "target.velocity",
        kind: Kind::Vec3 { max_abs: 1e3 },
        meaning: "target velocity",
    },
    KeySpec {
        key: "target.moves_after",
        kind: closed(0.0, 1e7),
        meaning: "time the target starts moving",
    },
    KeySpec {
        key: "agent.controller",
        kind: Kind::Choice(CONTROLLERS),
        meaning: "the agents' controller",
    },
    KeySpec {
        key: "clock.mode",
        kind: Kind::Choice(&["lockstep", "realtime", "free"]),
        meaning: "time model",
    },
    KeySpec {
        key: "clock.dt",
        kind: positive(1.0),
        meaning: "world step",
    },
    KeySpec {
        key: "clock.speed",
        kind: positive(1e6),
        meaning: "realtime and free pacing",
    },
    KeySpec {
        key: "clock.phase",
        kind: Kind::Choice(&["sync", "random"]),
        meaning: "sensor clock phase",
    },
    KeySpec {
        key: "clock.drift_ppm",
        kind: closed(0.0, 1e5),
        meaning: "clock rate error",
    },
    KeySpec {
        key: "clock.jitter",
        kind: closed(0.0, 1e3),
        meaning: "tick jitter",
    },
    KeySpec {
        key: "clock.agent_timeout",
        kind: positive(3600.0),
        meaning: "silence before failsafe (wall s)",
    },
    KeySpec {
        key: "record.interval",
        kind: closed(0.0, 1e6),
        meaning: "recording interval",
    },
    KeySpec {
        key: "record.steady_after",
        kind: closed(0.0, 1e7),
        meaning: "start of time averages",
    },
    KeySpec {
        key: "space.dims",
        kind: Kind::Int { lo: 2, hi: 3 },
        meaning: "dimensions",
    },
    KeySpec {
        key: "init.size",
        kind: positive(1e7),
        meaning: "initial square side",
    },
    KeySpec {
        key: "init.velocity",
        kind: Kind::Choice(&["scenario", "flock", "rest"]),
        meaning: "velocity at t=0",
    },
    KeySpec {
        key: "metrics.collision_distance",
        kind: closed(0.0, 1e6),
        meaning: "collision threshold",
    },
];

pub(super) const SECTIONS: &[&str] = &[
    "robot",
    "radio",
    "flocking",
    "vasarhelyi",
    "target",
    "agent",
    "clock",
    "record",
    "space",
    "init",
    "metrics",
];

impl fmt::Display for Kind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Kind::Float {
                lo,
                hi,
                lo_open,
                hi_open,
            } => write!(
                f,
                "a number in {}{}, {}{}",
                if lo_open { "(" } else { "[" },
                lo,
                hi,
                if hi_open { ")" } else { "]" }
            ),
            Kind::Int { lo, hi } => write!(f, "an integer in [{lo}, {hi}]"),
            Kind::Choice(c) => write!(f, "one of {}", c.join(", ")),
            Kind::Vec3 { max_abs } => {
                write!(f, "an array of 3 numbers, each in [-{max_abs}, {max_abs}]")
            }
        }
    }
}
