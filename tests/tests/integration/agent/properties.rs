//! Property tests of the agent's equations (Eq. 2–10) and of `Agent::on_sense`:
//! finiteness on arbitrary finite inputs, the symmetries of the pair terms, the
//! sigmoid's shape and the shill wall's silence inside the arena.

use proptest::prelude::*;
use swarm_agent::flocking::{flocking_velocity, shill_wall, FlockingParams};
use swarm_agent::pair::{repulsion, viscous_friction, PairParams};
use swarm_agent::sigmoid::sigmoid;
use swarm_agent::tracking::{
    local_centre_of_mass, saturated_attraction, target_attraction, tracking_velocity,
    TrackingParams,
};
use swarm_agent::Agent;
use swarm_e2e::strategies::{finite, log_uniform, non_negative, positive, proptest_config, vec3};
use swarm_model::config::{Config, Phase, Scenario};
use swarm_model::protocol::{RadioMsg, SenseHeader, PROTOCOL_VERSION};
use swarm_model::Vec3;

/// Smallest r_min, arena size and sigmoid widths drawn for a valid `Config`: the lower
/// bound it enforces (1 mm, `swarm_model::config::LENGTH_FLOOR`). Below ~1e-150 m their
/// squares would underflow and `viscous_friction` divide by 0.
const LENGTH_FLOOR: f64 = 1e-3;

/// A position (±1e4 m).
fn position() -> impl Strategy<Value = Vec3> {
    vec3(1e4)
}

/// A velocity (±50 m/s).
fn velocity() -> impl Strategy<Value = Vec3> {
    vec3(50.0)
}

/// A tiny displacement, down to subnormal components: "almost coincident".
fn tiny() -> impl Strategy<Value = Vec3> {
    (vec3(1.0), -320i32..=-1).prop_map(|(v, e)| v * 10f64.powi(e))
}

/// Drops z in 2D.
fn planar(v: Vec3, dims: usize) -> Vec3 {
    if dims == 2 {
        Vec3::new(v.x, v.y, 0.0)
    } else {
        v
    }
}

fn dims() -> impl Strategy<Value = usize> {
    prop_oneof![Just(2usize), Just(3usize)]
}

/// A neighbour's position relative to `x_i`: the same point, almost the same, or anywhere.
fn neighbour_position(x_i: &Vec3, kind: u8, anywhere: &Vec3, offset: &Vec3) -> Vec3 {
    match kind % 4 {
        0 => *x_i,
        1 => x_i + offset,
        2 => x_i + offset * 1e9,
        _ => *anywhere,
    }
}

fn pair_params() -> impl Strategy<Value = PairParams> {
    (
        non_negative(1e3),
        non_negative(1e4),
        non_negative(1e6),
        log_uniform(LENGTH_FLOOR, 1e4),
    )
        .prop_map(|(repulsion, r0, friction, r_min)| PairParams {
            repulsion,
            r0,
            friction,
            r_min,
        })
}

fn flocking_params() -> impl Strategy<Value = FlockingParams> {
    (
        non_negative(1e3),
        pair_params(),
        log_uniform(LENGTH_FLOOR, 1e7),
        non_negative(1e3),
        log_uniform(LENGTH_FLOOR, 1e4),
        dims(),
    )
        .prop_map(
            |(v_flock, pair, arena_size, shill, wall_width, dims)| FlockingParams {
                v_flock,
                pair,
                arena_size,
                shill,
                wall_width,
                dims,
            },
        )
}

fn tracking_params() -> impl Strategy<Value = TrackingParams> {
    (
        non_negative(1e3),
        non_negative(1e6),
        non_negative(1e6),
        log_uniform(LENGTH_FLOOR, 1e4),
        pair_params(),
    )
        .prop_map(|(v0, r_com, r_trg, transition, pair)| TrackingParams {
            v0,
            r_com,
            r_trg,
            transition,
            pair,
        })
}

/// Up to 6 neighbours: (kind, anywhere, tiny offset, velocity).
fn neighbours() -> impl Strategy<Value = Vec<(u8, Vec3, Vec3, Vec3)>> {
    prop::collection::vec((any::<u8>(), position(), tiny(), velocity()), 0..6)
}

