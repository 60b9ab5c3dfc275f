//! Tests of the configuration: defaults, parsing, every key's range, the cross-key rules.

use super::validate::as_number;
use super::*;
use toml::Value;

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
    // The keys config.toml leaves out at their default are not in it, and are fields.
    for (k, _) in DEFAULTS_NOT_WRITTEN {
        assert!(!fields.iter().any(|f| f == k), "{k} written at its default");
        fields.push(k.to_string());
    }
    let mut keys: Vec<String> = KEYS.iter().map(|s| s.key.to_string()).collect();
    fields.sort();
    keys.sort();
    assert_eq!(fields, keys);
}

/// The value of dotted `key` in a TOML table.
fn at<'a>(t: &'a toml::Table, key: &str) -> Option<&'a Value> {
    let (section, name) = key.split_once('.')?;
    t.get(section)?.as_table()?.get(name)
}

#[test]
fn keys_left_out_at_their_default_are_written_otherwise_and_round_trip() {
    // Byte-identity of a default run's config.toml: none of these keys is in it.
    let text = Config::default().to_toml();
    let written: toml::Table = text.parse().unwrap();
    for (k, default) in DEFAULTS_NOT_WRITTEN {
        assert!(at(&written, k).is_none(), "{k} in {text}");
        // The listed default is the field's default: setting it changes nothing.
        let c = Config::from_toml_with_overrides("", &[format!("{k}={default}")]).unwrap();
        assert_eq!(c, Config::default(), "{k}");
    }
    // Every other value is written, and parses back to the same Config.
    let c = Config::from_toml_with_overrides(
        "",
        &[
            "init.velocity=rest".into(),
            "radio.message_error=independent".into(),
            "radio.range_test=current".into(),
            "robot.gps_update=tick".into(),
            "robot.gps_start=zero".into(),
            "vasarhelyi.magnitude=rescale".into(),
            "vasarhelyi.v_rep=6.2".into(),
        ],
    )
    .unwrap();
    assert_eq!(c.vasarhelyi.magnitude, Magnitude::Rescale);
    assert_eq!(c.vasarhelyi.v_rep, 6.2);
    assert_eq!(c.init.velocity, InitVelocity::Rest);
    assert_eq!(c.radio.message_error, MessageError::Independent);
    assert_eq!(c.radio.range_test, RangeTest::Current);
    assert_eq!(c.robot.gps_update, GpsUpdate::Tick);
    assert_eq!(c.robot.gps_start, GpsStart::Zero);
    let table: toml::Table = c.to_toml().parse().unwrap();
    assert_eq!(at(&table, "init.velocity").unwrap().as_str(), Some("rest"));
    assert_eq!(
        at(&table, "robot.gps_start").unwrap().as_str(),
        Some("zero")
    );
    assert_eq!(
        at(&table, "vasarhelyi.magnitude").unwrap().as_str(),
        Some("rescale")
    );
    assert_eq!(
        at(&table, "vasarhelyi.v_rep").unwrap().as_float(),
        Some(6.2)
    );
    assert_eq!(Config::from_toml(&c.to_toml()).unwrap(), c);
    let flock = Config::from_toml("[init]\nvelocity = \"flock\"\n").unwrap();
    assert_eq!(flock.init.velocity, InitVelocity::Flock);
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
    let ok =
        Config::from_toml("[robot]\ntau_ctrl = 0.05\nsensor_period = 0.2\n[clock]\ndt = 0.05\n");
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
fn a_gps_step_beyond_the_stable_bound_is_refused_naming_the_keys() {
    // λ_s/D_s = 0.1 / (sqrt(2 · 0.1 σ_s)/3): at σ_s = 10 it is 0.2121 s, so a 0.2 s tick
    // is accepted and a 0.25 s one refused; σ_s = 20 gives 0.15 s, refused at a 0.2 s
    // tick but fine at clock.dt = 0.01 (the bound of "step" is 0.01 s at σ_s = 4500).
    let at = |sigma: f64, update: &str, t_s: f64| {
        Config::from_toml(&format!(
            "[robot]\ngps_sigma = {sigma}\ngps_update = \"{update}\"\nsensor_period = {t_s}\n"
        ))
    };
    assert!(at(10.0, "tick", 0.2).is_ok());
    assert!(at(20.0, "step", 0.2).is_ok());
    assert!(at(1000.0, "step", 0.2).is_ok());
    let e = at(10.0, "tick", 0.25).unwrap_err().to_string();
    assert!(
        e.contains("robot.gps_sigma = 10")
            && e.contains("robot.gps_update = \"tick\"")
            && e.contains("robot.sensor_period = 0.25")
            && e.contains("0.2121"),
        "{e}"
    );
    let e = at(20.0, "tick", 0.2).unwrap_err().to_string();
    // σ_s below 9 λ_s / (2 h²) = 0.9 / 0.08 = 11.25 would do.
    assert!(e.contains("below 11.2500"), "{e}");
    let e = err("[robot]\ngps_sigma = 1000\n[clock]\ndt = 0.05\n");
    assert!(e.contains("clock.dt = 0.05") && e.contains("0.0212"), "{e}");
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
fn the_controller_defaults_to_the_papers_and_a_bad_name_lists_the_valid_ones() {
    assert_eq!(Config::default().agent.controller, "paper");
    let c = Config::from_toml("[agent]\ncontroller = \"boids\"\n").unwrap();
    assert_eq!(c.agent.controller, "boids");
    let c = Config::from_toml_with_overrides("", &["agent.controller=tracking".into()]).unwrap();
    assert_eq!(c.agent.controller, "tracking");
    let e = err("[agent]\ncontroller = \"vicsek\"\n");
    assert!(
        e.contains("agent.controller")
            && e.contains("\"vicsek\"")
            && e.contains("paper, flocking, tracking, boids, vasarhelyi2018"),
        "{e}"
    );
    let e = Config::from_toml_with_overrides("", &["agent.controller=none".into()])
        .unwrap_err()
        .to_string();
    assert!(e.contains("agent.controller") && e.contains("paper"), "{e}");
    let e = err("[agent]\nctrl = \"paper\"\n");
    assert!(e.contains("agent.ctrl") && e.contains("controller"), "{e}");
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
    (
        "robot.gps_update",
        Valid::Choice(&["step", "tick"], "one of step, tick"),
    ),
    (
        "robot.gps_start",
        Valid::Choice(&["stationary", "zero"], "one of stationary, zero"),
    ),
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
    (
        "radio.message_error",
        Valid::Choice(&["own", "independent"], "one of own, independent"),
    ),
    (
        "radio.range_test",
        Valid::Choice(&["send", "current"], "one of send, current"),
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
    (
        "vasarhelyi.v_flock",
        shut(0.0, 1e3, "a number in [0, 1000]"),
    ),
    (
        "vasarhelyi.r0_rep",
        shut(0.0, 1e4, "a number in [0, 10000]"),
    ),
    ("vasarhelyi.p_rep", shut(0.0, 1e3, "a number in [0, 1000]")),
    (
        "vasarhelyi.r0_frict",
        shut(-1e4, 1e4, "a number in [-10000, 10000]"),
    ),
    (
        "vasarhelyi.c_frict",
        shut(0.0, 1e3, "a number in [0, 1000]"),
    ),
    (
        "vasarhelyi.v_frict",
        shut(0.0, 1e3, "a number in [0, 1000]"),
    ),
    (
        "vasarhelyi.p_frict",
        shut(0.0, 1e3, "a number in [0, 1000]"),
    ),
    (
        "vasarhelyi.a_frict",
        shut(0.0, 1e3, "a number in [0, 1000]"),
    ),
    (
        "vasarhelyi.r0_shill",
        shut(-1e4, 1e4, "a number in [-10000, 10000]"),
    ),
    (
        "vasarhelyi.v_shill",
        shut(0.0, 1e3, "a number in [0, 1000]"),
    ),
    (
        "vasarhelyi.p_shill",
        shut(0.0, 1e3, "a number in [0, 1000]"),
    ),
    (
        "vasarhelyi.a_shill",
        shut(0.0, 1e3, "a number in [0, 1000]"),
    ),
    (
        "vasarhelyi.magnitude",
        Valid::Choice(&["cap", "rescale"], "one of cap, rescale"),
    ),
    ("vasarhelyi.v_rep", shut(0.0, 1e3, "a number in [0, 1000]")),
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
        "agent.controller",
        Valid::Choice(
            &["paper", "flocking", "tracking", "boids", "vasarhelyi2018"],
            "one of paper, flocking, tracking, boids, vasarhelyi2018",
        ),
    ),
    (
        "clock.mode",
        Valid::Choice(
            &["lockstep", "realtime", "free"],
            "one of lockstep, realtime, free",
        ),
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
        "init.velocity",
        Valid::Choice(
            &["scenario", "flock", "rest"],
            "one of scenario, flock, rest",
        ),
    ),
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
    // A key config.toml leaves out at its default reads as that default.
    let unwritten = DEFAULTS_NOT_WRITTEN
        .iter()
        .find(|(k, _)| *k == key)
        .map(|(_, d)| d.parse::<Value>().unwrap());
    let got = lookup(&back, key)
        .or(unwritten.as_ref())
        .unwrap_or_else(|| panic!("{key} is not in the resolved configuration"));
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

/// `key = value` is refused as out of range (or, for a key of named values, as none of
/// them), naming the key and `valid`.
fn refused(key: &str, value: Value, valid: &str) {
    let e = match probe(key, value.clone()) {
        Err(e @ (ConfigError::UnknownChoice { .. } | ConfigError::OutOfRange { .. })) => e,
        other => panic!("{key} = {value} must be refused as out of range, got {other:?}"),
    };
    let (ConfigError::UnknownChoice {
        key: k, valid: v, ..
    }
    | ConfigError::OutOfRange {
        key: k, valid: v, ..
    }) = &e
    else {
        unreachable!()
    };
    assert_eq!((k.as_str(), v.as_str()), (key, valid), "{key} = {value}");
    let msg = e.to_string();
    assert!(msg.contains(key) && msg.contains(valid), "{msg}");
}

#[test]
fn misspelt_keys_and_values_get_a_suggestion() {
    let e = Config::from_toml_with_overrides("", &["flocking.frcition=3".to_string()])
        .unwrap_err()
        .to_string();
    assert!(e.contains("did you mean `flocking.friction`?"), "{e}");
    let e = Config::from_toml("[flocking]\nfrcition = 3\n")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("unknown key `flocking.frcition`; did you mean `flocking.friction`?"),
        "{e}"
    );
    let e = Config::from_toml("[flockng]\nfriction = 3\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("did you mean `flocking`?"), "{e}");
    let e = Config::from_toml("agnets = 3\n").unwrap_err().to_string();
    assert!(e.contains("did you mean `agents`?"), "{e}");
    let e = Config::from_toml_with_overrides("", &["clock.mode=lockstp".to_string()])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains(
            "`clock.mode` = \"lockstp\" is not one of its values; did you mean \"lockstep\"?"
        ),
        "{e}"
    );
    let e = Config::from_toml("[clock]\nmode = \"asynchronous\"\n")
        .unwrap_err()
        .to_string();
    assert!(
        !e.contains("did you mean") && e.contains("lockstep, realtime, free"),
        "{e}"
    );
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

#[test]
fn the_2018_model_defaults_to_its_optimised_values_and_names_a_bad_value() {
    // The eleven optimised parameters and v_flock (docs/EXPERIMENTS.md, *The 2018 model*).
    let v = Config::from_toml("").unwrap().vasarhelyi;
    assert_eq!(
        [
            v.v_flock, v.r0_rep, v.p_rep, v.r0_frict, v.c_frict, v.v_frict, v.p_frict, v.a_frict,
            v.r0_shill, v.v_shill, v.p_shill, v.a_shill
        ],
        [4.0, 25.6, 0.13, 85.3, 0.05, 0.63, 3.2, 4.16, 0.3, 13.6, 3.55, 3.02]
    );
    let c = Config::from_toml(
        "[agent]\ncontroller = \"vasarhelyi2018\"\n[vasarhelyi]\nr0_frict = -5\nv_shill = 6.52\n",
    )
    .unwrap();
    assert_eq!(c.agent.controller, "vasarhelyi2018");
    assert_eq!((c.vasarhelyi.r0_frict, c.vasarhelyi.v_shill), (-5.0, 6.52));
    let e = err("[vasarhelyi]\np_frict = -0.1\n");
    assert!(
        e.contains("vasarhelyi.p_frict") && e.contains("-0.1") && e.contains("[0, 1000]"),
        "{e}"
    );
    let e = err("[vasarhelyi]\nv_max = 8\n");
    assert!(
        e.contains("vasarhelyi.v_max") && e.contains("v_flock"),
        "{e}"
    );
}

#[test]
fn ceil_u64_rounds_up_like_ceil_then_cast() {
    // Hand-worked: fractions round up, whole numbers stay, nothing below zero.
    assert_eq!(ceil_u64(0.0), 0);
    assert_eq!(ceil_u64(-0.0), 0);
    assert_eq!(ceil_u64(1e-300), 1);
    assert_eq!(ceil_u64(0.5), 1);
    assert_eq!(ceil_u64(1.0), 1);
    assert_eq!(ceil_u64(1.000_000_000_000_000_2), 2);
    assert_eq!(ceil_u64(99.999_999_999), 100);
    assert_eq!(ceil_u64(-0.5), 0);
    assert_eq!(ceil_u64(-7.0), 0);
    assert_eq!(ceil_u64(f64::NAN), 0);
    assert_eq!(ceil_u64(f64::INFINITY), u64::MAX);
    assert_eq!(ceil_u64(f64::NEG_INFINITY), 0);
    assert_eq!(ceil_u64(1e30), u64::MAX);
    // Either side of 2^52, where doubles stop having fractions.
    let two52 = 4_503_599_627_370_496.0f64;
    assert_eq!(ceil_u64(two52 - 0.5), 1 << 52);
    assert_eq!(ceil_u64(two52), 1 << 52);
    assert_eq!(ceil_u64(two52 + 2.0), (1 << 52) + 2);
    // And equal to `ceil() as u64` over many magnitudes and their neighbours.
    let mut x = 1e-12f64;
    while x < 1e22 {
        for y in [
            x,
            -x,
            f64::from_bits(x.to_bits() + 1),
            f64::from_bits(x.to_bits() - 1),
        ] {
            assert_eq!(ceil_u64(y), y.ceil() as u64, "{y:e}");
            let k = y / 0.01 - 1e-9;
            assert_eq!(ceil_u64(k), k.ceil() as u64, "{k:e}");
        }
        x *= 1.37;
    }
}
