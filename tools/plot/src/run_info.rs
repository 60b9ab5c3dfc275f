//! What the figures of a run need from its `config.toml`, read leniently so that run
//! directories of older or newer versions still plot, and the one-line description of
//! the run in their subtitles.
//! Not for: validating a configuration (see `swarm_model::config`).

use super::read::read_text;
use super::style::num;
use crate::error::{PlotError, Result};
use std::path::Path;

/// What the figures of a run need from its config.toml. Read leniently (every missing key
/// takes the paper's default, unknown keys are ignored) so that run directories of older
/// or newer versions still plot.
#[derive(Debug, Clone)]
pub(super) struct RunInfo {
    pub(super) scenario: String,
    pub(super) agents: u32,
    pub(super) duration: f64,
    pub(super) seed: u64,
    pub(super) dims: i64,
    pub(super) arena_size: f64,
    pub(super) init_size: f64,
    pub(super) friction: f64,
    /// `agent.controller`; the 2018 model's C^frict and v_flock when it is `vasarhelyi2018`.
    pub(super) controller: String,
    pub(super) c_frict_2018: f64,
    pub(super) v_flock_2018: f64,
    pub(super) delay: f64,
    pub(super) range: f64,
    pub(super) v_flock: f64,
    pub(super) r_com: f64,
    pub(super) r_trg: f64,
    pub(super) target_position: [f64; 3],
    pub(super) target_velocity: [f64; 3],
    pub(super) moves_after: f64,
    pub(super) interval: f64,
    pub(super) steady_after: f64,
    pub(super) collision_distance: f64,
}

impl RunInfo {
    pub(super) fn read(path: &Path) -> Result<RunInfo> {
        let text = read_text(path)?;
        let table: toml::Table = text.parse().map_err(|e: toml::de::Error| {
            PlotError::BadInput(format!(
                "{}: not valid TOML: {}",
                path.display(),
                e.to_string().trim()
            ))
        })?;
        let d = swarm_model::Config::default();
        let get = |key: &str| -> Option<&toml::Value> {
            let mut parts = key.split('.');
            let mut v = table.get(parts.next()?)?;
            for p in parts {
                v = v.get(p)?;
            }
            Some(v)
        };
        let f = |key: &str, default: f64| -> f64 {
            match get(key) {
                Some(toml::Value::Float(x)) => *x,
                Some(toml::Value::Integer(i)) => *i as f64,
                _ => default,
            }
        };
        let i = |key: &str, default: i64| -> i64 {
            match get(key) {
                Some(toml::Value::Integer(i)) => *i,
                _ => default,
            }
        };
        let v3 = |key: &str, default: [f64; 3]| -> [f64; 3] {
            let mut out = default;
            if let Some(toml::Value::Array(a)) = get(key) {
                for (k, x) in a.iter().take(3).enumerate() {
                    out[k] = x
                        .as_float()
                        .or(x.as_integer().map(|i| i as f64))
                        .unwrap_or(out[k]);
                }
            }
            out
        };
        Ok(RunInfo {
            scenario: get("scenario")
                .and_then(|v| v.as_str())
                .unwrap_or(d.scenario.name())
                .to_string(),
            agents: i("agents", d.agents as i64).clamp(0, u32::MAX as i64) as u32,
            duration: f("duration", d.duration),
            seed: i("seed", d.seed as i64).max(0) as u64,
            dims: i("space.dims", d.space.dims as i64),
            arena_size: f("flocking.arena_size", d.flocking.arena_size),
            init_size: f("init.size", d.init.size),
            friction: f("flocking.friction", d.flocking.friction),
            controller: get("agent.controller")
                .and_then(|v| v.as_str())
                .unwrap_or(&d.agent.controller)
                .to_string(),
            c_frict_2018: f("vasarhelyi.c_frict", d.vasarhelyi.c_frict),
            v_flock_2018: f("vasarhelyi.v_flock", d.vasarhelyi.v_flock),
            delay: f("radio.delay", d.radio.delay),
            range: f("radio.range", d.radio.range),
            v_flock: f("flocking.v_flock", d.flocking.v_flock),
            r_com: f("target.r_com", d.target.r_com),
            r_trg: f("target.r_trg", d.target.r_trg),
            target_position: v3("target.position", d.target.position),
            target_velocity: v3("target.velocity", d.target.velocity),
            moves_after: f("target.moves_after", 0.0),
            interval: f("record.interval", d.record.interval),
            steady_after: f("record.steady_after", d.record.steady_after),
            collision_distance: f("metrics.collision_distance", d.metrics.collision_distance),
        })
    }

    pub(super) fn has_target(&self) -> bool {
        self.scenario == "target" || self.scenario == "hover"
    }

    /// Target position (x, y) at time t.
    pub(super) fn target_at(&self, t: f64) -> (f64, f64) {
        let m = (t - self.moves_after).max(0.0);
        (
            self.target_position[0] + self.target_velocity[0] * m,
            self.target_position[1] + self.target_velocity[1] * m,
        )
    }

    pub(super) fn target_moves(&self) -> bool {
        self.target_velocity[0] != 0.0 || self.target_velocity[1] != 0.0
    }

    /// One line of the run's main parameters, for the subtitles. A run of the 2018 model
    /// is named by its controller (its scenario is always `flocking`) and gives that
    /// model's alignment coefficient and speed instead of the 2014 C_frict, which it
    /// does not use.
    pub(super) fn describe(&self) -> String {
        let model_2018 = self.controller == "vasarhelyi2018";
        let mut p = vec![
            if model_2018 {
                self.controller.clone()
            } else {
                self.scenario.clone()
            },
            format!("N = {}", self.agents),
            format!("seed {}", self.seed),
        ];
        if model_2018 {
            p.push(format!("C^frict = {}", num(self.c_frict_2018)));
            p.push(format!("v_flock = {} m/s", num(self.v_flock_2018)));
        } else {
            p.push(format!("C_frict = {} m²", num(self.friction)));
        }
        p.push(format!("t_del = {} s", num(self.delay)));
        p.push(format!("r_c = {} m", num(self.range)));
        if self.has_target() {
            p.push(format!("r_CoM = {} m", num(self.r_com)));
            p.push(format!("r_trg = {} m", num(self.r_trg)));
        } else {
            p.push(format!("R = {} m", num(self.arena_size)));
        }
        p.join(" · ")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn info(config: &str) -> RunInfo {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("config.toml");
        std::fs::write(&path, config).unwrap();
        RunInfo::read(&path).unwrap()
    }

    #[test]
    fn the_subtitle_names_the_2014_friction_or_the_2018_models_parameters() {
        let d = info("agents = 30\n[flocking]\nfriction = 80\n").describe();
        assert_eq!(
            d,
            "flocking · N = 30 · seed 1 · C_frict = 80 m² · t_del = 1 s · r_c = 50 m · R = 100 m"
        );
        let d = info(
            "[agent]\ncontroller = \"vasarhelyi2018\"\n[vasarhelyi]\nc_frict = 0.2\n\
             [flocking]\narena_size = 250\nfriction = 80\n",
        )
        .describe();
        assert_eq!(
            d,
            "vasarhelyi2018 · N = 10 · seed 1 · C^frict = 0.2 · v_flock = 4 m/s · t_del = 1 s · \
             r_c = 50 m · R = 250 m"
        );
    }
}
