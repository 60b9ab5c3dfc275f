//! Deterministic random streams: one independent generator per (seed, purpose, agent).
//!
//! A run is a pure function of its configuration, so every random draw comes from a
//! stream derived here, never from the OS. Streams are independent of each other, so
//! that, e.g., the radio's loss draws never shift an agent's GPS noise. Not for:
//! distributions (callers use `rand_distr`).

use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;

/// The generator used everywhere: fast, small, portable across platforms and versions.
pub type SimRng = Xoshiro256PlusPlus;

/// What a stream is for; part of its seed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u64)]
pub enum Stream {
    /// Initial positions and velocities.
    Init = 1,
    /// Per-agent GPS inner noise (Appendix B).
    Gps = 2,
    /// Per-agent outer noise of Eq. (1).
    Outer = 3,
    /// The radio medium: loss and jitter draws.
    Radio = 4,
    /// Per-agent sensor clock: phase, drift, jitter.
    Clock = 5,
    /// `swarm soak`'s choice of which agent a fault hits.
    Faults = 6,
    /// Per-agent second GPS error process, the one its radio messages carry under
    /// `radio.message_error = "independent"`.
    GpsMessage = 7,
    /// The radio's per-copy draws under `radio.range_test = "current"` (see [`keyed_uniform`]).
    RadioCopy = 8,
}

/// SplitMix64 finaliser: a bijective mix of 64 bits.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The generator for `stream` of agent `id` (use `id = 0` for world-wide streams).
pub fn stream(seed: u64, which: Stream, id: u64) -> SimRng {
    let s = mix(mix(mix(seed) ^ (which as u64)) ^ id);
    SimRng::seed_from_u64(s)
}

/// A uniform draw in `[0, 1)` that is a pure function of (seed, stream, `key`, `k`): a
/// counter-based generator, for draws that must not depend on the order in which they are
/// taken or on which others are taken (the `k`-th draw of the thing named by `key`).
pub fn keyed_uniform(seed: u64, which: Stream, key: [u64; 3], k: u64) -> f64 {
    let mut z = mix(mix(seed) ^ (which as u64));
    for part in key {
        z = mix(z ^ part);
    }
    let bits = mix(z ^ k);
    (bits >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::RngExt;

    #[test]
    fn streams_are_reproducible_and_distinct() {
        let a: u64 = stream(1, Stream::Gps, 3).random();
        let b: u64 = stream(1, Stream::Gps, 3).random();
        let c: u64 = stream(1, Stream::Gps, 4).random();
        let d: u64 = stream(1, Stream::Outer, 3).random();
        let e: u64 = stream(2, Stream::Gps, 3).random();
        assert_eq!(a, b);
        assert_ne!(a, c);
        assert_ne!(a, d);
        assert_ne!(a, e);
    }

    #[test]
    fn keyed_draws_are_pure_distinct_and_uniform() {
        let u = |key: [u64; 3], k| keyed_uniform(5, Stream::RadioCopy, key, k);
        assert_eq!(u([1, 2, 3], 0), u([1, 2, 3], 0));
        assert_ne!(u([1, 2, 3], 0), u([1, 2, 3], 1));
        assert_ne!(u([1, 2, 3], 0), u([1, 3, 2], 0));
        assert_ne!(
            u([1, 2, 3], 0),
            keyed_uniform(6, Stream::RadioCopy, [1, 2, 3], 0)
        );
        // 100 000 draws in [0, 1): mean 1/2 (standard error 0.0009) and each tenth about
        // 10 000 (standard deviation 95): ±0.005 and ±500 are over five of them.
        let mut bins = [0u32; 10];
        let mut sum = 0.0;
        for i in 0..100_000u64 {
            let x = u([i, 7, 9], 0);
            assert!((0.0..1.0).contains(&x));
            sum += x;
            bins[(x * 10.0) as usize] += 1;
        }
        assert!((sum / 1e5 - 0.5).abs() < 0.005, "{}", sum / 1e5);
        assert!(
            bins.iter().all(|&b| (9_500..=10_500).contains(&b)),
            "{bins:?}"
        );
    }
}
