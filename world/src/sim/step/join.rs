//! Agents joining and leaving the step pipeline: an agent (re)joins with the step of its
//! first sensor tick ([`World::join`]), or its process is gone and its robot hovers on
//! failsafe, silent and deaf ([`World::set_down`]); and where each agent's slot stands
//! (waiting, active or down, awaiting an answer, its last and next tick).
//! Not for: deciding that a process is gone (the world process and the supervisor do).

use super::{SlotState, World};
use swarm_model::Vec3;

impl World {
    /// Agent `id` (re)joins; its sensor clock first fires at `first_tick` (s), or at the
    /// next step if that has passed. Its robot listens to the radio again.
    pub fn join(&mut self, id: u32, first_tick: f64) {
        let Some(slot) = self.slots.get_mut(id as usize) else {
            return;
        };
        let at = if first_tick.is_finite() {
            self.cfg.step_at_or_after(first_tick)
        } else {
            self.step
        };
        slot.state = SlotState::Active;
        slot.awaiting = false;
        // Free mode: the world never senses an agent; it keeps its own clock.
        slot.next_step = if self.free.on {
            u64::MAX
        } else {
            at.max(self.step)
        };
        self.pending[id as usize] = None;
        self.free.reset(id);
        self.radio.set_listening(id, true);
    }

    /// Agent `id`'s process is gone: its robot hovers on failsafe (desired velocity 0),
    /// stops broadcasting and stops receiving.
    pub fn set_down(&mut self, id: u32) {
        let Some(slot) = self.slots.get_mut(id as usize) else {
            return;
        };
        slot.state = SlotState::Down;
        slot.awaiting = false;
        slot.next_step = u64::MAX;
        self.pending[id as usize] = None;
        self.free.reset(id);
        self.desired[id as usize] = Vec3::zeros();
        self.radio.set_listening(id, false);
    }

    pub fn slot_state(&self, id: u32) -> Option<SlotState> {
        self.slots.get(id as usize).map(|s| s.state)
    }

    /// Whether agent `id` was sent a sample it has not answered yet.
    pub fn is_awaiting(&self, id: u32) -> bool {
        self.slots.get(id as usize).is_some_and(|s| s.awaiting)
    }

    /// Step at which agent `id` was last sensed.
    pub fn sensed_step(&self, id: u32) -> Option<u64> {
        self.slots.get(id as usize).map(|s| s.sensed_step)
    }

    /// Step of agent `id`'s next tick (`u64::MAX` if none is scheduled).
    pub fn next_step_of(&self, id: u32) -> Option<u64> {
        self.slots.get(id as usize).map(|s| s.next_step)
    }
}