fn build_neighbours(x_i: &Vec3, raw: &[(u8, Vec3, Vec3, Vec3)], dims: usize) -> Vec<(Vec3, Vec3)> {
    raw.iter()
        .map(|(k, a, o, v)| {
            (
                planar(neighbour_position(x_i, *k, a, o), dims),
                planar(*v, dims),
            )
        })
        .collect()
}

proptest! {
    #![proptest_config(proptest_config())]

    // Guards Eq. (3)/(4) against NaN/inf at coincident, almost coincident and far points.
    #[test]
    fn pair_terms_are_finite(
        x_i in position(),
        kind in any::<u8>(),
        anywhere in position(),
        offset in tiny(),
        v_i in velocity(),
        v_j in velocity(),
        p in pair_params(),
        dims in dims(),
    ) {
        let x_i = planar(x_i, dims);
        let x_j = planar(neighbour_position(&x_i, kind, &anywhere, &offset), dims);
        let d = x_j - x_i;
        let rep = repulsion(&d, &p);
        let fr = viscous_friction(&d, &planar(v_i, dims), &planar(v_j, dims), &p);
        prop_assert!(finite(&rep), "repulsion({d:?}, {p:?}) = {rep:?}");
        prop_assert!(finite(&fr), "viscous_friction({d:?}, {v_i:?}, {v_j:?}, {p:?}) = {fr:?}");
    }

    // Guards Newton's third law of Eq. (3): repulsion(d) == -repulsion(-d), bit for bit.
    #[test]
    fn repulsion_is_exactly_antisymmetric(
        x_i in position(),
        kind in any::<u8>(),
        anywhere in position(),
        offset in tiny(),
        p in pair_params(),
    ) {
        let x_j = neighbour_position(&x_i, kind, &anywhere, &offset);
        let d_ij = x_j - x_i;
        let d_ji = x_i - x_j;
        prop_assert_eq!(repulsion(&d_ij, &p), -repulsion(&d_ji, &p));
        prop_assert_eq!(repulsion(&d_ij, &p), -repulsion(&-d_ij, &p));
    }

    // Guards Eq. (4)'s symmetry: swapping i and j flips the friction term exactly.
    #[test]
    fn friction_is_exactly_antisymmetric(
        x_i in position(),
        kind in any::<u8>(),
        anywhere in position(),
        offset in tiny(),
        v_i in velocity(),
        v_j in velocity(),
        p in pair_params(),
    ) {
        let x_j = neighbour_position(&x_i, kind, &anywhere, &offset);
        let f_ij = viscous_friction(&(x_j - x_i), &v_i, &v_j, &p);
        let f_ji = viscous_friction(&(x_i - x_j), &v_j, &v_i, &p);
        prop_assert_eq!(f_ij, -f_ji);
    }

    // Guards Eq. (3)'s shape: |v_rep| = D (r0 − |d|) inside r0, 0 outside, pointing from j to i.
    #[test]
    fn repulsion_magnitude_and_direction(
        dir in vec3(1.0),
        frac in prop_oneof![1 => Just(1.0), 1 => Just(0.0), 8 => 0.0..=2.0f64],
        scale_exp in -100i32..=0,
        p in pair_params(),
    ) {
        // |d| spans (0, 2 r0]; directions include the axes (zero components).
        let n = dir.norm();
        prop_assume!(n > 1e-6);
        let d = dir / n * (frac * p.r0) * if frac < 0.5 { 10f64.powi(scale_exp) } else { 1.0 };
        let dist = d.norm();
        let rep = repulsion(&d, &p);
        if dist >= p.r0 || dist == 0.0 {
            prop_assert_eq!(rep, Vec3::zeros(), "|d| = {}, r0 = {}", dist, p.r0);
        } else {
            let expect = p.repulsion * (p.r0 - dist);
            let got = rep.norm();
            prop_assert!(
                (got - expect).abs() <= 1e-12 * expect,
                "|rep| = {got}, D (r0 - |d|) = {expect}, d = {d:?}, {p:?}"
            );
            // Away from j: anti-parallel to d_ij = x_j - x_i.
            if expect > 0.0 {
                let cos = rep.dot(&d) / (got * dist);
                prop_assert!(cos <= -1.0 + 1e-12, "cos(rep, d) = {cos}, rep = {rep:?}, d = {d:?}");
            }
        }
    }

    // Guards Eq. (6): finite, within [0, 1], 0 up to R, 1 from R + d, and monotone in x.
    #[test]
    fn sigmoid_is_a_monotone_step_in_unit_interval(
        x in -1e6..=1e6f64,
        step in prop_oneof![
            1 => Just(0.0),
            3 => log_uniform(1e-300, 1e6),
            3 => (0u32..=64).prop_map(|k| k as f64),
        ],
        r in non_negative(1e6),
        d in positive(1e4),
        near in 0.0..=1.0f64,
        use_near in any::<bool>(),
    ) {
        // Half the time start inside the transition band, where the shape matters.
        let x1 = if use_near { r + near * d } else { x };
        // An integer `step` counts ulps; otherwise it is a distance.
        let x2 = if step.fract() == 0.0 && step <= 64.0 {
            let mut y = x1;
            for _ in 0..step as u32 {
                y = y.next_up();
            }
            y
        } else {
            x1 + step
        };
        let (s1, s2) = (sigmoid(x1, r, d), sigmoid(x2, r, d));
        for (xx, s) in [(x1, s1), (x2, s2)] {
            prop_assert!(s.is_finite() && (0.0..=1.0).contains(&s), "s({xx}, {r}, {d}) = {s}");
            if xx <= r {
                prop_assert_eq!(s, 0.0);
            }
            // (When d is below ulp(R), R + d == R: the band is empty and [0, R] wins.)
            if xx > r && xx >= r + d {
                prop_assert_eq!(s, 1.0);
            }
        }
        prop_assert!(x1 <= x2);
        prop_assert!(s1 <= s2, "s({x1}) = {s1} > s({x2}) = {s2} (R = {r}, d = {d})");
    }

    // Guards Eq. (5): the shill wall is exactly zero strictly inside the square (cube).
    #[test]
    fn shill_wall_is_zero_strictly_inside_the_arena(
        u in (-1.0..=1.0f64, -1.0..=1.0f64, -1.0..=1.0f64),
        edge_axis in 0usize..3,
        ulps in 1u32..=8,
        on_edge in any::<bool>(),
        v in velocity(),
        p in flocking_params(),
    ) {
        let half = p.arena_size / 2.0;
        let mut x = Vec3::new(u.0 * half, u.1 * half, u.2 * half);
        if on_edge {
            // A few ulps inside one face: the hardest case for the R̃ arithmetic.
            let mut c = half;
            for _ in 0..ulps {
                c = c.next_down();
            }
            x[edge_axis % p.dims] = if u.0 < 0.0 { -c } else { c };
        }
        for k in 0..p.dims {
            if x[k].abs() >= half {
                x[k] = x[k].signum() * half.next_down();
            }
        }
        let x = planar(x, p.dims);
        let v = planar(v, p.dims);
        prop_assert_eq!(shill_wall(&x, &v, &p), Vec3::zeros(), "x = {:?}, {:?}", x, p);
    }

    // Guards Eq. (5) beyond the wall: full C_shill (v_flock û − v) once some |x_k| > R/2 + d.
    #[test]
    fn shill_wall_is_full_strength_beyond_the_wall(
        u in (-1.0..=1.0f64, -1.0..=1.0f64, -1.0..=1.0f64),
        axis in 0usize..3,
        beyond in prop_oneof![1 => Just(1.0), 4 => 1.0..=1e3f64],
        v in velocity(),
        p in flocking_params(),
    ) {
        let half = p.arena_size / 2.0;
        // R̃ ≤ |x| always, so |x| − R̃ ≥ max_k |x_k| − R/2 ≥ d: the sigmoid is 1.
        let out = (half + p.wall_width) * (1.0 + 1e-9) * beyond;
        prop_assume!(out.is_finite() && out <= 1e12);
        let mut x = Vec3::new(u.0 * out, u.1 * out, u.2 * out);
        x[axis % p.dims] = if u.0 < 0.0 { -out } else { out };
        let x = planar(x, p.dims);
        let v = planar(v, p.dims);
        // Eq. (5) with s = 1 and x_a = 0, written out per axis from the paper rather than
        // with the vector helpers `shill_wall` uses: C_shill (v_flock (0 − x_k)/|x| − v_k).
        let len = (x.x * x.x + x.y * x.y + x.z * x.z).sqrt();
        let expect = Vec3::new(
            p.shill * (p.v_flock * -x.x / len - v.x),
            p.shill * (p.v_flock * -x.y / len - v.y),
            p.shill * (p.v_flock * -x.z / len - v.z),
        );
        let got = shill_wall(&x, &v, &p);
        prop_assert!(
            (got - expect).amax() <= 1e-12 * expect.amax().max(p.shill * p.v_flock),
            "shill_wall({x:?}, {v:?}) = {got:?}, expected {expect:?}, {p:?}"
        );
    }

    // Guards Eq. (9) in Eq. (10): without pair terms the tracking velocity never exceeds v0.
    #[test]
    fn tracking_velocity_without_pair_terms_is_capped_at_v0(
        x_i in position(),
        v_i in velocity(),
        trg in position(),
        raw in neighbours(),
        p in tracking_params(),
        dims in dims(),
    ) {
        let (x_i, v_i, trg) = (planar(x_i, dims), planar(v_i, dims), planar(trg, dims));
        let n = build_neighbours(&x_i, &raw, dims);
        // D = C_frict = 0: only the (saturated) attraction to the CoM and the target is left.
        let pair = PairParams { repulsion: 0.0, friction: 0.0, ..p.pair };
        let p = TrackingParams { pair, ..p };
        let v_d = tracking_velocity(&x_i, &v_i, &trg, n.iter().map(|(x, v)| (x, v)), &p);
        prop_assert!(finite(&v_d));
        prop_assert!(v_d.norm() <= p.v0 * (1.0 + 1e-12), "|v_d| = {} > v0 = {}", v_d.norm(), p.v0);
    }

    // Guards Eq. (5) and (7) against NaN/inf anywhere, including the arena centre and far outside.
    #[test]
    fn shill_and_flocking_velocity_are_finite(
        x_i in position(),
        v_i in velocity(),
        raw in neighbours(),
        p in flocking_params(),
    ) {
        let x_i = planar(x_i, p.dims);
        let v_i = planar(v_i, p.dims);
        let n = build_neighbours(&x_i, &raw, p.dims);
        let shill = shill_wall(&x_i, &v_i, &p);
        prop_assert!(finite(&shill), "shill_wall({x_i:?}, {v_i:?}, {p:?}) = {shill:?}");
        let v_d = flocking_velocity(&x_i, &v_i, n.iter().map(|(x, v)| (x, v)), &p);
        prop_assert!(finite(&v_d), "flocking_velocity({x_i:?}, {v_i:?}, {n:?}, {p:?}) = {v_d:?}");
        if p.dims == 2 {
            prop_assert_eq!(v_d.z, 0.0);
        }
    }

    // Guards Eq. (8)–(10) against NaN/inf, and Eq. (9)'s cap |ṽ_trg| <= v0.
    #[test]
    fn tracking_terms_are_finite(
        x_i in position(),
        v_i in velocity(),
        trg_kind in 0u8..3,
        trg in position(),
        raw in neighbours(),
        p in tracking_params(),
        dims in dims(),
    ) {
        let x_i = planar(x_i, dims);
        let v_i = planar(v_i, dims);
        let n = build_neighbours(&x_i, &raw, dims);
        let x_com = local_centre_of_mass(&x_i, n.iter().map(|(x, _)| x));
        // The target on the agent, on the centre of mass, or anywhere.
        let x_trg = planar(match trg_kind { 0 => x_i, 1 => x_com, _ => trg }, dims);
        let a = target_attraction(&x_i, &x_com, &x_trg, &p);
        prop_assert!(finite(&a), "target_attraction({x_i:?}, {x_com:?}, {x_trg:?}, {p:?}) = {a:?}");
        let s = saturated_attraction(&a, p.v0);
        prop_assert!(s.norm() <= p.v0 * (1.0 + 1e-12), "|ṽ_trg| = {} > v0 = {}", s.norm(), p.v0);
        let v_d = tracking_velocity(&x_i, &v_i, &x_trg, n.iter().map(|(x, v)| (x, v)), &p);
        prop_assert!(
            finite(&v_d),
            "tracking_velocity({x_i:?}, {v_i:?}, {x_trg:?}, {n:?}, {p:?}) = {v_d:?}"
        );
    }
}

