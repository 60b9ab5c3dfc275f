//! `--shard K/N`: the K-th of N disjoint parts of a sweep's runs, so that N machines
//! (a SLURM array, GNU parallel over hosts) can share one sweep directory. Run `i` of
//! the plan (grid order, then seed) belongs to part `i mod N + 1`: round robin, so that
//! every part gets a like share of every grid point.
//! Not for: running the part (see `execute`) or merging the parts (a sweep without
//! `--shard` on the same directory does that, see `command`).

use std::fmt;
use std::str::FromStr;

/// One part of a sweep: `k` of `n`, 1 ≤ k ≤ n.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    pub k: u32,
    pub n: u32,
}

impl Shard {
    /// Whether run `i` of the plan is in this part.
    pub(super) fn owns(self, i: usize) -> bool {
        i % self.n as usize == (self.k - 1) as usize
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.k, self.n)
    }
}

/// What `--shard K/N` takes, said after every error.
const USAGE: &str = "expected K/N with 1 <= K <= N, e.g. --shard 2/8 (part 2 of 8; with a SLURM array: --shard $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT and --array=1-N)";

/// A `--shard` value that is not a part of a sweep; each message ends with [`USAGE`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ShardError {
    /// No `/` between K and N.
    #[error("`{0}` has no `/`; {USAGE}")]
    NoSlash(String),
    /// K or N is not a whole number.
    #[error("`{part}` in `{text}` is not a whole number; {USAGE}")]
    NotWhole { part: String, text: String },
    /// Not 1 ≤ K ≤ N.
    #[error("`{0}` is not a part of the sweep; {USAGE}")]
    NotAPart(String),
}

impl FromStr for Shard {
    type Err = ShardError;

    /// `K/N` with 1 ≤ K ≤ N, e.g. `2/8`; the message of an error says what is valid.
    fn from_str(s: &str) -> Result<Shard, ShardError> {
        let (k, n) = s
            .split_once('/')
            .ok_or_else(|| ShardError::NoSlash(s.to_string()))?;
        let num = |x: &str| {
            x.trim().parse::<u32>().map_err(|_| ShardError::NotWhole {
                part: x.to_string(),
                text: s.to_string(),
            })
        };
        let (k, n) = (num(k)?, num(n)?);
        if n == 0 || k == 0 || k > n {
            return Err(ShardError::NotAPart(s.to_string()));
        }
        Ok(Shard { k, n })
    }
}

#[cfg(test)]
mod tests {
    use super::Shard;

    #[test]
    fn parts_are_parsed_and_bad_ones_refused() {
        assert_eq!("2/8".parse::<Shard>(), Ok(Shard { k: 2, n: 8 }));
        assert_eq!(" 1 / 1 ".parse::<Shard>(), Ok(Shard { k: 1, n: 1 }));
        for bad in ["0/3", "4/3", "1/0", "3", "a/3", "1/-2", "1/2/3", ""] {
            let e = bad.parse::<Shard>().unwrap_err().to_string();
            assert!(e.contains("expected K/N"), "{bad}: {e}");
        }
    }

    #[test]
    fn the_parts_cover_every_run_once() {
        for n in 1..=5u32 {
            for i in 0..23usize {
                let owners: Vec<u32> = (1..=n).filter(|&k| Shard { k, n }.owns(i)).collect();
                assert_eq!(owners.len(), 1, "run {i} of {n} parts: {owners:?}");
            }
        }
        // Round robin: part 2 of 3 has runs 1, 4, 7.
        let s = Shard { k: 2, n: 3 };
        assert_eq!((0..9).filter(|&i| s.owns(i)).collect::<Vec<_>>(), [1, 4, 7]);
    }
}
