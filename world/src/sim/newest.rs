//! The newest message of each sender among a tick's radio copies, as `(sender, emission
//! step)` pairs: the copy an agent's neighbour table keeps, and the one whose age of
//! information counts. In one pass over the copies with a per-sender mark, instead of a
//! sort per tick.
//! Not for: the ages themselves (see `World::commit` and `swarm_model::aoi`).

/// Marks, per sender id, where that sender's entry is in the list being reduced; all
/// clear between calls.
#[derive(Debug, Clone, Default)]
pub struct NewestPerSender {
    /// 0: not seen in this list; else the index of its entry + 1.
    at: Vec<u32>,
}

impl NewestPerSender {
    /// For sender ids `0..senders` (others are handled too, more slowly).
    pub fn new(senders: usize) -> Self {
        NewestPerSender {
            at: vec![0; senders],
        }
    }

    /// Keeps, of `sent`, one pair per sender with its largest step, in the order each
    /// sender first appears.
    pub fn keep(&mut self, sent: &mut Vec<(u32, u64)>) {
        let mut kept = 0;
        for r in 0..sent.len() {
            let (s, k) = sent[r];
            let at = match self.at.get(s as usize) {
                Some(&0) => None,
                Some(&j) => Some(j as usize - 1),
                // An id beyond the marks: look among the kept ones.
                None => sent[..kept].iter().position(|e| e.0 == s),
            };
            match at {
                Some(j) => sent[j].1 = sent[j].1.max(k),
                None => {
                    if let Some(m) = self.at.get_mut(s as usize) {
                        *m = kept as u32 + 1;
                    }
                    sent[kept] = (s, k);
                    kept += 1;
                }
            }
        }
        sent.truncate(kept);
        for &(s, _) in sent.iter() {
            if let Some(m) = self.at.get_mut(s as usize) {
                *m = 0;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The first way: sort, newest first, one per sender.
    fn reference(sent: &[(u32, u64)]) -> Vec<(u32, u64)> {
        let mut v = sent.to_vec();
        v.sort_unstable();
        v.reverse();
        v.dedup_by_key(|m| m.0);
        v.sort_unstable();
        v
    }

    #[test]
    fn by_hand() {
        let mut n = NewestPerSender::new(4);
        let mut v = vec![(2, 5), (1, 3), (2, 9), (1, 1), (3, 0), (2, 7)];
        n.keep(&mut v);
        assert_eq!(v, vec![(2, 9), (1, 3), (3, 0)]);
        // The marks are clear afterwards: the same sender in a new list starts afresh.
        let mut w = vec![(2, 1)];
        n.keep(&mut w);
        assert_eq!(w, vec![(2, 1)]);
    }

    #[test]
    fn equals_the_sort_on_random_lists_with_ids_beyond_the_marks() {
        let mut x = 0x9E37_79B9_7F4A_7C15u64;
        let mut next = move || {
            x ^= x >> 12;
            x ^= x << 25;
            x ^= x >> 27;
            x.wrapping_mul(0x2545_F491_4F6C_DD1D)
        };
        let mut n = NewestPerSender::new(16);
        for _ in 0..3000 {
            let len = (next() % 60) as usize;
            let mut v: Vec<(u32, u64)> = (0..len)
                .map(|_| ((next() % 20) as u32, next() % 8))
                .collect();
            let want = reference(&v);
            n.keep(&mut v);
            v.sort_unstable();
            assert_eq!(v, want);
        }
    }
}
