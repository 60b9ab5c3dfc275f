//! The replay source of `swarm view DIR`: a recorded run directory's `trajectory.csv`,
//! `metrics.csv` and `config.toml` read into memory, and a player that walks through
//! them at a chosen speed, with pause and seek.
//! Not for: live runs (see `live`), drawing (see `draw`).

use super::model::{Agent, AgentState, Frame, Scenery};
use crate::error::{RecordingError, TrajectoryError};
use std::path::Path;
use swarm_model::config::{Config, Scenario};
use swarm_rundir::{files, metrics, trajectory, RunDirError};

/// A recorded run.
#[derive(Debug, Clone, PartialEq)]
pub struct Recording {
    /// Time of each recorded frame, increasing.
    pub times: Vec<f64>,
    pub agents: usize,
    /// `[x, y, z, vx, vy, vz]`, frame-major: frame k, agent i at `k * agents + i`.
    pub states: Vec<[f64; 6]>,
    /// `metrics.csv`, by time.
    pub metrics: Vec<MetricsRow>,
    pub dims: u32,
    pub duration: f64,
    pub scenario: &'static str,
    pub cfg: Config,
}

/// One row of `metrics.csv`, as the recorder writes it.
pub use swarm_rundir::MetricsRow;

/// Frame times, agents per frame, and `[x, y, z, vx, vy, vz]` frame-major.
pub type Trajectory = (Vec<f64>, usize, Vec<[f64; 6]>);

/// Parses `trajectory.csv` (`t,agent,x,y,z,vx,vy,vz`, every agent in id order at every
/// recorded time). A last frame cut short (a killed world) is dropped.
/// Returns (times, agents, states).
pub fn parse_trajectory(text: &str) -> Result<Trajectory, TrajectoryError> {
    let rows = trajectory::parse(Path::new(files::TRAJECTORY), text)?;
    let mut times: Vec<f64> = Vec::new();
    let mut states = Vec::new();
    let mut agents: Option<usize> = None;
    let mut in_frame = 0usize;
    for (i, r) in rows.iter().enumerate() {
        // The line of row i (the header is line 1; run files have no blank lines).
        let n = i + 2;
        let (t, id) = (r.t, r.agent as usize);
        let s = [r.pos[0], r.pos[1], r.pos[2], r.vel[0], r.vel[1], r.vel[2]];
        if id == 0 {
            if let Some(&last) = times.last() {
                if agents.is_none() {
                    agents = Some(in_frame);
                }
                if Some(in_frame) != agents {
                    return Err(TrajectoryError::Incomplete { line: n, t: last });
                }
                if t <= last {
                    return Err(TrajectoryError::NotIncreasing { line: n, t });
                }
            }
            times.push(t);
            in_frame = 0;
        } else if times.last() != Some(&t) || in_frame != id {
            return Err(TrajectoryError::OutOfOrder {
                line: n,
                agent: id,
                t,
                expected: in_frame,
            });
        }
        if agents.is_some_and(|a| id >= a) {
            return Err(TrajectoryError::BeyondFirst { line: n, agent: id });
        }
        states.push(s);
        in_frame += 1;
    }
    let agents = agents.unwrap_or(in_frame);
    if times.is_empty() || agents == 0 {
        return Err(TrajectoryError::NoFrame);
    }
    if in_frame != agents {
        // Drop the cut-off last frame.
        times.pop();
        states.truncate(times.len() * agents);
        if times.is_empty() {
            return Err(TrajectoryError::NoCompleteFrame);
        }
    }
    Ok((times, agents, states))
}

/// Parses `metrics.csv` (`t,psi_scal,psi_vel,min_dist,mean_nn_dist,collisions`).
pub fn parse_metrics(text: &str) -> Result<Vec<MetricsRow>, RunDirError> {
    metrics::parse(Path::new(files::METRICS), text)
}

/// Whether `dir` looks like a run directory.
pub fn is_run_dir(dir: &Path) -> bool {
    dir.join(swarm_rundir::files::CONFIG).is_file()
        && dir.join(swarm_rundir::files::METRICS).is_file()
}

