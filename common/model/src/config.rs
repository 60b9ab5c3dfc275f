//! The run configuration: every key of DESIGN §5 with the paper's defaults, strict
//! validation, `--set key=value` overrides, and the resolved TOML that reproduces a run.
//!
//! Validation is table-driven ([`KEYS`]): each key has one kind and one valid range, and
//! every error names the key, the value given and what is valid. Not for: deciding what
//! the parameters mean (the world and agent crates do that).

use serde::{Deserialize, Serialize};
use std::fmt;
use toml::Value;

/// Which experiment to run; decides the controller and the initial condition.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Scenario {
    /// Self-propelled flocking in a square arena (Eq. 2–7).
    Flocking,
    /// Collective target tracking from a square 100 m away (Eq. 8–10).
    Target,
    /// Target tracking started at rest around the target (the hovering state).
    Hover,
}

impl Scenario {
    pub fn name(self) -> &'static str {
        match self {
            Scenario::Flocking => "flocking",
            Scenario::Target => "target",
            Scenario::Hover => "hover",
        }
    }
}

/// How simulated time relates to the wall clock (DESIGN §2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ClockMode {
    Lockstep,
    Realtime,
}

/// Phase of the agents' sensor clocks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Phase {
    /// Every agent ticks at the same instants (the paper's simulation).
    Sync,
    /// Each agent's first tick is uniform in `[0, t_s)`.
    Random,
}

/// When a robot's radio broadcast leaves, and what it carries (DESIGN §3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BroadcastAt {
    /// At the sensing instant, carrying the fix the robot sensed (the paper's
    /// `x_j(t − t_del)`: with `t_del = 0` and synchronous clocks every agent uses its
    /// neighbours' measurements of the same instant). The world sends it.
    Sense,
    /// When the agent's command is committed, carrying the broadcast the agent put in
    /// its command (a robot whose radio is driven by its control loop, after it computes).
    Command,
}

impl BroadcastAt {
    pub fn name(self) -> &'static str {
        match self {
            BroadcastAt::Sense => "sense",
            BroadcastAt::Command => "command",
        }
    }
}

/// The robot model of Section 2 and Eq. (1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Robot {
    /// τ_CTRL (s): relaxation time of the low-level velocity controller.
    pub tau_ctrl: f64,
    /// a_max (m/s²): cap on the controller's acceleration.
    pub a_max: f64,
    /// v_max (m/s): cap on the desired velocity.
    pub v_max: f64,
    /// t_s (s): sensor refresh period.
    pub sensor_period: f64,
    /// σ_s (m²/s²): GPS inner-noise strength (Appendix B).
    pub gps_sigma: f64,
    /// σ (m²/s³): outer noise, a diffusion coefficient on the velocity.
    pub outer_noise: f64,
}

impl Default for Robot {
    fn default() -> Self {
        Robot {
            tau_ctrl: 1.0,
            a_max: 6.0,
            v_max: 4.0,
            sensor_period: 0.2,
            gps_sigma: 0.005,
            outer_noise: 0.2,
        }
    }
}

/// The radio medium (DESIGN §3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Radio {
    /// r_c (m): communication range, checked on true positions at send time.
    pub range: f64,
    /// t_del (s): delivery delay.
    pub delay: f64,
    /// Extra delay per copy, uniform in `[0, jitter]` (s).
    pub jitter: f64,
    /// Probability that a copy is lost.
    pub loss: f64,
    /// A neighbour is forgotten when its last message arrived longer ago than this (s).
    pub neighbour_timeout: f64,
    /// When a broadcast leaves: at the sensing instant or when the command is committed.
    pub broadcast_at: BroadcastAt,
}

impl Default for Radio {
    fn default() -> Self {
        Radio {
            range: 50.0,
            delay: 1.0,
            jitter: 0.0,
            loss: 0.0,
            neighbour_timeout: 1.0,
            broadcast_at: BroadcastAt::Sense,
        }
    }
}

/// The self-propelled flocking algorithm (Section 3, Table 2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Flocking {
    /// v_flock (m/s), Eq. (2).
    pub v_flock: f64,
    /// D (1/s), Eq. (3).
    pub repulsion: f64,
    /// r_0 (m), Eq. (3).
    pub r0: f64,
    /// C_frict (m²), Eq. (4).
    pub friction: f64,
    /// r_min (m), Eq. (4).
    pub r_min: f64,
    /// R (m), side of the square arena, Eq. (5).
    pub arena_size: f64,
    /// C_shill, Eq. (5).
    pub shill: f64,
    /// d (m), width of the wall's sigmoid, Eq. (5–6).
    pub wall_width: f64,
}

impl Default for Flocking {
    fn default() -> Self {
        Flocking {
            v_flock: 2.0,
            repulsion: 1.0,
            r0: 8.0,
            friction: 20.0,
            r_min: 1.0,
            arena_size: 100.0,
            shill: 2.0,
            wall_width: 2.0,
        }
    }
}

/// The collective target-tracking algorithm (Section 4, Table 3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Target {
    /// v_0 (m/s), Eq. (8–9).
    pub v0: f64,
    /// r_CoM (m), Eq. (8).
    pub r_com: f64,
    /// r_trg (m), Eq. (8).
    pub r_trg: f64,
    /// d (m), the transition width of Eq. (8).
    pub transition: f64,
    /// x_trg at t = 0 (m).
    pub position: [f64; 3],
    /// Velocity of the target (m/s), from `moves_after` on.
    pub velocity: [f64; 3],
    /// Simulated time at which the target starts to move (s), like the car of Fig. 5.
    pub moves_after: f64,
}

