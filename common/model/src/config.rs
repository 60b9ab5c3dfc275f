//! The run configuration: every key of docs/DESIGN.md §5 with the paper's defaults, strict
//! validation, `--set key=value` overrides, and the resolved TOML that reproduces a run.
//!
//! Validation is table-driven ([`KEYS`]): each key has one kind and one valid range, and
//! every error names the key, the value given and what is valid. Not for: deciding what
//! the parameters mean (the world and agent crates do that).

use serde::{Deserialize, Serialize};

mod error;
mod keys;
mod suggest;
mod validate;

pub use error::ConfigError;
pub use keys::{KeySpec, Kind, CONTROLLERS, KEYS, LENGTH_FLOOR};
pub use suggest::did_you_mean;
pub use validate::apply_override;
use validate::check_table;

/// Which experiment to run; decides the initial condition, and the controller when
/// `agent.controller = "paper"`.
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

/// How simulated time relates to the wall clock (docs/DESIGN.md §2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ClockMode {
    /// The world waits for every due agent's answer: simulated time only.
    Lockstep,
    /// The world wakes each agent at its tick, paced to the wall clock, and takes what
    /// has arrived by the end of the step.
    Realtime,
    /// Free-running: every agent process ticks on its own OS timer and reads its fix
    /// and radio inbox when it fires; the world, paced to the wall clock, never wakes
    /// or waits for an agent and takes each agent's newest command every step.
    Free,
}

impl ClockMode {
    /// The name used in config files and in `summary.json`'s `engine`.
    pub fn name(self) -> &'static str {
        match self {
            ClockMode::Lockstep => "lockstep",
            ClockMode::Realtime => "realtime",
            ClockMode::Free => "free",
        }
    }

    /// Whether simulated time is paced to the wall clock (realtime and free).
    pub fn is_paced(self) -> bool {
        self != ClockMode::Lockstep
    }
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

/// When a robot's radio broadcast leaves, and what it carries (docs/DESIGN.md §3).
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

/// The agents' velocity at t = 0 (`init.velocity`, docs/DESIGN.md §4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum InitVelocity {
    /// The scenario's: `flocking` at v_flock in random directions, `target` and `hover`
    /// at rest.
    #[default]
    Scenario,
    /// Every scenario at `flocking.v_flock` in random directions.
    Flock,
    /// Every scenario at rest.
    Rest,
}

/// Which GPS error a radio message carries (`radio.message_error`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MessageError {
    /// The sender's own fix: true state plus the error of the receiver it flies with
    /// (the paper's Eq. 7 and 10, `x_j + x_j^s`).
    #[default]
    Own,
    /// The sender's true state at its fix plus a second error process of the same law
    /// (robotsim's model): every receiver sees the same error for one sender, and it
    /// differs from the sender's own.
    Independent,
}

/// Which distance decides whether a copy is received (`radio.range_test`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RangeTest {
    /// The true distance between sender and receiver when the message is sent.
    #[default]
    Send,
    /// The true distance between the receiver and the sender when the copy arrives
    /// (robotsim's).
    Current,
}

/// When the GPS error process moves on (`robot.gps_update`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum GpsUpdate {
    /// Every world step (`clock.dt`).
    #[default]
    Step,
    /// Once per sensor tick of the robot, when its fix is taken, over the time since the
    /// previous update; held in between (robotsim's, at t_GPS).
    Tick,
}

/// The GPS error at t = 0 (`robot.gps_start`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum GpsStart {
    /// Drawn from the process's stationary law.
    #[default]
    Stationary,
    /// Exactly zero (robotsim's).
    Zero,
}

macro_rules! default_check {
    ($($t:ty),*) => {$(
        impl $t {
            /// Whether this is the default, which `config.toml` leaves out (see
            /// [`DEFAULTS_NOT_WRITTEN`]).
            pub fn is_default(&self) -> bool {
                *self == <$t>::default()
            }
        }
    )*};
}
default_check!(
    InitVelocity,
    MessageError,
    RangeTest,
    GpsUpdate,
    GpsStart,
    Magnitude
);

/// Whether `vasarhelyi.v_rep` holds its default, 0 (no cap), which `config.toml` leaves
/// out.
fn is_no_cap(v_rep: &f64) -> bool {
    *v_rep == 0.0
}