impl Recording {
    /// Reads a run directory.
    pub fn load(dir: &Path) -> Result<Recording, RecordingError> {
        let read = |name: &str| {
            let path = dir.join(name);
            std::fs::read_to_string(&path).map_err(|source| RecordingError::Read { path, source })
        };
        let cfg_path = dir.join(swarm_rundir::files::CONFIG);
        let cfg = Config::from_toml(&read(swarm_rundir::files::CONFIG)?).map_err(|source| {
            RecordingError::Config {
                path: cfg_path,
                source: Box::new(source),
            }
        })?;
        if !dir.join(swarm_rundir::files::TRAJECTORY).is_file() {
            return Err(RecordingError::NoTrajectory {
                dir: dir.to_path_buf(),
            });
        }
        let (times, agents, states) =
            parse_trajectory(&read(files::TRAJECTORY)?).map_err(|source| {
                RecordingError::Trajectory {
                    dir: dir.to_path_buf(),
                    source,
                }
            })?;
        let metrics =
            parse_metrics(&read(files::METRICS)?).map_err(|source| RecordingError::Metrics {
                dir: dir.to_path_buf(),
                source,
            })?;
        Ok(Recording {
            times,
            agents,
            states,
            metrics,
            dims: cfg.space.dims,
            duration: cfg.duration,
            scenario: cfg.scenario.name(),
            cfg,
        })
    }

    pub fn start(&self) -> f64 {
        self.times[0]
    }

    pub fn end(&self) -> f64 {
        *self.times.last().expect("a recording has a frame")
    }

    /// The last frame at or before `t` (the first one before the start).
    pub fn index_at(&self, t: f64) -> usize {
        self.times.partition_point(|&x| x <= t).saturating_sub(1)
    }

    /// Frame `k`, with the figures of the metrics row at or before its time.
    pub fn frame(&self, k: usize) -> Frame {
        let t = self.times[k];
        let m = self.metrics.partition_point(|r| r.t <= t + 1e-9);
        let row = m.checked_sub(1).map(|i| self.metrics[i]);
        let agents = self.states[k * self.agents..(k + 1) * self.agents]
            .iter()
            .map(|s| Agent {
                pos: [s[0], s[1], s[2]],
                vel: [s[3], s[4], s[5]],
                state: AgentState::Active,
            })
            .collect();
        let scenery = match self.cfg.scenario {
            Scenario::Flocking => Scenery::Arena {
                size: self.cfg.flocking.arena_size,
            },
            Scenario::Target | Scenario::Hover => {
                let p = self.cfg.target_at(t);
                Scenery::Target {
                    pos: [p.x, p.y, p.z],
                    r: self.cfg.target.r_trg,
                }
            }
        };
        Frame {
            t,
            duration: self.duration,
            dims: self.dims,
            agents,
            scenery,
            scenario: self.scenario,
            psi_scal: row.map_or(f64::NAN, |r| r.psi_scal),
            psi_vel: row.map_or(f64::NAN, |r| r.psi_vel),
            min_dist: row.and_then(|r| r.min_dist),
            collisions: row.map_or(0, |r| r.collisions),
            live: None,
        }
    }
}

/// Replay speeds the `[` and `]` keys step through.
pub const SPEEDS: [f64; 11] = [0.1, 0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 32.0, 64.0, 128.0];

/// Where the replay stands: simulated time, speed, playing or paused.
#[derive(Debug, Clone, PartialEq)]
pub struct Player {
    pub t: f64,
    pub speed: f64,
    pub playing: bool,
    start: f64,
    end: f64,
}

impl Player {
    pub fn new(rec: &Recording, speed: f64) -> Player {
        Player {
            t: rec.start(),
            speed,
            playing: true,
            start: rec.start(),
            end: rec.end(),
        }
    }

    /// Moves on by `wall_s` wall seconds of playing; stops at the end.
    pub fn advance(&mut self, wall_s: f64) {
        if self.playing {
            self.t = (self.t + wall_s * self.speed).min(self.end);
            if self.t >= self.end {
                self.playing = false;
            }
        }
    }

    /// Jumps by `dt` simulated seconds, within the recording.
    pub fn seek_by(&mut self, dt: f64) {
        self.seek_to(self.t + dt);
    }

    pub fn seek_to(&mut self, t: f64) {
        self.t = t.clamp(self.start, self.end);
    }

    /// Play / pause; playing from the end starts over.
    pub fn toggle(&mut self) {
        if !self.playing && self.t >= self.end {
            self.t = self.start;
        }
        self.playing = !self.playing;
    }

