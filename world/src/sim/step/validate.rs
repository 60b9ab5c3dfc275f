//! Stage 2, validation: the checks every answer passes before the world holds it for
//! the commit ([`World::submit`]): who sent it (the protocol version, a known slot, the
//! slot's own id), whether it is the awaited answer (its sequence number), and its values
//! (finite, within `robot.v_max`, in the plane in 2D, a next tick in range). A refused
//! command is counted and changes nothing.
//! Not for: what a refusal says to its sender (see `rejection`) or free mode's offers
//! (see `free`).

use super::{Slot, World};
use crate::sim::rejection::Rejection;
use swarm_model::protocol::{Command, PROTOCOL_VERSION};
use swarm_model::vecmath::v3;

impl World {
    /// The checks of who sent a command, the same in every mode: the protocol version,
    /// a known slot, and the slot's own id.
    pub(super) fn check_sender(&self, slot: u32, c: &Command) -> Result<&Slot, Rejection> {
        if c.version != PROTOCOL_VERSION {
            return Err(Rejection::Version { got: c.version });
        }
        let Some(s) = self.slots.get(slot as usize) else {
            return Err(Rejection::UnknownAgent { slot });
        };
        if c.agent != slot {
            return Err(Rejection::WrongAgent {
                slot,
                claimed: c.agent,
            });
        }
        Ok(s)
    }

    fn check(&self, slot: u32, c: &Command) -> Result<(), Rejection> {
        let s = self.check_sender(slot, c)?;
        if !s.awaiting || self.pending[slot as usize].is_some() {
            return Err(Rejection::NotAwaiting { got_seq: c.seq });
        }
        if c.seq != s.seq {
            return Err(Rejection::StaleSequence {
                expected: s.seq,
                got: c.seq,
            });
        }
        self.check_values(c)
    }

    /// The checks of a command's values, the same in every mode.
    pub(super) fn check_values(&self, c: &Command) -> Result<(), Rejection> {
        let finite = |a: &[f64; 3]| a.iter().all(|x| x.is_finite());
        if !finite(&c.desired_vel) {
            return Err(Rejection::NonFinite {
                field: "desired_vel",
            });
        }
        if !c.next_tick.is_finite() {
            return Err(Rejection::NonFinite { field: "next_tick" });
        }
        if c.broadcast.enabled != 0 && !(finite(&c.broadcast.pos) && finite(&c.broadcast.vel)) {
            return Err(Rejection::NonFinite { field: "broadcast" });
        }
        let speed = v3(c.desired_vel).norm();
        let v_max = self.cfg.robot.v_max;
        if speed > v_max * (1.0 + 1e-9) {
            return Err(Rejection::TooFast { speed, v_max });
        }
        if self.ip.dims == 2 {
            if c.desired_vel[2] != 0.0 {
                return Err(Rejection::OutOfPlane {
                    field: "desired_vel",
                });
            }
            if c.broadcast.enabled != 0 && (c.broadcast.pos[2] != 0.0 || c.broadcast.vel[2] != 0.0)
            {
                return Err(Rejection::OutOfPlane { field: "broadcast" });
            }
        }
        if c.next_tick < 0.0 || c.next_tick > self.time() + 1e4 {
            return Err(Rejection::BadNextTick {
                next_tick: c.next_tick,
            });
        }
        Ok(())
    }

    /// Takes agent `slot`'s answer; it is committed by the next [`advance`](Self::advance).
    /// A bad command is refused and counted, and changes nothing.
    pub fn submit(&mut self, slot: u32, c: &Command) -> Result<(), Rejection> {
        match self.check(slot, c) {
            Ok(()) => {
                self.pending[slot as usize] = Some(*c);
                self.any_pending = true;
                Ok(())
            }
            Err(r) => {
                self.stats.rejected_commands += 1;
                Err(r)
            }
        }
    }
}