impl Default for Target {
    fn default() -> Self {
        Target {
            v0: 2.0,
            r_com: 12.3,
            r_trg: 6.5,
            transition: 2.0,
            position: [100.0, 0.0, 0.0],
            velocity: [0.0, 0.0, 0.0],
            moves_after: 0.0,
        }
    }
}

/// Time model and sensor clocks (DESIGN §2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Clock {
    pub mode: ClockMode,
    /// World integration step (s).
    pub dt: f64,
    /// Realtime pacing: simulated seconds per wall second.
    pub speed: f64,
    pub phase: Phase,
    /// Per-agent clock rate error, drawn once, uniform in `[-drift_ppm, drift_ppm]`.
    pub drift_ppm: f64,
    /// Per-tick Gaussian noise on the tick instant, standard deviation (s).
    pub jitter: f64,
    /// Lockstep: wall seconds the world waits for an agent before it goes on without it.
    pub agent_timeout: f64,
}

impl Default for Clock {
    fn default() -> Self {
        Clock {
            mode: ClockMode::Lockstep,
            dt: 0.01,
            speed: 1.0,
            phase: Phase::Random,
            drift_ppm: 0.0,
            jitter: 0.0,
            agent_timeout: 1.0,
        }
    }
}

/// What is recorded.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Record {
    /// Trajectory and metrics interval (s); 0 = no trajectory or metrics rows.
    pub interval: f64,
    /// Time averages in `summary.json` cover `t >= steady_after` (s).
    pub steady_after: f64,
}

