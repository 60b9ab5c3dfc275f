//! The radio messages handed to an agent at one sensor tick, whatever holds them: a
//! slice (a sample read off shared memory, a test's array) or the in-process radio's
//! store of the step's messages with the recipient's list of indices into it.
//!
//! The in-process engine keeps one copy of each delivered message however many agents
//! hear it, and lends an agent its inbox as indices ([`Indexed`]), instead of writing
//! a 72-byte copy into every recipient's inbox and copying it out again at the sense.
//! Both views give the same messages in the same order, so an agent computes the same
//! bits from either.
//!
//! Not for: who receives a message or when (see `swarm_world`'s radio medium).

use crate::protocol::RadioMsg;

/// A sequence of delivered radio messages, in delivery order.
pub trait Delivered {
    /// How many messages there are.
    fn count(&self) -> usize;
    /// The `k`-th message in delivery order (`k < count()`).
    fn msg(&self, k: usize) -> &RadioMsg;
}

impl Delivered for [RadioMsg] {
    fn count(&self) -> usize {
        self.len()
    }
    fn msg(&self, k: usize) -> &RadioMsg {
        &self[k]
    }
}

impl Delivered for Vec<RadioMsg> {
    fn count(&self) -> usize {
        self.len()
    }
    fn msg(&self, k: usize) -> &RadioMsg {
        &self[k]
    }
}

impl<const N: usize> Delivered for [RadioMsg; N] {
    fn count(&self) -> usize {
        N
    }
    fn msg(&self, k: usize) -> &RadioMsg {
        &self[k]
    }
}

/// Messages named by their indices into a store they share with other recipients.
#[derive(Debug, Clone, Copy)]
pub struct Indexed<'a> {
    store: &'a [RadioMsg],
    idx: &'a [u32],
}

impl<'a> Indexed<'a> {
    /// The messages `store[idx[0]], store[idx[1]], …`; every index must be in `store`
    /// (reading one that is not panics, as a slice index does).
    pub fn new(store: &'a [RadioMsg], idx: &'a [u32]) -> Self {
        Indexed { store, idx }
    }

    /// The messages in order.
    pub fn iter(&self) -> impl Iterator<Item = &'a RadioMsg> + '_ {
        self.idx.iter().map(|&i| &self.store[i as usize])
    }
}

impl Delivered for Indexed<'_> {
    fn count(&self) -> usize {
        self.idx.len()
    }
    fn msg(&self, k: usize) -> &RadioMsg {
        &self.store[self.idx[k] as usize]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn m(sender: u32) -> RadioMsg {
        RadioMsg {
            sender,
            ..Default::default()
        }
    }

    #[test]
    fn an_indexed_view_gives_the_named_messages_in_index_order() {
        let store = [m(10), m(11), m(12)];
        let idx = [2, 0, 2];
        let v = Indexed::new(&store, &idx);
        assert_eq!(v.count(), 3);
        let senders: Vec<u32> = (0..v.count()).map(|k| v.msg(k).sender).collect();
        assert_eq!(senders, vec![12, 10, 12]);
        let by_iter: Vec<u32> = v.iter().map(|x| x.sender).collect();
        assert_eq!(by_iter, senders);
    }

    #[test]
    fn a_slice_is_its_own_delivery_order() {
        let s = vec![m(3), m(1)];
        assert_eq!(s.count(), 2);
        assert_eq!(s.msg(1).sender, 1);
        assert_eq!(s[..].msg(0).sender, 3);
    }
}