/// Keys that `config.toml` leaves out while they hold their default, with that default
/// as TOML text: added after run directories existed, they keep a default run's files
/// byte for byte what they were, and a reader of an older `config.toml` takes the value
/// from here (the behaviour before the key existed).
pub const DEFAULTS_NOT_WRITTEN: &[(&str, &str)] = &[
    ("init.velocity", "\"scenario\""),
    ("radio.message_error", "\"own\""),
    ("radio.range_test", "\"send\""),
    ("robot.gps_update", "\"step\""),
    ("robot.gps_start", "\"stationary\""),
    ("vasarhelyi.magnitude", "\"cap\""),
    ("vasarhelyi.v_rep", "0.0"),
];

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
    /// When the GPS error moves on: every step or at each sensor tick.
    #[serde(skip_serializing_if = "GpsUpdate::is_default")]
    pub gps_update: GpsUpdate,
    /// The GPS error at t = 0: stationary or zero.
    #[serde(skip_serializing_if = "GpsStart::is_default")]
    pub gps_start: GpsStart,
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
            gps_update: GpsUpdate::Step,
            gps_start: GpsStart::Stationary,
        }
    }
}

/// The radio medium (docs/DESIGN.md §3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Radio {
    /// r_c (m): communication range, checked on true positions at send time (or on
    /// arrival, `range_test`).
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
    /// Which GPS error a message carries: the sender's own or an independent one.
    #[serde(skip_serializing_if = "MessageError::is_default")]
    pub message_error: MessageError,
    /// Range test on the distance at send time or at arrival.
    #[serde(skip_serializing_if = "RangeTest::is_default")]
    pub range_test: RangeTest,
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
            message_error: MessageError::Own,
            range_test: RangeTest::Send,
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

/// The flocking model of Vásárhelyi et al. 2018 (Science Robotics 3, eaat3536), run by the
/// `vasarhelyi2018` controller: its eleven optimised parameters and its v_flock, in the
/// model's units, with the published optimised values as defaults. The arena is the
/// square (cube) of side `flocking.arena_size` centred on the origin, the same arena as
/// the 2014 flocking's Eq. (5); the speed cap of Eq. (11) is `robot.v_max`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Vasarhelyi {
    /// v_flock (m/s): the magnitude of the self-propulsion term, Eq. (10).
    pub v_flock: f64,
    /// r_0^rep (m): range of the linear repulsion, Eq. (2).
    pub r0_rep: f64,
    /// p^rep (1/s): gain of the linear repulsion, Eq. (2).
    pub p_rep: f64,
    /// r_0^frict (m): stopping-point offset of the alignment's braking curve, Eq. (4).
    pub r0_frict: f64,
    /// C^frict (dimensionless): the share of the excess velocity difference the
    /// alignment removes, Eq. (6).
    pub c_frict: f64,
    /// v^frict (m/s): velocity slack, the difference always tolerated, Eq. (4).
    pub v_frict: f64,
    /// p^frict (1/s): gain of the alignment's braking curve (linear branch), Eq. (4-5).
    pub p_frict: f64,
    /// a^frict (m/s²): acceleration of the alignment's braking curve (square-root
    /// branch), Eq. (4-5).
    pub a_frict: f64,
    /// r_0^shill (m): stopping-point offset of the walls' braking curve, Eq. (8).
    pub r0_shill: f64,
    /// v^shill (m/s): speed of the shill agents, moving inwards from the walls, Eq. (9).
    pub v_shill: f64,
    /// p^shill (1/s): gain of the walls' braking curve, Eq. (8).
    pub p_shill: f64,
    /// a^shill (m/s²): acceleration of the walls' braking curve, Eq. (8).
    pub a_shill: f64,
    /// What bounds the magnitude of the summed desired velocity: the paper's cap at
    /// `robot.v_max` (Eq. 11) or robotsim's rescale to exactly v_flock.
    #[serde(skip_serializing_if = "Magnitude::is_default")]
    pub magnitude: Magnitude,
    /// V_Rep (m/s): robotsim's cap on each pair's repulsion, `min(p^rep (r_0^rep − r_ij),
    /// V_Rep)`; 0 means no cap, the paper's Eq. (2).
    #[serde(skip_serializing_if = "is_no_cap")]
    pub v_rep: f64,
}

/// How the 2018 controller bounds the magnitude of its summed desired velocity ṽ_i^d
/// (`vasarhelyi.magnitude`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Magnitude {
    /// Eq. (11) of the paper: `ṽ/|ṽ| min(|ṽ|, v^max)`, the Agent's cap at `robot.v_max`;
    /// anything from 0 to v_max.
    #[default]
    Cap,
    /// robotsim's `CutOffMode = false`: `v^flock ṽ/|ṽ|` whatever |ṽ| is (zero for ṽ = 0).
    Rescale,
}