impl Default for Record {
    fn default() -> Self {
        Record {
            interval: 0.1,
            steady_after: 60.0,
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Space {
    /// 2 or 3.
    pub dims: u32,
}

impl Default for Space {
    fn default() -> Self {
        Space { dims: 2 }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Init {
    /// Side of the square (cube in 3D) the agents start in (m).
    pub size: f64,
}

impl Default for Init {
    fn default() -> Self {
        Init { size: 35.0 }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Metrics {
    /// A collision is the onset of a pair's true distance falling below this (m).
    pub collision_distance: f64,
}

impl Default for Metrics {
    fn default() -> Self {
        Metrics {
            collision_distance: 3.0,
        }
    }
}

/// The whole resolved configuration of a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Config {
    pub scenario: Scenario,
    /// N, the number of agents.
    pub agents: u32,
    /// Simulated duration (s).
    pub duration: f64,
    pub seed: u64,
    pub robot: Robot,
    pub radio: Radio,
    pub flocking: Flocking,
    pub target: Target,
    pub clock: Clock,
    pub record: Record,
    pub space: Space,
    pub init: Init,
    pub metrics: Metrics,
}

impl Default for Config {
    fn default() -> Self {
        Config {
            scenario: Scenario::Flocking,
            agents: 10,
            duration: 600.0,
            seed: 1,
            robot: Robot::default(),
            radio: Radio::default(),
            flocking: Flocking::default(),
            target: Target::default(),
            clock: Clock::default(),
            record: Record::default(),
            space: Space::default(),
            init: Init::default(),
            metrics: Metrics::default(),
        }
    }
}

/// A configuration error. Every variant names the key and what is valid.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ConfigError {
    #[error("cannot parse the configuration: {0}")]
    Parse(String),
    #[error("unknown key `{key}`; valid keys{scope}: {valid}")]
    UnknownKey {
        key: String,
        scope: String,
        valid: String,
    },
    #[error("`{key}` = {value}: expected {expected}")]
    WrongType {
        key: String,
        value: String,
        expected: String,
    },
    #[error("`{key}` = {value} is out of range: valid is {valid}")]
    OutOfRange {
        key: String,
        value: String,
        valid: String,
    },
    #[error("bad override `{arg}`: {why}")]
    BadOverride { arg: String, why: String },
    #[error("inconsistent configuration: {0}")]
    Inconsistent(String),
}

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
        key: "clock.mode",
        kind: Kind::Choice(&["lockstep", "realtime"]),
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
        meaning: "realtime pacing",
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
        meaning: "lockstep wait (wall s)",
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
        key: "metrics.collision_distance",
        kind: closed(0.0, 1e6),
        meaning: "collision threshold",
    },
];

const SECTIONS: &[&str] = &[
    "robot", "radio", "flocking", "target", "clock", "record", "space", "init", "metrics",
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

fn spec(key: &str) -> Option<&'static KeySpec> {
    KEYS.iter().find(|s| s.key == key)
}

fn show(v: &Value) -> String {
    match v {
        Value::String(s) => format!("{s:?}"),
        other => other.to_string(),
    }
}

fn as_number(v: &Value) -> Option<f64> {
    match v {
        Value::Float(x) => Some(*x),
        Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

fn check_value(spec: &KeySpec, v: &Value) -> Result<(), ConfigError> {
    let wrong = |expected: String| ConfigError::WrongType {
        key: spec.key.to_string(),
        value: show(v),
        expected,
    };
    let out_of_range = || ConfigError::OutOfRange {
        key: spec.key.to_string(),
        value: show(v),
        valid: spec.kind.to_string(),
    };
    match spec.kind {
        Kind::Float {
            lo,
            hi,
            lo_open,
            hi_open,
        } => {
            let x = as_number(v).ok_or_else(|| wrong(spec.kind.to_string()))?;
            let ok = x.is_finite()
                && (if lo_open { x > lo } else { x >= lo })
                && (if hi_open { x < hi } else { x <= hi });
            if !ok {
                return Err(out_of_range());
            }
        }
        Kind::Int { lo, hi } => {
            let Value::Integer(i) = v else {
                return Err(wrong(spec.kind.to_string()));
            };
            if *i < lo || *i > hi {
                return Err(out_of_range());
            }
        }
        Kind::Choice(choices) => {
            let Value::String(s) = v else {
                return Err(wrong(spec.kind.to_string()));
            };
            if !choices.contains(&s.as_str()) {
                return Err(out_of_range());
            }
        }
        Kind::Vec3 { max_abs } => {
            let Value::Array(a) = v else {
                return Err(wrong(spec.kind.to_string()));
            };
            if a.len() != 3 {
                return Err(wrong(spec.kind.to_string()));
            }
            for e in a {
                let x = as_number(e).ok_or_else(|| wrong(spec.kind.to_string()))?;
                if !x.is_finite() || x.abs() > max_abs {
                    return Err(out_of_range());
                }
            }
        }
    }
    Ok(())
}

fn keys_of(section: Option<&str>) -> String {
    let names: Vec<&str> = match section {
        Some(sec) => KEYS
            .iter()
            .filter_map(|s| s.key.strip_prefix(sec).and_then(|r| r.strip_prefix('.')))
            .collect(),
        None => KEYS
            .iter()
            .map(|s| s.key)
            .filter(|k| !k.contains('.'))
            .chain(SECTIONS.iter().copied())
            .collect(),
    };
    names.join(", ")
}

/// Checks every key of a parsed TOML table against [`KEYS`].
fn check_table(table: &toml::Table) -> Result<(), ConfigError> {
    for (k, v) in table {
        if SECTIONS.contains(&k.as_str()) {
            let Value::Table(inner) = v else {
                return Err(ConfigError::WrongType {
                    key: k.clone(),
                    value: show(v),
                    expected: format!("a table [{k}] with keys {}", keys_of(Some(k))),
                });
            };
            for (ik, iv) in inner {
                let full = format!("{k}.{ik}");
                let s = spec(&full).ok_or_else(|| ConfigError::UnknownKey {
                    key: full.clone(),
                    scope: format!(" in [{k}]"),
                    valid: keys_of(Some(k)),
                })?;
                check_value(s, iv)?;
            }
        } else {
            let s = spec(k).ok_or_else(|| ConfigError::UnknownKey {
                key: k.clone(),
                scope: " at the top level".to_string(),
                valid: keys_of(None),
            })?;
            check_value(s, v)?;
        }
    }
    Ok(())
}

/// Parses the value of a `--set key=value`: a TOML value, or a bare word as a string.
fn parse_override_value(text: &str) -> Value {
    let text = text.trim();
    match format!("v = {text}").parse::<toml::Table>() {
        Ok(mut t) => t
            .remove("v")
            .unwrap_or_else(|| Value::String(text.to_string())),
        Err(_) => Value::String(text.to_string()),
    }
}

/// Applies one `key=value` override to a TOML table.
pub fn apply_override(table: &mut toml::Table, arg: &str) -> Result<(), ConfigError> {
    let bad = |why: String| ConfigError::BadOverride {
        arg: arg.to_string(),
        why,
    };
    let (key, value) = arg
        .split_once('=')
        .ok_or_else(|| bad("expected key=value, e.g. --set radio.delay=0.5".to_string()))?;
    let key = key.trim();
    let s = spec(key).ok_or_else(|| {
        bad(format!(
            "unknown key `{key}`; valid keys: {}",
            KEYS.iter().map(|s| s.key).collect::<Vec<_>>().join(", ")
        ))
    })?;
    let value = parse_override_value(value);
    check_value(s, &value)?;
    match key.split_once('.') {
        None => {
            table.insert(key.to_string(), value);
        }
        Some((sec, leaf)) => {
            let entry = table
                .entry(sec.to_string())
                .or_insert_with(|| Value::Table(toml::Table::new()));
            let Value::Table(inner) = entry else {
                return Err(bad(format!("`{sec}` in the file is not a table")));
            };
            inner.insert(leaf.to_string(), value);
        }
    }
    Ok(())
}

impl Config {
    /// Parses a TOML text, applies `--set` overrides in order, validates everything.
    pub fn from_toml_with_overrides(
        text: &str,
        overrides: &[String],
    ) -> Result<Config, ConfigError> {
        let mut table: toml::Table = text
            .parse()
            .map_err(|e: toml::de::Error| ConfigError::Parse(e.to_string().trim().to_string()))?;
        check_table(&table)?;
        for o in overrides {
            apply_override(&mut table, o)?;
        }
        let cfg: Config = Config::deserialize(Value::Table(table))
            .map_err(|e| ConfigError::Parse(e.to_string().trim().to_string()))?;
        cfg.validate()?;
        Ok(cfg)
    }

    /// Parses and validates a TOML text without overrides.
    pub fn from_toml(text: &str) -> Result<Config, ConfigError> {
        Self::from_toml_with_overrides(text, &[])
    }

    /// The resolved configuration as TOML; parsing it back gives an identical `Config`.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a validated Config always serialises")
    }

    /// Checks ranges of a `Config` built in code, and the cross-key constraints.
    pub fn validate(&self) -> Result<(), ConfigError> {
        // TOML integers are i64: a larger seed cannot be written to config.toml.
        if self.seed > i64::MAX as u64 {
            return Err(ConfigError::OutOfRange {
                key: "seed".into(),
                value: self.seed.to_string(),
                valid: Kind::Int {
                    lo: 0,
                    hi: i64::MAX,
                }
                .to_string(),
            });
        }
        // Ranges: round-trip through TOML and reuse the table-driven checks.
        let table: toml::Table =
            toml::Table::try_from(self).map_err(|e| ConfigError::Parse(e.to_string()))?;
        check_table(&table)?;
        let inconsistent = |m: String| Err(ConfigError::Inconsistent(m));
        let dt = self.clock.dt;
        if self.robot.sensor_period < dt {
            return inconsistent(format!(
                "robot.sensor_period = {} is shorter than clock.dt = {dt}; it must be >= clock.dt",
                self.robot.sensor_period
            ));
        }
        if dt > self.robot.tau_ctrl {
            return inconsistent(format!(
                "clock.dt = {dt} exceeds robot.tau_ctrl = {}: explicit Euler on Eq. (1) overshoots \
                 (the velocity error is multiplied by 1 - clock.dt/robot.tau_ctrl each step); \
                 clock.dt must be <= robot.tau_ctrl",
                self.robot.tau_ctrl
            ));
        }
        if self.duration < dt {
            return inconsistent(format!(
                "duration = {} is shorter than clock.dt = {dt}",
                self.duration
            ));
        }
        let steps = self.duration / dt;
        if steps > 1e10 {
            return inconsistent(format!(
                "duration / clock.dt = {steps:.3e} steps; at most 1e10 are allowed"
            ));
        }
        let iv = self.record.interval;
        if iv > 0.0 {
            let k = iv / dt;
            if iv < dt || (k - k.round()).abs() > 1e-6 * k.max(1.0) {
                return inconsistent(format!(
                    "record.interval = {iv} must be 0 or a whole multiple of clock.dt = {dt}"
                ));
            }
        }
        if self.space.dims == 2
            && (self.target.position[2] != 0.0 || self.target.velocity[2] != 0.0)
        {
            return inconsistent(
                "space.dims = 2 but target.position or target.velocity has a non-zero z; set z = 0 or space.dims = 3"
                    .to_string(),
            );
        }
        Ok(())
    }

    /// The target position at simulated time `t`: it rests at `target.position` until
    /// `target.moves_after`, then moves at `target.velocity`.
    pub fn target_at(&self, t: f64) -> crate::Vec3 {
        let p = crate::vecmath::v3(self.target.position);
        let moving = (t - self.target.moves_after).max(0.0);
        p + crate::vecmath::v3(self.target.velocity) * moving
    }

    /// Number of dimensions as a usize (2 or 3).
    pub fn dims(&self) -> usize {
        self.space.dims as usize
    }

    /// Number of world steps in the run: `round(duration / dt)`.
    pub fn total_steps(&self) -> u64 {
        (self.duration / self.clock.dt).round() as u64
    }

    /// Steps between recorded rows, or `None` when recording is off.
    pub fn record_every(&self) -> Option<u64> {
        if self.record.interval > 0.0 {
            Some(((self.record.interval / self.clock.dt).round() as u64).max(1))
        } else {
            None
        }
    }

    /// Simulated time of world step `k`: `k / (1/dt)` when `1/dt` is a whole number
    /// (so that step 6130 at dt = 0.01 is exactly the double nearest 61.3), else `k dt`.
    pub fn time_of(&self, step: u64) -> f64 {
        let per_s = 1.0 / self.clock.dt;
        if (per_s - per_s.round()).abs() < 1e-9 * per_s {
            step as f64 / per_s.round()
        } else {
            step as f64 * self.clock.dt
        }
    }

    /// The first world step at or after simulated time `t` (never before `after + 1` if
    /// given): ticks fall on the step grid (DESIGN §4).
    pub fn step_at_or_after(&self, t: f64) -> u64 {
        let k = (t / self.clock.dt - 1e-9).ceil();
        if k <= 0.0 {
            0
        } else if k >= u64::MAX as f64 {
            u64::MAX
        } else {
            k as u64
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn empty_file_gives_paper_defaults() {
        let c = Config::from_toml("").unwrap();
        assert_eq!(c, Config::default());
        assert_eq!(c.robot.tau_ctrl, 1.0);
        assert_eq!(c.radio.range, 50.0);
        assert_eq!(c.flocking.friction, 20.0);
        assert_eq!(c.target.r_com, 12.3);
        assert_eq!(c.total_steps(), 60_000);
        assert_eq!(c.record_every(), Some(10));
    }

    #[test]
    fn every_key_in_the_table_is_a_field_and_vice_versa() {
        let table = toml::Table::try_from(Config::default()).unwrap();
        let mut fields = Vec::new();
        for (k, v) in &table {
            match v {
                Value::Table(inner) => fields.extend(inner.keys().map(|ik| format!("{k}.{ik}"))),
                _ => fields.push(k.clone()),
            }
        }
        let mut keys: Vec<String> = KEYS.iter().map(|s| s.key.to_string()).collect();
        fields.sort();
        keys.sort();
        assert_eq!(fields, keys);
    }

    #[test]
    fn resolved_config_round_trips() {
        let c = Config::from_toml_with_overrides(
            "agents = 33\n[radio]\ndelay = 0.3\n",
            &[
                "clock.phase=sync".into(),
                "seed=77".into(),
                "target.position=[1.5, 2, 0]".into(),
            ],
        )
        .unwrap();
        assert_eq!(c.agents, 33);
        assert_eq!(c.seed, 77);
        assert_eq!(c.clock.phase, Phase::Sync);
        assert_eq!(c.target.position, [1.5, 2.0, 0.0]);
        let again = Config::from_toml(&c.to_toml()).unwrap();
        assert_eq!(again, c);
    }

    #[test]
    fn integers_are_accepted_for_float_keys() {
        let c = Config::from_toml("duration = 60\n[flocking]\nfriction = 100\n").unwrap();
        assert_eq!(c.duration, 60.0);
        assert_eq!(c.flocking.friction, 100.0);
    }

    #[test]
    fn target_rests_then_moves() {
        let mut c = Config::default();
        c.target.velocity = [2.0, 0.0, 0.0];
        c.target.moves_after = 10.0;
        assert_eq!(c.target_at(5.0).x, 100.0);
        assert_eq!(c.target_at(10.0).x, 100.0);
        assert_eq!(c.target_at(15.0).x, 110.0);
    }

    #[test]
    fn step_times_are_the_nearest_doubles() {
        let c = Config::default();
        assert_eq!(c.time_of(6130), 61.3);
        assert_eq!(c.time_of(30), 0.3);
        assert_eq!(c.time_of(60_000), 600.0);
    }

    #[test]
    fn step_grid_rounds_up_robustly() {
        let c = Config::default();
        assert_eq!(c.step_at_or_after(0.0), 0);
        assert_eq!(
            c.step_at_or_after(0.2),
            20,
            "0.2/0.01 is 20.000000000000004 in f64"
        );
        assert_eq!(c.step_at_or_after(0.2001), 21);
        assert_eq!(c.step_at_or_after(-1.0), 0);
    }

    fn err(text: &str) -> String {
        Config::from_toml(text).unwrap_err().to_string()
    }

    #[test]
    fn a_step_longer_than_tau_ctrl_is_refused_naming_both_keys() {
        // Euler multiplies the velocity error by 1 - dt/τ each step: dt = τ is the last
        // step that does not overshoot, so it is accepted, and anything longer is not.
        let ok = Config::from_toml(
            "[robot]\ntau_ctrl = 0.05\nsensor_period = 0.2\n[clock]\ndt = 0.05\n",
        );
        assert!(ok.is_ok(), "{ok:?}");
        let e = err("[robot]\ntau_ctrl = 0.04\n[clock]\ndt = 0.05\n");
        assert!(
            e.contains("clock.dt = 0.05")
                && e.contains("robot.tau_ctrl = 0.04")
                && e.contains("<= robot.tau_ctrl"),
            "{e}"
        );
    }

    #[test]
    fn broadcast_at_defaults_to_the_sensing_instant_and_takes_command() {
        assert_eq!(Config::default().radio.broadcast_at, BroadcastAt::Sense);
        let c = Config::from_toml("[radio]\nbroadcast_at = \"command\"\n").unwrap();
        assert_eq!(c.radio.broadcast_at, BroadcastAt::Command);
        let e = err("[radio]\nbroadcast_at = \"later\"\n");
        assert!(
            e.contains("radio.broadcast_at") && e.contains("sense, command"),
            "{e}"
        );
    }

    #[test]
    fn errors_name_key_value_and_range() {
        let e = err("[robot]\ntau_ctrl = -1.0\n");
        assert!(
            e.contains("robot.tau_ctrl") && e.contains("-1") && e.contains("(0, 1000]"),
            "{e}"
        );
        let e = err("[robot]\ntau = 1.0\n");
        assert!(e.contains("robot.tau") && e.contains("tau_ctrl"), "{e}");
        let e = err("agents = \"ten\"\n");
        assert!(e.contains("agents") && e.contains("integer"), "{e}");
        let e = err("[radio]\nloss = nan\n");
        assert!(e.contains("radio.loss") && e.contains("nan"), "{e}");
        let e = err("[clock]\nphase = \"sometimes\"\n");
        assert!(
            e.contains("clock.phase") && e.contains("sync, random"),
            "{e}"
        );
        let e = err("[clock]\ndt = 0.5\n");
        assert!(e.contains("sensor_period"), "{e}");
        let e = err("[record]\ninterval = 0.015\n");
        assert!(e.contains("record.interval"), "{e}");
        let e = err("robot = 3\n");
        assert!(e.contains("robot") && e.contains("tau_ctrl"), "{e}");
        let e = err("[target]\nposition = [1, 2]\n");
        assert!(
            e.contains("target.position") && e.contains("3 numbers"),
            "{e}"
        );
        let e = err("[target]\nposition = [1, 2, 3]\n");
        assert!(e.contains("space.dims"), "{e}");
        let e = err("agents = \n");
        assert!(e.contains("parse"), "{e}");
    }

    #[test]
    fn validate_names_a_seed_too_large_for_toml() {
        let mut c = Config::default();
        c.seed = u64::MAX;
        let e = c.validate().unwrap_err().to_string();
        assert!(e.contains("seed") && e.contains("out of range"), "{e}");
    }

    #[test]
    fn bad_overrides_are_named() {
        let o = |s: &str| {
            Config::from_toml_with_overrides("", &[s.to_string()])
                .unwrap_err()
                .to_string()
        };
        assert!(o("radio.delay").contains("key=value"));
        assert!(o("radio.dely=1").contains("radio.dely"));
        let e = o("radio.delay=-1");
        assert!(e.contains("radio.delay") && e.contains("-1"), "{e}");
        let e = o("clock.mode=fast");
        assert!(e.contains("clock.mode") && e.contains("lockstep"), "{e}");
    }

    /// The valid range of a key, written by hand from README's configuration table and
    /// the messages users see, not read from [`KEYS`].
    enum Valid {
        /// `lo` is excluded when `lo_open`; `hi` is always included.
        Float {
            lo: f64,
            lo_open: bool,
            hi: f64,
            text: &'static str,
        },
        Int {
            lo: i64,
            hi: i64,
            text: &'static str,
        },
        Choice(&'static [&'static str], &'static str),
        Vec3(f64, &'static str),
    }

    const fn open(lo: f64, hi: f64, text: &'static str) -> Valid {
        Valid::Float {
            lo,
            lo_open: true,
            hi,
            text,
        }
    }

    const fn shut(lo: f64, hi: f64, text: &'static str) -> Valid {
        Valid::Float {
            lo,
            lo_open: false,
            hi,
            text,
        }
    }

    /// Every key and its valid range (the lengths r_min, R and the two sigmoid widths
    /// have the 1 mm floor `LENGTH_FLOOR`).
    const VALID: &[(&str, Valid)] = &[
        (
            "scenario",
            Valid::Choice(
                &["flocking", "target", "hover"],
                "one of flocking, target, hover",
            ),
        ),
        (
            "agents",
            Valid::Int {
                lo: 1,
                hi: 100_000,
                text: "an integer in [1, 100000]",
            },
        ),
        ("duration", open(0.0, 1e7, "a number in (0, 10000000]")),
        (
            "seed",
            Valid::Int {
                lo: 0,
                hi: 9_223_372_036_854_775_807, // 2^63 − 1
                text: "an integer in [0, 9223372036854775807]",
            },
        ),
        ("robot.tau_ctrl", open(0.0, 1e3, "a number in (0, 1000]")),
        ("robot.a_max", open(0.0, 1e3, "a number in (0, 1000]")),
        ("robot.v_max", open(0.0, 1e3, "a number in (0, 1000]")),
        (
            "robot.sensor_period",
            open(0.0, 1e3, "a number in (0, 1000]"),
        ),
        ("robot.gps_sigma", shut(0.0, 1e3, "a number in [0, 1000]")),
        ("robot.outer_noise", shut(0.0, 1e3, "a number in [0, 1000]")),
        ("radio.range", shut(0.0, 1e6, "a number in [0, 1000000]")),
        ("radio.delay", shut(0.0, 1e3, "a number in [0, 1000]")),
        ("radio.jitter", shut(0.0, 1e3, "a number in [0, 1000]")),
        ("radio.loss", shut(0.0, 1.0, "a number in [0, 1]")),
        (
            "radio.neighbour_timeout",
            open(0.0, 1e6, "a number in (0, 1000000]"),
        ),
        (
            "radio.broadcast_at",
            Valid::Choice(&["sense", "command"], "one of sense, command"),
        ),
        ("flocking.v_flock", shut(0.0, 1e3, "a number in [0, 1000]")),
        (
            "flocking.repulsion",
            shut(0.0, 1e3, "a number in [0, 1000]"),
        ),
        ("flocking.r0", shut(0.0, 1e4, "a number in [0, 10000]")),
        (
            "flocking.friction",
            shut(0.0, 1e6, "a number in [0, 1000000]"),
        ),
        (
            "flocking.r_min",
            shut(1e-3, 1e4, "a number in [0.001, 10000]"),
        ),
        (
            "flocking.arena_size",
            shut(1e-3, 1e7, "a number in [0.001, 10000000]"),
        ),
        ("flocking.shill", shut(0.0, 1e3, "a number in [0, 1000]")),
        (
            "flocking.wall_width",
            shut(1e-3, 1e4, "a number in [0.001, 10000]"),
        ),
        ("target.v0", shut(0.0, 1e3, "a number in [0, 1000]")),
        ("target.r_com", shut(0.0, 1e6, "a number in [0, 1000000]")),
        ("target.r_trg", shut(0.0, 1e6, "a number in [0, 1000000]")),
        (
            "target.transition",
            shut(1e-3, 1e4, "a number in [0.001, 10000]"),
        ),
        (
            "target.position",
            Valid::Vec3(1e7, "an array of 3 numbers, each in [-10000000, 10000000]"),
        ),
        (
            "target.velocity",
            Valid::Vec3(1e3, "an array of 3 numbers, each in [-1000, 1000]"),
        ),
        (
            "target.moves_after",
            shut(0.0, 1e7, "a number in [0, 10000000]"),
        ),
        (
            "clock.mode",
            Valid::Choice(&["lockstep", "realtime"], "one of lockstep, realtime"),
        ),
        ("clock.dt", open(0.0, 1.0, "a number in (0, 1]")),
        ("clock.speed", open(0.0, 1e6, "a number in (0, 1000000]")),
        (
            "clock.phase",
            Valid::Choice(&["sync", "random"], "one of sync, random"),
        ),
        ("clock.drift_ppm", shut(0.0, 1e5, "a number in [0, 100000]")),
        ("clock.jitter", shut(0.0, 1e3, "a number in [0, 1000]")),
        (
            "clock.agent_timeout",
            open(0.0, 3600.0, "a number in (0, 3600]"),
        ),
        (
            "record.interval",
            shut(0.0, 1e6, "a number in [0, 1000000]"),
        ),
        (
            "record.steady_after",
            shut(0.0, 1e7, "a number in [0, 10000000]"),
        ),
        (
            "space.dims",
            Valid::Int {
                lo: 2,
                hi: 3,
                text: "an integer in [2, 3]",
            },
        ),
        ("init.size", open(0.0, 1e7, "a number in (0, 10000000]")),
        (
            "metrics.collision_distance",
            shut(0.0, 1e6, "a number in [0, 1000000]"),
        ),
    ];

    /// The value of a dotted key in a TOML table.
    fn lookup<'a>(table: &'a toml::Table, key: &str) -> Option<&'a Value> {
        match key.split_once('.') {
            None => table.get(key),
            Some((sec, leaf)) => table.get(sec)?.as_table()?.get(leaf),
        }
    }

    /// Parses a file that sets `key = value` on a configuration where no cross-key rule
    /// can fire: 3D (so a target z is allowed), recording off (no multiple of `clock.dt`),
    /// and, when the key bounds the step from above or below, a step and a duration
    /// that keep `clock.dt <= robot.tau_ctrl, robot.sensor_period, duration` and
    /// `duration / clock.dt <= 1e10`.
    fn probe(key: &str, value: Value) -> Result<Config, ConfigError> {
        let mut base = Config::default();
        base.space.dims = 3;
        base.record.interval = 0.0;
        let x = as_number(&value).filter(|x| *x > 0.0);
        match (key, x) {
            ("clock.dt", Some(x)) => {
                // Up to dt = 1: τ = t_s = 1, and duration = dt (one step).
                base.robot.tau_ctrl = 1.0;
                base.robot.sensor_period = 1.0;
                base.duration = x;
            }
            ("duration" | "robot.tau_ctrl" | "robot.sensor_period", Some(x)) if x < 0.01 => {
                // A step no longer than the value, and one step in the run.
                base.clock.dt = x;
                base.duration = x;
            }
            _ => {}
        }
        let mut table = toml::Table::try_from(&base).unwrap();
        match key.split_once('.') {
            None => {
                table.insert(key.to_string(), value);
            }
            Some((sec, leaf)) => {
                let Some(Value::Table(inner)) = table.get_mut(sec) else {
                    panic!("no [{sec}] table");
                };
                inner.insert(leaf.to_string(), value);
            }
        }
        Config::from_toml(&table.to_string())
    }

    /// `key = value` is accepted and the parsed configuration holds exactly `value`.
    fn accepted(key: &str, value: Value) {
        let cfg = probe(key, value.clone())
            .unwrap_or_else(|e| panic!("{key} = {value} must be accepted: {e}"));
        let back = toml::Table::try_from(&cfg).unwrap();
        let got = lookup(&back, key).unwrap();
        // Integers written for float keys come back as floats.
        let same = match (got, &value) {
            (Value::Float(a), Value::Integer(b)) => *a == *b as f64,
            (Value::Float(a), Value::Float(b)) => a.to_bits() == b.to_bits(),
            (Value::Array(a), Value::Array(b)) => {
                a.iter().zip(b).all(|(a, b)| as_number(a) == as_number(b))
            }
            (a, b) => a == b,
        };
        assert!(same, "{key} = {value} was read as {got}");
    }

    /// `key = value` is refused as out of range, naming the key and `valid`.
    fn refused(key: &str, value: Value, valid: &str) {
        match probe(key, value.clone()) {
            Err(e @ ConfigError::OutOfRange { .. }) => {
                let ConfigError::OutOfRange {
                    key: k, valid: v, ..
                } = &e
                else {
                    unreachable!()
                };
                assert_eq!((k.as_str(), v.as_str()), (key, valid), "{key} = {value}");
                let msg = e.to_string();
                assert!(msg.contains(key) && msg.contains(valid), "{msg}");
            }
            other => panic!("{key} = {value} must be refused as out of range, got {other:?}"),
        }
    }

    #[test]
    fn the_hand_table_covers_every_key_once() {
        let mut hand: Vec<&str> = VALID.iter().map(|(k, _)| *k).collect();
        let mut table: Vec<&str> = KEYS.iter().map(|s| s.key).collect();
        hand.sort();
        table.sort();
        assert_eq!(hand, table);
        hand.dedup();
        assert_eq!(hand.len(), KEYS.len());
    }

    #[test]
    fn every_range_holds_exactly_at_both_ends() {
        let f = Value::Float;
        for (key, valid) in VALID {
            match *valid {
                Valid::Float {
                    lo,
                    lo_open,
                    hi,
                    text,
                } => {
                    if lo_open {
                        // The smallest double above lo is in, lo itself is out.
                        accepted(key, f(lo.next_up()));
                        refused(key, f(lo), text);
                    } else {
                        accepted(key, f(lo));
                        refused(key, f(lo.next_down()), text);
                    }
                    accepted(key, f(hi));
                    refused(key, f(hi.next_up()), text);
                    refused(key, f(f64::INFINITY), text);
                    refused(key, f(f64::NAN), text);
                }
                Valid::Int { lo, hi, text } => {
                    accepted(key, Value::Integer(lo));
                    accepted(key, Value::Integer(hi));
                    refused(key, Value::Integer(lo - 1), text);
                    if hi < i64::MAX {
                        refused(key, Value::Integer(hi + 1), text);
                    }
                }
                Valid::Choice(choices, text) => {
                    for c in choices {
                        accepted(key, Value::String(c.to_string()));
                    }
                    refused(key, Value::String("bogus".into()), text);
                    // Choices are case-sensitive.
                    refused(key, Value::String(choices[0].to_uppercase()), text);
                }
                Valid::Vec3(max, text) => {
                    for axis in 0..3 {
                        for sign in [1.0, -1.0] {
                            let at = |x: f64| {
                                let mut a = vec![Value::Float(0.0); 3];
                                a[axis] = Value::Float(sign * x);
                                Value::Array(a)
                            };
                            accepted(key, at(max));
                            refused(key, at(max.next_up()), text);
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn a_seed_past_the_toml_integers_is_refused_naming_the_range() {
        // 2^63 cannot be written in TOML; a `Config` built in code is checked all the same.
        let mut c = Config::default();
        c.seed = 9_223_372_036_854_775_807;
        assert_eq!(c.validate(), Ok(()));
        c.seed = 9_223_372_036_854_775_808;
        let e = c.validate().unwrap_err().to_string();
        assert!(
            e.contains("seed") && e.contains("[0, 9223372036854775807]"),
            "{e}"
        );
    }

    /// `validate` on the paper's defaults changed by `f`.
    fn check(f: impl FnOnce(&mut Config)) -> Result<(), ConfigError> {
        let mut c = Config::default();
        f(&mut c);
        c.validate()
    }

    /// The error is `Inconsistent` and its message holds every one of `needles`.
    fn inconsistent(r: Result<(), ConfigError>, needles: &[&str]) {
        match r {
            Err(ConfigError::Inconsistent(m)) => {
                for n in needles {
                    assert!(m.contains(n), "{m:?} does not name {n:?}");
                }
            }
            other => panic!("expected an inconsistency naming {needles:?}, got {other:?}"),
        }
    }

    #[test]
    fn the_run_is_at_least_one_step_long() {
        // dt = 0.01 (defaults): duration = dt is one step.
        assert_eq!(check(|c| c.duration = 0.01), Ok(()));
        inconsistent(
            check(|c| c.duration = 0.01f64.next_down()),
            &["duration = 0.009999999999999998", "clock.dt = 0.01"],
        );
    }

    #[test]
    fn the_run_is_at_most_1e10_steps_long() {
        // dt = 2^-10 = 0.0009765625 s and duration = 9765625 s = 5^10 s, both exact:
        // duration / dt = 5^10 · 2^10 = 10^10 exactly. Recording every 0.125 s = 128 steps.
        let at = |c: &mut Config| {
            c.clock.dt = 0.0009765625;
            c.record.interval = 0.125;
            c.duration = 9765625.0;
        };
        assert_eq!(check(at), Ok(()));
        // One double more: 9765625.000000002 · 1024 = 10000000000.000002 > 1e10.
        inconsistent(
            check(|c| {
                at(c);
                c.duration = 9765625f64.next_up();
            }),
            &["duration / clock.dt", "at most 1e10"],
        );
    }

    #[test]
    fn the_step_is_at_most_tau_ctrl() {
        let at = |c: &mut Config| {
            c.robot.tau_ctrl = 0.05;
            c.clock.dt = 0.05; // record.interval 0.1 = 2 steps, t_s 0.2 = 4 steps
        };
        assert_eq!(check(at), Ok(()));
        inconsistent(
            check(|c| {
                at(c);
                c.robot.tau_ctrl = 0.05f64.next_down();
            }),
            &["clock.dt = 0.05", "robot.tau_ctrl = 0.049999999999999996"],
        );
    }

    #[test]
    fn the_sensor_period_is_at_least_one_step() {
        assert_eq!(check(|c| c.robot.sensor_period = 0.01), Ok(()));
        inconsistent(
            check(|c| c.robot.sensor_period = 0.01f64.next_down()),
            &[
                "robot.sensor_period = 0.009999999999999998",
                "clock.dt = 0.01",
            ],
        );
    }

    #[test]
    fn the_record_interval_is_off_or_a_whole_number_of_steps() {
        // dt = 0.01: 0 (off), 0.01 (1 step), 0.03 (3 steps) are fine.
        for iv in [0.0, 0.01, 0.03] {
            assert_eq!(check(|c| c.record.interval = iv), Ok(()), "{iv}");
        }
        // 1.5 steps, and half a step.
        for iv in [0.015, 0.005] {
            inconsistent(
                check(|c| c.record.interval = iv),
                &[
                    &format!("record.interval = {iv}"),
                    "multiple of clock.dt = 0.01",
                ],
            );
        }
    }

    #[test]
    fn a_planar_run_has_its_target_in_the_plane() {
        let needles = &["space.dims = 2", "non-zero z"];
        inconsistent(check(|c| c.target.position = [100.0, 0.0, 1.0]), needles);
        inconsistent(check(|c| c.target.velocity = [1.0, 0.0, 0.5]), needles);
        // The same targets in 3D, and in-plane ones in 2D, are fine.
        assert_eq!(
            check(|c| {
                c.space.dims = 3;
                c.target.position = [100.0, 0.0, 1.0];
                c.target.velocity = [1.0, 0.0, 0.5];
            }),
            Ok(())
        );
        assert_eq!(
            check(|c| {
                c.target.position = [100.0, -3.0, 0.0];
                c.target.velocity = [1.0, 2.0, 0.0];
            }),
            Ok(())
        );
    }
}