/// A configuration with every controller parameter drawn from its valid range.
#[derive(Debug, Clone)]
struct AgentCase {
    scenario: Scenario,
    dims: usize,
    v_max: f64,
    timeout: f64,
    flock: FlockingParams,
    track: TrackingParams,
}

fn agent_case() -> impl Strategy<Value = AgentCase> {
    (
        prop_oneof![
            Just(Scenario::Flocking),
            Just(Scenario::Target),
            Just(Scenario::Hover)
        ],
        dims(),
        positive(1e3),
        log_uniform(1e-3, 1e6),
        flocking_params(),
        tracking_params(),
    )
        .prop_map(|(scenario, dims, v_max, timeout, flock, track)| AgentCase {
            scenario,
            dims,
            v_max,
            timeout,
            flock,
            track,
        })
}

fn config_of(c: &AgentCase) -> Config {
    let mut cfg = Config::default();
    cfg.scenario = c.scenario;
    cfg.space.dims = c.dims as u32;
    cfg.robot.v_max = c.v_max;
    cfg.radio.neighbour_timeout = c.timeout;
    cfg.clock.phase = Phase::Random;
    cfg.flocking.v_flock = c.flock.v_flock;
    // The tracking case's pair parameters are used for both controllers.
    cfg.flocking.repulsion = c.track.pair.repulsion;
    cfg.flocking.r0 = c.track.pair.r0;
    cfg.flocking.friction = c.track.pair.friction;
    cfg.flocking.r_min = c.track.pair.r_min;
    cfg.flocking.arena_size = c.flock.arena_size;
    cfg.flocking.shill = c.flock.shill;
    cfg.flocking.wall_width = c.flock.wall_width;
    cfg.target.v0 = c.track.v0;
    cfg.target.r_com = c.track.r_com;
    cfg.target.r_trg = c.track.r_trg;
    cfg.target.transition = c.track.transition;
    cfg
}

