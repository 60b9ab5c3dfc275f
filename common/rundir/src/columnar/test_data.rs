//! Data the tests of the Parquet files share: awkward floats, metadata and metrics rows
//! (the runs of a small sweep are `sweep_runs`'s).
//! Not for: anything outside tests.

use super::keys::{CONFIG_KEY, PROVENANCE_KEY};
use crate::metrics::MetricsRow;

/// The metadata of a 2D run's file: its configuration and provenance.
pub(crate) fn meta() -> Vec<(String, String)> {
    vec![
        (
            CONFIG_KEY.to_string(),
            "agents = 3\n[space]\ndims = 2\n".into(),
        ),
        (PROVENANCE_KEY.to_string(), "{\"host\":\"h\"}".into()),
    ]
}

/// Awkward floats: a NaN with a payload, both zeros, the smallest subnormal, 0.1 + 0.2.
pub(crate) fn awkward() -> Vec<f64> {
    vec![
        f64::from_bits(0x7ff8_0000_0000_1234),
        -0.0,
        0.0,
        5e-324,
        0.1 + 0.2,
        f64::INFINITY,
        -1.0 / 3.0,
    ]
}

pub(crate) fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// Two metrics rows, the first without distances.
pub(crate) fn metrics_example() -> Vec<MetricsRow> {
    vec![
        MetricsRow {
            t: 0.0,
            psi_scal: -0.07,
            psi_vel: 2.0,
            min_dist: None,
            mean_nn_dist: None,
            collisions: 0,
        },
        MetricsRow {
            t: 0.1,
            psi_scal: 0.1 + 0.2,
            psi_vel: 1.0 / 3.0,
            min_dist: Some(5e-324),
            mean_nn_dist: Some(7.5),
            collisions: 12,
        },
    ]
}
