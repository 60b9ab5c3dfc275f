//! Lockstep's rule for an agent that keeps breaking the protocol: per agent, how many of
//! its commands were rejected in a row (an accepted command ends the row, a hello does
//! not), and whether the row has reached `limits::REJECTED_IN_A_ROW`, after which the
//! world puts its robot on failsafe and stops waiting for it (docs/AGENT_PROTOCOL.md §7).
//! Not for: what is rejected (see `sim::rejection`) or what failsafe does (see
//! `run::exchange`).

use swarm_ipc::limits::REJECTED_IN_A_ROW;

/// Per agent, its rejected commands since its last accepted one.
pub(super) struct RejectionRow {
    in_a_row: Vec<u32>,
}

impl RejectionRow {
    /// No rejection yet, for `agents` agents.
    pub(super) fn new(agents: usize) -> RejectionRow {
        RejectionRow {
            in_a_row: vec![0; agents],
        }
    }

    /// Agent `id`'s command was accepted: its row ends.
    #[inline]
    pub(super) fn accepted(&mut self, id: u32) {
        self.in_a_row[id as usize] = 0;
    }

    /// Agent `id`'s command was rejected: the length of its row if that has reached
    /// [`REJECTED_IN_A_ROW`] (this and every later rejection of the row), else `None`.
    #[inline]
    pub(super) fn rejected(&mut self, id: u32) -> Option<u32> {
        let n = &mut self.in_a_row[id as usize];
        *n = n.saturating_add(1);
        (*n >= REJECTED_IN_A_ROW).then_some(*n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_an_unbroken_row_of_rejections_reaches_the_limit() {
        let mut r = RejectionRow::new(2);
        for _ in 1..REJECTED_IN_A_ROW {
            assert_eq!(r.rejected(0), None);
        }
        // A valid answer after a burst that fits the command buffer ends the row.
        r.accepted(0);
        for _ in 1..REJECTED_IN_A_ROW {
            assert_eq!(r.rejected(0), None);
        }
        assert_eq!(r.rejected(1), None, "rows are per agent");
        assert_eq!(r.rejected(0), Some(REJECTED_IN_A_ROW));
        assert_eq!(r.rejected(0), Some(REJECTED_IN_A_ROW + 1));
        r.accepted(0);
        assert_eq!(r.rejected(0), None);
        assert_eq!(
            REJECTED_IN_A_ROW as usize,
            swarm_ipc::limits::COMMAND_BUFFER + 1
        );
    }
}
