//! Initial conditions of the three scenarios (docs/DESIGN.md §4), drawn from the run's `Init`
//! random stream.
//!
//! * `flocking`: uniform in a square (cube) of side `init.size` centred on the arena
//!   centre, no pair closer than r_0/2, velocities of random direction and magnitude
//!   v_flock.
//! * `target`: the same square at rest, centred 100 m from the target along −x.
//! * `hover`: uniform in a disc (ball) of radius r_trg around the target, at rest.
//!
//! `init.velocity` overrides the velocities only: `flock` gives every scenario random
//! directions at `flocking.v_flock`, `rest` zero velocity everywhere. Positions are drawn
//! first, so they are the same for every setting at one seed.
//!
//! Not for: anything after t = 0.

use rand::RngExt;
use rand_distr::StandardNormal;
use std::collections::HashMap;
use swarm_model::config::{Config, InitVelocity, Scenario};
use swarm_model::rng::{stream, SimRng, Stream};
use swarm_model::vecmath::{unit_or_zero, v3};
use swarm_model::Vec3;

/// Why the agents could not be placed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum InitError {
    #[error(
        "cannot place {agents} agents at least {min_dist} m apart (r0/2) in a square of side init.size = {size} m; \
         raise init.size (about {suggest:.0} m would do) or lower agents"
    )]
    TooDense {
        agents: u32,
        min_dist: f64,
        size: f64,
        suggest: f64,
    },
}

/// Distance from the target to the centre of the `target` scenario's starting square.
pub const TARGET_START_DISTANCE: f64 = 100.0;

/// Initial true positions and velocities.
pub fn initial_state(cfg: &Config) -> Result<(Vec<Vec3>, Vec<Vec3>), InitError> {
    let mut rng = stream(cfg.seed, Stream::Init, 0);
    let n = cfg.agents as usize;
    let dims = cfg.dims();
    let target = v3(cfg.target.position);
    let pos = match cfg.scenario {
        Scenario::Flocking => square(cfg, &mut rng, Vec3::zeros())?,
        Scenario::Target => {
            let centre = target - Vec3::new(TARGET_START_DISTANCE, 0.0, 0.0);
            square(cfg, &mut rng, centre)?
        }
        Scenario::Hover => {
            let r = cfg.target.r_trg;
            (0..n)
                .map(|_| {
                    // Uniform in the ball: direction × r · u^(1/dims).
                    let u: f64 = rng.random();
                    target + random_direction(&mut rng, dims) * (r * u.powf(1.0 / dims as f64))
                })
                .collect()
        }
    };
    // The velocities come after every position draw: they never move a position.
    let flock = match cfg.init.velocity {
        InitVelocity::Scenario => cfg.scenario == Scenario::Flocking,
        InitVelocity::Flock => true,
        InitVelocity::Rest => false,
    };
    let vel = if flock {
        (0..n)
            .map(|_| random_direction(&mut rng, dims) * cfg.flocking.v_flock)
            .collect()
    } else {
        vec![Vec3::zeros(); n]
    };
    Ok((pos, vel))
}

/// A uniformly random unit vector in `dims` dimensions.
fn random_direction(rng: &mut SimRng, dims: usize) -> Vec3 {
    loop {
        let mut v = Vec3::zeros();
        for k in 0..dims {
            v[k] = rng.sample(StandardNormal);
        }
        let u = unit_or_zero(&v);
        if u != Vec3::zeros() {
            return u;
        }
    }
}

