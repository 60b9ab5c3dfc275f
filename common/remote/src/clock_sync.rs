//! The clock exchange's arithmetic, NTP style, as pure functions: one exchange's four
//! timestamps give a [`ClockSample`] (round-trip time and the offset of the world's clock
//! from the agent's); the [`ClockEstimator`] follows the smallest-rtt sample of the last
//! [`WINDOW`] (the 8 exchanges at admission, then one per second); [`ClockStats`]
//! summarises an agent's samples (rtt p50/p99/max, offset last/min/max, in ms).
//!
//! `t1` is the agent's CLOCK_MONOTONIC at the query, `t2` the world's at its receipt,
//! `t3` the world's at the reply, `t4` the agent's at the reply's receipt:
//! `rtt = (t4 − t1) − (t3 − t2)`, `offset = ((t2 − t1) + (t3 − t4)) / 2` (world minus
//! agent, so `local = world − offset`).
//! Not for: carrying the timestamps (`wire::ClockQuery`/`ClockReply`), sending the
//! queries (the far end) or answering them (the bridge).

use std::collections::VecDeque;

/// The exchanges made at admission, and the window the estimate follows after it.
pub const WINDOW: usize = 8;

/// One exchange's result.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ClockSample {
    /// The round trip minus the world's time between receipt and reply (ns, ≥ 0).
    pub rtt_ns: u64,
    /// The world's clock minus the agent's (ns; negative when the world's is behind).
    pub offset_ns: i64,
}

impl ClockSample {
    /// The sample of one exchange. Each clock is read only against itself (`t4 − t1`
    /// on the agent's, `t3 − t2` on the world's), so the two clocks may be anywhere; the
    /// sums are taken in 128 bits so no u64 wraps, a negative rtt (a reply older than its
    /// query: clocks stepped) counts as 0, and the offset saturates at i64's range.
    pub fn from_timestamps(t1: u64, t2: u64, t3: u64, t4: u64) -> ClockSample {
        let (t1, t2, t3, t4) = (t1 as i128, t2 as i128, t3 as i128, t4 as i128);
        let rtt = (t4 - t1) - (t3 - t2);
        // Rounds toward negative infinity, so an offset and its mirror differ by
        // exactly their sign only when even; either way it is within 0.5 ns.
        let offset = ((t2 - t1) + (t3 - t4)).div_euclid(2);
        ClockSample {
            rtt_ns: rtt.clamp(0, u64::MAX as i128) as u64,
            offset_ns: offset.clamp(i64::MIN as i128, i64::MAX as i128) as i64,
        }
    }

    /// A world timestamp on the agent's clock: `local = world − offset` (saturating at
    /// 0 and `u64::MAX`).
    pub fn to_local(&self, world_ns: u64) -> u64 {
        local_of(world_ns, self.offset_ns)
    }
}

/// A world timestamp on the agent's clock given the offset (world − agent):
/// `world − offset`, saturating at 0 and `u64::MAX`.
pub fn local_of(world_ns: u64, offset_ns: i64) -> u64 {
    (world_ns as i128 - offset_ns as i128).clamp(0, u64::MAX as i128) as u64
}

/// The estimate of the world's clock: the smallest-rtt sample of the last [`WINDOW`]
/// (the one least delayed on either leg, so its offset is the most trustworthy).
#[derive(Debug, Clone, Default)]
pub struct ClockEstimator {
    window: VecDeque<ClockSample>,
}

impl ClockEstimator {
    pub fn new() -> ClockEstimator {
        ClockEstimator::default()
    }

    /// Takes one exchange's sample, forgetting the oldest beyond [`WINDOW`].
    pub fn push(&mut self, s: ClockSample) {
        if self.window.len() == WINDOW {
            self.window.pop_front();
        }
        self.window.push_back(s);
    }

    /// The smallest-rtt sample of the window (the earliest of equals), or `None` before
    /// the first exchange.
    pub fn best(&self) -> Option<ClockSample> {
        // `min_by_key` keeps the first of equal keys.
        self.window.iter().copied().min_by_key(|s| s.rtt_ns)
    }

    /// The offset (world − agent, ns) to use now: the best sample's, or 0 before any.
    pub fn offset_ns(&self) -> i64 {
        self.best().map_or(0, |s| s.offset_ns)
    }

    /// How many samples the window holds (≤ [`WINDOW`]).
    pub fn len(&self) -> usize {
        self.window.len()
    }

