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
}