/// Uniform in a square (cube) of side `init.size` around `centre`, no pair closer than
/// r_0/2: random sequential placement with a grid of cells of side r_0/2.
fn square(cfg: &Config, rng: &mut SimRng, centre: Vec3) -> Result<Vec<Vec3>, InitError> {
    let n = cfg.agents as usize;
    let dims = cfg.dims();
    let size = cfg.init.size;
    let min_dist = cfg.flocking.r0 / 2.0;
    let mut pos: Vec<Vec3> = Vec::with_capacity(n);
    let cell = min_dist.max(1e-9);
    let mut grid: HashMap<[i64; 3], Vec<u32>> = HashMap::new();
    let key = |p: &Vec3| {
        let f = |x: f64| (x / cell).floor() as i64;
        [f(p.x), f(p.y), if dims == 3 { f(p.z) } else { 0 }]
    };
    let budget = 1000 * n as u64 + 10_000;
    let mut tries = 0u64;
    while pos.len() < n {
        tries += 1;
        if tries > budget {
            // Random sequential packing of discs jams near 55% coverage.
            let area_per = std::f64::consts::PI * min_dist * min_dist / 4.0 / 0.4;
            let suggest = if dims == 3 {
                (n as f64 * min_dist.powi(3) / 0.3).cbrt()
            } else {
                (n as f64 * area_per).sqrt()
            };
            return Err(InitError::TooDense {
                agents: cfg.agents,
                min_dist,
                size,
                suggest,
            });
        }
        let mut p = centre;
        for k in 0..dims {
            p[k] += (rng.random::<f64>() - 0.5) * size;
        }
        if min_dist > 0.0 {
            let c = key(&p);
            let zr = if dims == 3 { 1 } else { 0 };
            let mut ok = true;
            'scan: for dz in -zr..=zr {
                for dy in -1..=1 {
                    for dx in -1..=1 {
                        if let Some(list) = grid.get(&[c[0] + dx, c[1] + dy, c[2] + dz]) {
                            if list
                                .iter()
                                .any(|&j| (pos[j as usize] - p).norm() < min_dist)
                            {
                                ok = false;
                                break 'scan;
                            }
                        }
                    }
                }
            }
            if !ok {
                continue;
            }
            grid.entry(c).or_default().push(pos.len() as u32);
        }
        pos.push(p);
    }
    Ok(pos)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn min_pair(p: &[Vec3]) -> f64 {
        let mut m = f64::INFINITY;
        for i in 0..p.len() {
            for j in i + 1..p.len() {
                m = m.min((p[i] - p[j]).norm());
            }
        }
        m
    }

    #[test]
    fn flocking_start_respects_square_spacing_and_speed() {
        let cfg = Config::default();
        let (p, v) = initial_state(&cfg).unwrap();
        assert_eq!(p.len(), 10);
        assert!(p
            .iter()
            .all(|x| x.x.abs() <= 17.5 && x.y.abs() <= 17.5 && x.z == 0.0));
        assert!(min_pair(&p) >= 4.0);
        assert!(v
            .iter()
            .all(|v| (v.norm() - 2.0).abs() < 1e-12 && v.z == 0.0));
    }

    #[test]
    fn target_start_is_100_m_from_target_at_rest() {
        let mut cfg = Config::default();
        cfg.scenario = Scenario::Target;
        let (p, v) = initial_state(&cfg).unwrap();
        let mean = p.iter().sum::<Vec3>() / p.len() as f64;
        assert!((mean - Vec3::zeros()).norm() < 17.5);
        assert!(p.iter().all(|x| x.x.abs() <= 17.5 && x.y.abs() <= 17.5));
        assert!(v.iter().all(|v| *v == Vec3::zeros()));
    }

    #[test]
    fn hover_start_is_inside_r_trg() {
        let mut cfg = Config::default();
        cfg.scenario = Scenario::Hover;
        cfg.space.dims = 3;
        let (p, _) = initial_state(&cfg).unwrap();
        let t = v3(cfg.target.position);
        assert!(p.iter().all(|x| (x - t).norm() <= 6.5));
        assert!(p.iter().any(|x| x.z != 0.0));
    }

    #[test]
    fn too_dense_is_a_clear_error() {
        let mut cfg = Config::default();
        cfg.agents = 1000;
        let e = initial_state(&cfg).unwrap_err().to_string();
        assert!(e.contains("1000 agents") && e.contains("init.size"), "{e}");
    }

    #[test]
    fn init_velocity_sets_the_velocities_and_never_the_positions() {
        for scenario in [Scenario::Flocking, Scenario::Target, Scenario::Hover] {
            let at = |v: InitVelocity| {
                let mut cfg = Config::default();
                cfg.scenario = scenario;
                cfg.seed = 9;
                cfg.init.velocity = v;
                initial_state(&cfg).unwrap()
            };
            let (p_scn, v_scn) = at(InitVelocity::Scenario);
            let (p_flock, v_flock) = at(InitVelocity::Flock);
            let (p_rest, v_rest) = at(InitVelocity::Rest);
            assert_eq!(p_flock, p_scn, "{scenario:?}");
            assert_eq!(p_rest, p_scn, "{scenario:?}");
            assert!(v_rest.iter().all(|v| *v == Vec3::zeros()), "{scenario:?}");
            // Random directions at v_flock = 2 m/s, not all alike.
            assert!(v_flock
                .iter()
                .all(|v| (v.norm() - 2.0).abs() < 1e-12 && v.z == 0.0));
            assert_ne!(v_flock[0], v_flock[1]);
            let want = if scenario == Scenario::Flocking {
                &v_flock
            } else {
                &v_rest
            };
            assert_eq!(&v_scn, want, "{scenario:?}: the scenario's own");
        }
    }

    #[test]
    fn seed_decides_the_start() {
        let a = initial_state(&Config::default()).unwrap();
        let b = initial_state(&Config::default()).unwrap();
        let mut cfg = Config::default();
        cfg.seed = 2;
        let c = initial_state(&cfg).unwrap();
        assert_eq!(a, b);
        assert_ne!(a.0, c.0);
    }
}