    pub fn is_empty(&self) -> bool {
        self.window.is_empty()
    }
}

/// An agent's (or all agents') exchanges, summarised in ms.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClockStats {
    pub exchanges: u64,
    pub rtt_p50_ms: f64,
    pub rtt_p99_ms: f64,
    pub rtt_max_ms: f64,
    /// The offset (world − agent) of the last sample given.
    pub offset_last_ms: f64,
    pub offset_min_ms: f64,
    pub offset_max_ms: f64,
}

/// The nearest-rank percentile `q` in (0, 1] of sorted values (as the run report's):
/// the value at rank ⌈q·n⌉, counted from 1.
fn nearest_rank(sorted: &[u64], q: f64) -> u64 {
    let n = sorted.len();
    let rank = ((q * n as f64).ceil() as usize).clamp(1, n);
    sorted[rank - 1]
}

fn ms(ns: f64) -> f64 {
    ns / 1e6
}

impl ClockStats {
    /// The statistics of `samples` in the order they were taken (the last one gives
    /// `offset_last_ms`), or `None` without samples. For a total over agents, give their
    /// samples concatenated: the "last" is then the last agent's.
    pub fn of(samples: &[ClockSample]) -> Option<ClockStats> {
        let last = samples.last()?;
        let mut rtts: Vec<u64> = samples.iter().map(|s| s.rtt_ns).collect();
        rtts.sort_unstable();
        let offsets = samples.iter().map(|s| s.offset_ns);
        Some(ClockStats {
            exchanges: samples.len() as u64,
            rtt_p50_ms: ms(nearest_rank(&rtts, 0.50) as f64),
            rtt_p99_ms: ms(nearest_rank(&rtts, 0.99) as f64),
            rtt_max_ms: ms(*rtts.last().expect("not empty") as f64),
            offset_last_ms: ms(last.offset_ns as f64),
            offset_min_ms: ms(offsets.clone().min().expect("not empty") as f64),
            offset_max_ms: ms(offsets.max().expect("not empty") as f64),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s(rtt_ns: u64, offset_ns: i64) -> ClockSample {
        ClockSample { rtt_ns, offset_ns }
    }

    #[test]
    fn four_timestamps_give_the_rtt_and_the_offset() {
        // The world is 1000 ns ahead; 30 ns out, 50 ns back, 20 ns in the world.
        // t1 = 100 (agent), t2 = 100 + 30 + 1000 = 1130, t3 = 1150 (world),
        // t4 = 1150 − 1000 + 50 = 200 (agent): rtt = 100 − 20 = 80,
        // offset = (1030 + 950) / 2 = 990 (the asymmetry, (30 − 50)/2, is the error).
        assert_eq!(
            ClockSample::from_timestamps(100, 1130, 1150, 200),
            s(80, 990)
        );
        // Symmetric legs: the offset is exact. World 500 ns behind, 40 ns each way.
        // t1 = 10_000, t2 = 9_540, t3 = 9_560, t4 = 10_100: rtt = 100 − 20 = 80,
        // offset = (−460 + −540) / 2 = −500.
        assert_eq!(
            ClockSample::from_timestamps(10_000, 9_540, 9_560, 10_100),
            s(80, -500)
        );
        // Same clock, instant: all zero.
        assert_eq!(ClockSample::from_timestamps(7, 7, 7, 7), s(0, 0));
    }

    #[test]
    fn the_clocks_may_be_anywhere_in_u64_and_nothing_wraps() {
        // Agent near 0, world near u64::MAX: offset ≈ +u64::MAX saturates at i64::MAX,
        // the rtt is still right (each clock is read only against itself).
        let w = u64::MAX - 100;
        let a = ClockSample::from_timestamps(5, w, w + 10, 35);
        assert_eq!(a, s(20, i64::MAX));
        // And the other way round: saturates at i64::MIN.
        let b = ClockSample::from_timestamps(w, 5, 15, w + 30);
        assert_eq!(b, s(20, i64::MIN));
        // A world 2^62 ns ahead fits and is exact: t1 = 0, t2 = t3 = 2^62 + 10, t4 = 20.
        let big = 1u64 << 62;
        assert_eq!(
            ClockSample::from_timestamps(0, big + 10, big + 10, 20),
            s(20, big as i64)
        );
    }

    #[test]
    fn a_reply_that_seems_older_than_its_query_has_rtt_zero() {
        // t4 − t1 = 10 but the world says it held the query 30 ns: −20 → 0.
        // offset = ((50 − 0) + (80 − 10)) / 2 = 60.
        assert_eq!(ClockSample::from_timestamps(0, 50, 80, 10), s(0, 60));
    }

    #[test]
    fn odd_offsets_round_toward_negative_infinity() {
        // (t2 − t1) + (t3 − t4) = 3 → 1; = −3 → −2.
        assert_eq!(ClockSample::from_timestamps(0, 3, 3, 3).offset_ns, 1);
        assert_eq!(ClockSample::from_timestamps(3, 0, 0, 0).offset_ns, -2);
    }

    #[test]
    fn world_times_go_to_the_local_clock_by_the_offset() {
        assert_eq!(s(0, 990).to_local(2_000), 1_010);
        assert_eq!(s(0, -500).to_local(9_500), 10_000);
        assert_eq!(s(0, 10).to_local(3), 0);
        assert_eq!(s(0, i64::MIN).to_local(u64::MAX), u64::MAX);
    }

    #[test]
    fn the_estimate_follows_the_smallest_rtt_of_the_last_eight() {
        let mut e = ClockEstimator::new();
        assert_eq!((e.best(), e.offset_ns(), e.is_empty()), (None, 0, true));
        // Admission: 8 exchanges, the 3rd has the smallest rtt.
        for (k, rtt) in [50, 40, 10, 60, 10, 70, 80, 90].into_iter().enumerate() {
            e.push(s(rtt, k as i64 * 100));
        }
        assert_eq!(e.len(), WINDOW);
        // The earliest of the two rtt-10 samples (offset 200), not the later (400).
        assert_eq!(e.best(), Some(s(10, 200)));
        // Two more: the window drops rtt 50 and 40; the 10s are still in it.
        e.push(s(30, 800));
        e.push(s(35, 900));
        assert_eq!(e.offset_ns(), 200);
        // One more pushes the first 10 out: the second 10 is the best.
        e.push(s(20, 1000));
        assert_eq!(e.offset_ns(), 400);
        // Two more push the second out too.
        e.push(s(25, 1100));
        e.push(s(25, 1200));
        // 13 pushes: 50 40 10 60 10 70 80 90 30 35 20 25 25; the last 8 are
        // 70 80 90 30 35 20 25 25, so the rtt-20 sample (offset 1000).
        assert_eq!(e.best(), Some(s(20, 1000)));
        assert_eq!(e.len(), WINDOW);
    }

    #[test]
    fn the_statistics_are_nearest_rank_in_ms() {
        assert_eq!(ClockStats::of(&[]), None);
        // 10 rtts 1..=10 ms: p50 = rank 5 = 5 ms, p99 = rank ⌈9.9⌉ = 10 = 10 ms.
        let samples: Vec<_> = (1..=10u64)
            .rev()
            .map(|k| s(k * 1_000_000, (k as i64 - 4) * 500_000))
            .collect();
        let st = ClockStats::of(&samples).unwrap();
        assert_eq!(st.exchanges, 10);
        assert_eq!(
            (st.rtt_p50_ms, st.rtt_p99_ms, st.rtt_max_ms),
            (5.0, 10.0, 10.0)
        );
        // Offsets (k − 4)·0.5 ms for k = 10 … 1: last is k = 1 → −1.5, min −1.5, max 3.
        assert_eq!(
            (st.offset_last_ms, st.offset_min_ms, st.offset_max_ms),
            (-1.5, -1.5, 3.0)
        );
        // One sample: every figure is its own.
        let one = ClockStats::of(&[s(250_000, -42_000)]).unwrap();
        assert_eq!(
            (
                one.exchanges,
                one.rtt_p50_ms,
                one.rtt_p99_ms,
                one.rtt_max_ms
            ),
            (1, 0.25, 0.25, 0.25)
        );
        assert_eq!(
            (one.offset_last_ms, one.offset_min_ms, one.offset_max_ms),
            (-0.042, -0.042, -0.042)
        );
        // 200 samples of rtt k µs (k = 1..=200): p50 = rank 100, p99 = rank 198.
        let many: Vec<_> = (1..=200u64).map(|k| s(k * 1000, 0)).collect();
        let st = ClockStats::of(&many).unwrap();
        assert_eq!(
            (st.rtt_p50_ms, st.rtt_p99_ms, st.rtt_max_ms),
            (0.1, 0.198, 0.2)
        );
    }
}
