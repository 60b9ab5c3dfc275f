//! The world's publisher of one agent's sense samples, on a static data segment sized
//! for the worst case and replaced by a larger one when a sample needs more room.
//!
//! Why static: iceoryx2 0.10 gives every port on a growing (`PowerOfTwo`) data segment
//! a private table of 255 segment slots, about 288 kB per port on each side, which
//! was most of the world's memory per agent (docs/PERFORMANCE.md). A static segment
//! has no such table, and a page of it that is never written costs nothing (shared
//! memory pages are created on first write), so sizing it for the worst case costs
//! address space, not memory. A sample larger than the room makes the world drop the
//! publisher and create one with twice the room; the agent's subscriber connects to
//! the new one on its next receive and still gets the samples the old one delivered
//! before them (iceoryx2 keeps a departed publisher's delivered samples readable).
//! Not for: what a sample holds (see `exchange` and `free`), the other ports (`ports`).

use super::error::ExchangeError;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::update_connections::UpdateConnections;
use iceoryx2::prelude::*;
use swarm_ipc::{IpcError, SenseService};
use swarm_model::delivered::Delivered;
use swarm_model::protocol::{RadioMsg, SenseHeader};

type SensePub = Publisher<ipc::Service, [RadioMsg], SenseHeader>;

/// One agent's sense service and the world's current publisher on it.
pub(super) struct SensePort {
    // Declared first, so that it is dropped before the service.
    publisher: Option<SensePub>,
    room: usize,
    service: SenseService,
}

impl SensePort {
    /// A publisher on `service` with room for `room` radio messages per sample.
    pub(super) fn create(service: SenseService, room: usize) -> Result<SensePort, IpcError> {
        let room = room.max(1);
        let publisher = Some(publisher(&service, room)?);
        Ok(SensePort {
            publisher,
            room,
            service,
        })
    }

    /// Sends one sample; returns whether it reached a subscriber.
    pub(super) fn publish<M: Delivered + ?Sized>(
        &mut self,
        agent: u32,
        h: &SenseHeader,
        msgs: &M,
    ) -> Result<bool, ExchangeError> {
        let n = msgs.count();
        if n > self.room {
            self.grow(agent, n)?;
        }
        let publisher = self
            .publisher
            .as_ref()
            .ok_or(ExchangeError::NoSensePublisher(agent))?;
        let mut sample = publisher
            .loan_slice_uninit(n)
            .map_err(IpcError::port("cannot loan a sense sample"))?;
        *sample.user_header_mut() = *h;
        let sample = sample.write_from_fn(|k| *msgs.msg(k));
        let delivered = sample
            .send()
            .map_err(IpcError::port("cannot send a sense sample"))?;
        Ok(delivered > 0)
    }

    /// Connects the publisher to the subscribers there are now (the agent's), which it
    /// would otherwise do in its first send: mapping their queues is the slow part of a
    /// first send, and the world does it before its clock starts.
    pub(super) fn connect(&self) -> Result<(), IpcError> {
        match &self.publisher {
            Some(p) => p.update_connections().map_err(IpcError::port(
                "cannot connect a sense publisher to its agent",
            )),
            None => Ok(()),
        }
    }

    /// Replaces the publisher by one with room for at least `needed` messages (twice
    /// the old room or more). The service allows one publisher, so the old one goes
    /// first; if the new one cannot be created the port has none and says so.
    fn grow(&mut self, agent: u32, needed: usize) -> Result<(), IpcError> {
        let room = needed.max(2 * self.room);
        self.publisher = None;
        self.publisher = Some(publisher(&self.service, room)?);
        swarm_ipc::debug!(
            "agent {agent}'s sense publisher replaced: room {} -> {room} messages per sample",
            self.room
        );
        self.room = room;
        Ok(())
    }
}

fn publisher(service: &SenseService, room: usize) -> Result<SensePub, IpcError> {
    service
        .publisher_builder()
        .initial_max_slice_len(room)
        .allocation_strategy(AllocationStrategy::Static)
        .backpressure_strategy(BackpressureStrategy::DiscardData)
        .create()
        .map_err(IpcError::port("cannot create a sense publisher"))
}