impl Default for Vasarhelyi {
    /// The optimised values for v_flock = 4 m/s (docs/EXPERIMENTS.md, *The 2018 model*).
    fn default() -> Self {
        Vasarhelyi {
            v_flock: 4.0,
            r0_rep: 25.6,
            p_rep: 0.13,
            r0_frict: 85.3,
            c_frict: 0.05,
            v_frict: 0.63,
            p_frict: 3.2,
            a_frict: 4.16,
            r0_shill: 0.3,
            v_shill: 13.6,
            p_shill: 3.55,
            a_shill: 3.02,
            magnitude: Magnitude::Cap,
            v_rep: 0.0,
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

/// The agents' on-board software (the `[agent]` table).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AgentSection {
    /// Which controller every agent runs, by its name in the agent crate's registry
    /// (`swarm_agent::controllers`): `paper` (the scenario's controller of the paper:
    /// flocking for `flocking`, target tracking for `target` and `hover`) or one
    /// controller by name. The names are the choices of `agent.controller` in [`KEYS`].
    pub controller: String,
}

impl Default for AgentSection {
    fn default() -> Self {
        AgentSection {
            controller: "paper".to_string(),
        }
    }
}

/// Time model and sensor clocks (docs/DESIGN.md §2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Clock {
    pub mode: ClockMode,
    /// World integration step (s).
    pub dt: f64,
    /// Realtime and free pacing: simulated seconds per wall second.
    pub speed: f64,
    pub phase: Phase,
    /// Per-agent clock rate error, drawn once, uniform in `[-drift_ppm, drift_ppm]`.
    pub drift_ppm: f64,
    /// Per-tick Gaussian noise on the tick instant, standard deviation (s).
    pub jitter: f64,
    /// Wall seconds an agent may stay silent before its robot goes on failsafe (lockstep:
    /// how long the world waits for an answer; realtime and free: since its last one).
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
    /// The velocity at t = 0: the scenario's, v_flock in random directions, or rest.
    #[serde(skip_serializing_if = "InitVelocity::is_default")]
    pub velocity: InitVelocity,
}

impl Default for Init {
    fn default() -> Self {
        Init {
            size: 35.0,
            velocity: InitVelocity::Scenario,
        }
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
    pub vasarhelyi: Vasarhelyi,
    pub target: Target,
    pub agent: AgentSection,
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
            vasarhelyi: Vasarhelyi::default(),
            target: Target::default(),
            agent: AgentSection::default(),
            clock: Clock::default(),
            record: Record::default(),
            space: Space::default(),
            init: Init::default(),
            metrics: Metrics::default(),
        }
    }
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
        let cfg: Config = Config::deserialize(toml::Value::Table(table))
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
        // The GPS error's explicit Euler–Maruyama step: clock.dt, or t_s under "tick".
        let sigma = self.robot.gps_sigma;
        let (h, by, update) = match self.robot.gps_update {
            GpsUpdate::Step => (dt, "clock.dt", "step"),
            GpsUpdate::Tick => (self.robot.sensor_period, "robot.sensor_period", "tick"),
        };
        let h_max = crate::gps_law::gps_max_step(sigma);
        if h >= h_max {
            return inconsistent(format!(
                "robot.gps_sigma = {sigma} with robot.gps_update = \"{}\" steps the GPS error \
                 (Appendix B) by {by} = {h} s, where its explicit Euler step grows without bound: \
                 the step must be shorter than lambda_s/D_s = {h_max:.4} s; lower robot.gps_sigma \
                 below {:.4} or {by} below {h_max:.4} s",
                update,
                crate::gps_law::gps_max_sigma(h)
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
    pub fn target_at(&self, t: f64) -> crate::vecmath::Vec3 {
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
    /// given): ticks fall on the step grid (docs/DESIGN.md §4).
    pub fn step_at_or_after(&self, t: f64) -> u64 {
        ceil_u64(t / self.clock.dt - 1e-9)
    }
}

/// `x.ceil() as u64`, bit for bit (0 for NaN and `x <= 0`, `u64::MAX` from 2^64 up),
/// without the call to libm's `ceil` that the baseline x86-64 target makes: the radio
/// and the world take it once per radio copy.
#[inline]
pub fn ceil_u64(x: f64) -> u64 {
    // Below 2^52 a double may have a fraction; from 2^52 up every double is whole.
    if x > 0.0 && x < 4_503_599_627_370_496.0 {
        let t = x as u64;
        if (t as f64) < x {
            t + 1
        } else {
            t
        }
    } else {
        x as u64
    }
}

#[cfg(test)]
mod tests;