proptest! {
    #![proptest_config(proptest_config())]

    // Guards Agent::on_sense: its desired velocity is always finite and never faster than v_max.
    #[test]
    fn agent_desired_velocity_is_finite_and_capped(
        case in agent_case(),
        id in 0u32..8,
        x_i in position(),
        v_i in velocity(),
        target in position(),
        raw in prop::collection::vec((0u32..8, any::<u8>(), position(), tiny(), velocity()), 0..8),
        ticks in 1usize..4,
    ) {
        let cfg = config_of(&case);
        prop_assert_eq!(cfg.validate(), Ok(()));
        let dims = case.dims;
        let mut agent = Agent::new(id, &cfg);
        let mut t = agent.first_tick();
        let x_i = planar(x_i, dims);
        for k in 0..ticks {
            // Each tick delivers the same neighbours again, stamped anew.
            let msgs: Vec<RadioMsg> = raw
                .iter()
                .map(|(sender, kind, anywhere, offset, vel)| {
                    let pos = planar(neighbour_position(&x_i, *kind, anywhere, offset), dims);
                    let vel = planar(*vel, dims);
                    RadioMsg {
                        sender: *sender,
                        sent_at: (t - 1.0).max(0.0),
                        arrived_at: t,
                        pos: [pos.x, pos.y, pos.z],
                        vel: [vel.x, vel.y, vel.z],
                        ..Default::default()
                    }
                })
                .collect();
            let v = planar(v_i * (k as f64 + 1.0) / ticks as f64, dims);
            let trg = planar(target, dims);
            let s = SenseHeader {
                version: PROTOCOL_VERSION,
                agent: id,
                seq: k as u64 + 1,
                step: 0,
                t,
                pos: [x_i.x, x_i.y, x_i.z],
                vel: [v.x, v.y, v.z],
                target: [trg.x, trg.y, trg.z],
                n_msgs: msgs.len() as u32,
                flags: 0,
            };
            let c = agent.on_sense(&s, &msgs).expect("a well-formed sample is answered");
            let v_d = Vec3::new(c.desired_vel[0], c.desired_vel[1], c.desired_vel[2]);
            prop_assert!(finite(&v_d), "desired velocity {v_d:?} for {s:?}, {msgs:?}, {case:?}");
            prop_assert!(
                v_d.norm() <= case.v_max + 1e-12,
                "|v_d| = {} > v_max = {}", v_d.norm(), case.v_max
            );
            if dims == 2 {
                prop_assert_eq!(v_d.z, 0.0);
            }
            prop_assert!(c.next_tick.is_finite() && c.next_tick >= t);
            t = c.next_tick;
        }
    }
}
