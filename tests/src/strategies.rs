//! The proptest strategies of the property tests (parameters over their valid ranges,
//! vectors with exact zeros and tiny components) and the settings they run with.

use proptest::prelude::*;
use swarm_model::Vec3;

/// Smallest value drawn for parameters whose valid range is open at 0 (`(0, hi]`).
pub const LOWEST: f64 = 1e-300;

/// 256 cases; no regression files (a failure prints its minimal input instead).
pub fn proptest_config() -> ProptestConfig {
    ProptestConfig {
        cases: 256,
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

/// Log-uniform in `[lo, hi]`, plus both ends exactly.
pub fn log_uniform(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    prop_oneof![
        8 => (lo.ln()..=hi.ln()).prop_map(move |l| l.exp().clamp(lo, hi)),
        1 => Just(lo),
        1 => Just(hi),
    ]
}

/// A parameter valid in `(0, hi]`.
pub fn positive(hi: f64) -> impl Strategy<Value = f64> {
    log_uniform(LOWEST, hi)
}

/// A parameter valid in `[0, hi]`: zero, log-uniform or uniform.
pub fn non_negative(hi: f64) -> impl Strategy<Value = f64> {
    prop_oneof![
        1 => Just(0.0),
        4 => log_uniform(1e-6, hi),
        2 => 0.0..=hi,
    ]
}

/// One coordinate of a vector of scale `max`: exact zeros, ordinary and tiny values.
pub fn component(max: f64) -> impl Strategy<Value = f64> {
    prop_oneof![
        1 => Just(0.0),
        1 => Just(-0.0),
        6 => -max..=max,
        2 => -1.0..=1.0f64,
        1 => -1e-9..=1e-9f64,
        1 => prop_oneof![Just(max), Just(-max)],
    ]
}

/// A vector of scale `max`, each coordinate drawn by `component`.
pub fn vec3(max: f64) -> impl Strategy<Value = Vec3> {
    (component(max), component(max), component(max)).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

/// Every coordinate of `v` is finite.
pub fn finite(v: &Vec3) -> bool {
    v.iter().all(|c| c.is_finite())
}