    /// The next speed up (`faster`) or down in [`SPEEDS`].
    pub fn step_speed(&mut self, faster: bool) {
        let next = if faster {
            SPEEDS.iter().copied().find(|&s| s > self.speed * 1.0001)
        } else {
            SPEEDS
                .iter()
                .rev()
                .copied()
                .find(|&s| s < self.speed / 1.0001)
        };
        if let Some(s) = next {
            self.speed = s;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TRAJ: &str = "t,agent,x,y,z,vx,vy,vz
0.0,0,1,2,0,0.5,0,0
0.0,1,3,4,0,0,0.5,0
0.1,0,1.05,2,0,0.5,0,0
0.1,1,3,4.05,0,0,0.5,0
0.2,0,1.1,2,0,0.5,0,0
";

    #[test]
    fn trajectories_parse_and_a_cut_off_frame_is_dropped() {
        let (times, n, states) = parse_trajectory(TRAJ).unwrap();
        assert_eq!(times, vec![0.0, 0.1]);
        assert_eq!(n, 2);
        assert_eq!(states.len(), 4);
        assert_eq!(states[3], [3.0, 4.05, 0.0, 0.0, 0.5, 0.0]);
        // A half-written last line.
        let cut = format!("{TRAJ}0.2,1,3,4.");
        assert_eq!(parse_trajectory(&cut).unwrap().0.len(), 2);
    }

    #[test]
    fn bad_trajectories_say_what_is_wrong() {
        let e = parse_trajectory("x,y\n").unwrap_err().to_string();
        assert!(e.contains("header"), "{e}");
        let e = parse_trajectory("t,agent,x,y,z,vx,vy,vz\n0,0,1,2,0,0,0,oops\n0,1,1,1,1,1,1,1\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 2") && e.contains("oops"), "{e}");
        let e = parse_trajectory("t,agent,x,y,z,vx,vy,vz\n0,1,1,2,0,0,0,0\n0,0,1,1,1,1,1,1\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("out of order"), "{e}");
        let e = parse_trajectory(
            "t,agent,x,y,z,vx,vy,vz\n0,0,0,0,0,0,0,0\n0,1,0,0,0,0,0,0\n1,0,0,0,0,0,0,0\n2,0,0,0,0,0,0,0\n",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("incomplete"), "{e}");
        assert!(parse_trajectory("t,agent,x,y,z,vx,vy,vz\n").is_err());
    }

    #[test]
    fn metrics_parse_with_empty_min_dist() {
        let m = parse_metrics(
            "t,psi_scal,psi_vel,min_dist,mean_nn_dist,collisions\n0.0,1,2,,,0\n0.1,0.5,1.5,3.25,4,2\n",
        )
        .unwrap();
        assert_eq!(m.len(), 2);
        assert_eq!(m[0].min_dist, None);
        assert_eq!(m[1].min_dist, Some(3.25));
        assert_eq!(m[1].collisions, 2);
        assert!(parse_metrics("t,psi\n").is_err());
        let e = parse_metrics(
            "t,psi_scal,psi_vel,min_dist,mean_nn_dist,collisions\n0,1,2,,,x\n0,1,2,,,0\n",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("collisions"), "{e}");
    }

    fn recording() -> Recording {
        let (times, agents, states) = parse_trajectory(TRAJ).unwrap();
        Recording {
            times,
            agents,
            states,
            metrics: vec![
                MetricsRow {
                    t: 0.0,
                    psi_scal: 0.1,
                    psi_vel: 0.5,
                    min_dist: Some(2.8),
                    mean_nn_dist: Some(4.0),
                    collisions: 0,
                },
                MetricsRow {
                    t: 0.1,
                    psi_scal: 0.2,
                    psi_vel: 0.5,
                    min_dist: Some(2.7),
                    mean_nn_dist: Some(4.1),
                    collisions: 1,
                },
            ],
            dims: 2,
            duration: 0.1,
            scenario: "flocking",
            cfg: Config::default(),
        }
    }

    #[test]
    fn frames_by_time_carry_their_metrics() {
        let r = recording();
        assert_eq!(r.index_at(-1.0), 0);
        assert_eq!(r.index_at(0.05), 0);
        assert_eq!(r.index_at(0.1), 1);
        assert_eq!(r.index_at(99.0), 1);
        let f = r.frame(1);
        assert_eq!(f.t, 0.1);
        assert_eq!(f.agents[1].pos, [3.0, 4.05, 0.0]);
        assert_eq!(f.collisions, 1);
        assert_eq!(f.psi_scal, 0.2);
        assert!(f.live.is_none());
    }

    #[test]
    fn the_player_plays_pauses_and_seeks_within_the_recording() {
        let r = recording();
        let mut p = Player::new(&r, 1.0);
        p.advance(0.05);
        assert!((p.t - 0.05).abs() < 1e-12);
        p.toggle();
        p.advance(1.0);
        assert!((p.t - 0.05).abs() < 1e-12, "paused");
        p.seek_by(10.0);
        assert_eq!(p.t, 0.1);
        p.seek_by(-10.0);
        assert_eq!(p.t, 0.0);
        p.toggle();
        p.advance(5.0);
        assert_eq!(p.t, 0.1);
        assert!(!p.playing, "stops at the end");
        p.toggle();
        assert_eq!(p.t, 0.0, "playing from the end starts over");
        p.step_speed(true);
        assert_eq!(p.speed, 2.0);
        p.step_speed(false);
        p.step_speed(false);
        assert_eq!(p.speed, 0.5);
        p.speed = 128.0;
        p.step_speed(true);
        assert_eq!(p.speed, 128.0);
    }
}
