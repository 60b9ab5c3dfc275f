//! The payload bytes over zenoh: exactly the bytes of the iceoryx2 payloads
//! (docs/AGENT_PROTOCOL.md §4: `#[repr(C)]`, little-endian, no padding), written and
//! read field by field. A sense sample is its `SenseHeader` (112 bytes) followed by its
//! `n_msgs` `RadioMsg`s (72 bytes each); a command is one `Command` (144 bytes); a free
//! mode blackboard entry is one `Fix` (120 bytes). The clock exchange's own two messages
//! ([`ClockQuery`], [`ClockReply`]) are little-endian integers: a query is `t1` (8
//! bytes), or `t1` and the agent's previous sample's `rtt` and `offset` (24 bytes); a
//! reply is `t1`, `t2`, `t3` (24 bytes).
//! Not for: the key expressions (see `keys`) or what a message means (`swarm_model::protocol`).

use crate::clock_sync::ClockSample;
use crate::error::WireError;
use swarm_model::protocol::{Broadcast, Command, Fix, RadioMsg, SenseHeader};

/// Bytes of a `SenseHeader`.
pub const SENSE_HEADER_BYTES: usize = 112;
/// Bytes of a `RadioMsg`.
pub const RADIO_MSG_BYTES: usize = 72;
/// Bytes of a `Command`.
pub const COMMAND_BYTES: usize = 144;
/// Bytes of a `Fix`.
pub const FIX_BYTES: usize = 120;
/// Bytes of a [`ClockQuery`] without, and with, the previous sample.
pub const CLOCK_QUERY_BYTES: [usize; 2] = [8, 24];
/// Bytes of a [`ClockReply`].
pub const CLOCK_REPLY_BYTES: usize = 24;

struct Out(Vec<u8>);

impl Out {
    fn u32(&mut self, x: u32) {
        self.0.extend_from_slice(&x.to_le_bytes());
    }
    fn u64(&mut self, x: u64) {
        self.0.extend_from_slice(&x.to_le_bytes());
    }
    fn i64(&mut self, x: i64) {
        self.0.extend_from_slice(&x.to_le_bytes());
    }
    fn f64(&mut self, x: f64) {
        self.0.extend_from_slice(&x.to_le_bytes());
    }
    fn v3(&mut self, v: [f64; 3]) {
        v.iter().for_each(|&x| self.f64(x));
    }
}

/// A reader of a payload whose length was checked before.
struct In<'a>(&'a [u8]);

impl In<'_> {
    fn take<const N: usize>(&mut self) -> [u8; N] {
        let (head, rest) = self.0.split_at(N);
        self.0 = rest;
        head.try_into().expect("length checked before")
    }
    fn u32(&mut self) -> u32 {
        u32::from_le_bytes(self.take())
    }
    fn u64(&mut self) -> u64 {
        u64::from_le_bytes(self.take())
    }
    fn i64(&mut self) -> i64 {
        i64::from_le_bytes(self.take())
    }
    fn f64(&mut self) -> f64 {
        f64::from_le_bytes(self.take())
    }
    fn v3(&mut self) -> [f64; 3] {
        [self.f64(), self.f64(), self.f64()]
    }
}

/// A sense sample's bytes: its header, then its radio messages.
pub fn encode_sense(h: &SenseHeader, msgs: &[RadioMsg]) -> Vec<u8> {
    let mut o = Out(Vec::with_capacity(
        SENSE_HEADER_BYTES + msgs.len() * RADIO_MSG_BYTES,
    ));
    o.u32(h.version);
    o.u32(h.agent);
    o.u64(h.seq);
    o.u64(h.step);
    o.f64(h.t);
    o.v3(h.pos);
    o.v3(h.vel);
    o.v3(h.target);
    o.u32(h.n_msgs);
    o.u32(h.flags);
    for m in msgs {
        o.u32(m.sender);
        o.u32(m._reserved);
        o.f64(m.sent_at);
        o.f64(m.arrived_at);
        o.v3(m.pos);
        o.v3(m.vel);
    }
    o.0
}

/// A sense sample back from its bytes; its length must be a header and whole messages.
pub fn decode_sense(b: &[u8]) -> Result<(SenseHeader, Vec<RadioMsg>), WireError> {
    if b.len() < SENSE_HEADER_BYTES
        || !(b.len() - SENSE_HEADER_BYTES).is_multiple_of(RADIO_MSG_BYTES)
    {
        return Err(WireError::SenseLength(b.len()));
    }
    let mut i = In(b);
    let h = SenseHeader {
        version: i.u32(),
        agent: i.u32(),
        seq: i.u64(),
        step: i.u64(),
        t: i.f64(),
        pos: i.v3(),
        vel: i.v3(),
        target: i.v3(),
        n_msgs: i.u32(),
        flags: i.u32(),
    };
    let n = (b.len() - SENSE_HEADER_BYTES) / RADIO_MSG_BYTES;
    let msgs = (0..n)
        .map(|_| RadioMsg {
            sender: i.u32(),
            _reserved: i.u32(),
            sent_at: i.f64(),
            arrived_at: i.f64(),
            pos: i.v3(),
            vel: i.v3(),
        })
        .collect();
    Ok((h, msgs))
}

/// A command's bytes.
pub fn encode_command(c: &Command) -> Vec<u8> {
    let mut o = Out(Vec::with_capacity(COMMAND_BYTES));
    o.u32(c.version);
    o.u32(c.agent);
    o.u64(c.seq);
    o.v3(c.desired_vel);
    o.f64(c.next_tick);
    o.v3(c.broadcast.pos);
    o.v3(c.broadcast.vel);
    o.f64(c.broadcast.stamp);
    o.u32(c.broadcast.enabled);
    o.u32(c.broadcast._reserved);
    o.f64(c.tick_at);
    o.u64(c.wake_late_ns);
    o.u64(c.compute_ns);
    o.u32(c.skipped_ticks);
    o.u32(c._reserved);
    o.0
}

/// A command back from its bytes (exactly [`COMMAND_BYTES`]).
pub fn decode_command(b: &[u8]) -> Result<Command, WireError> {
    if b.len() != COMMAND_BYTES {
        return Err(WireError::CommandLength(b.len()));
    }
    let mut i = In(b);
    Ok(Command {
        version: i.u32(),
        agent: i.u32(),
        seq: i.u64(),
        desired_vel: i.v3(),
        next_tick: i.f64(),
        broadcast: Broadcast {
            pos: i.v3(),
            vel: i.v3(),
            stamp: i.f64(),
            enabled: i.u32(),
            _reserved: i.u32(),
        },
        tick_at: i.f64(),
        wake_late_ns: i.u64(),
        compute_ns: i.u64(),
        skipped_ticks: i.u32(),
        _reserved: i.u32(),
    })
}

/// A blackboard entry's bytes.
pub fn encode_fix(f: &Fix) -> Vec<u8> {
    let mut o = Out(Vec::with_capacity(FIX_BYTES));
    o.u32(f.version);
    o.u32(f.agent);
    o.u64(f.step);
    o.f64(f.t);
    o.v3(f.pos);
    o.v3(f.vel);
    o.v3(f.target);
    o.f64(f.epoch_t);
    o.u64(f.epoch_ns);
    o.u32(f.rejoin);
    o.u32(f.flags);
    o.0
}

/// A blackboard entry back from its bytes (exactly [`FIX_BYTES`]).
pub fn decode_fix(b: &[u8]) -> Result<Fix, WireError> {
    if b.len() != FIX_BYTES {
        return Err(WireError::FixLength(b.len()));
    }
    let mut i = In(b);
    Ok(Fix {
        version: i.u32(),
        agent: i.u32(),
        step: i.u64(),
        t: i.f64(),
        pos: i.v3(),
        vel: i.v3(),
        target: i.v3(),
        epoch_t: i.f64(),
        epoch_ns: i.u64(),
        rejoin: i.u32(),
        flags: i.u32(),
    })
}

/// The agent's half of a clock exchange: `t1`, its `CLOCK_MONOTONIC` ns when it sent
/// the query, and the result of its previous exchange (for the world's record).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ClockQuery {
    pub t1_ns: u64,
    pub last: Option<ClockSample>,
}

impl ClockQuery {
    /// Its bytes: `t1`, then, with `last`, its `rtt_ns` and `offset_ns`.
    pub fn encode(&self) -> Vec<u8> {
        let mut o = Out(Vec::with_capacity(CLOCK_QUERY_BYTES[1]));
        o.u64(self.t1_ns);
        if let Some(l) = self.last {
            o.u64(l.rtt_ns);
            o.i64(l.offset_ns);
        }
        o.0
    }

    /// A query back from its bytes (8 or 24).
    pub fn decode(b: &[u8]) -> Result<ClockQuery, WireError> {
        if !CLOCK_QUERY_BYTES.contains(&b.len()) {
            return Err(WireError::ClockQueryLength(b.len()));
        }
        let mut i = In(b);
        let t1_ns = i.u64();
        let last = (b.len() == CLOCK_QUERY_BYTES[1]).then(|| ClockSample {
            rtt_ns: i.u64(),
            offset_ns: i.i64(),
        });
        Ok(ClockQuery { t1_ns, last })
    }
}

/// The world's half of a clock exchange: the query's `t1`, and the bridge's
/// `CLOCK_MONOTONIC` ns at the query's receipt (`t2`) and at its reply (`t3`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ClockReply {
    pub t1_ns: u64,
    pub t2_ns: u64,
    pub t3_ns: u64,
}

impl ClockReply {
    /// Its bytes: `t1`, `t2`, `t3`.
    pub fn encode(&self) -> Vec<u8> {
        let mut o = Out(Vec::with_capacity(CLOCK_REPLY_BYTES));
        o.u64(self.t1_ns);
        o.u64(self.t2_ns);
        o.u64(self.t3_ns);
        o.0
    }

    /// A reply back from its bytes (exactly [`CLOCK_REPLY_BYTES`]).
    pub fn decode(b: &[u8]) -> Result<ClockReply, WireError> {
        if b.len() != CLOCK_REPLY_BYTES {
            return Err(WireError::ClockReplyLength(b.len()));
        }
        let mut i = In(b);
        Ok(ClockReply {
            t1_ns: i.u64(),
            t2_ns: i.u64(),
            t3_ns: i.u64(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The bytes of a `#[repr(C)]` value as iceoryx2 carries them.
    fn memory<T: Copy>(x: &T) -> Vec<u8> {
        // SAFETY: the protocol types are `#[repr(C)]` plain data without padding (their
        // layout test in swarm-model checks it), so every byte is initialised.
        unsafe { std::slice::from_raw_parts(x as *const T as *const u8, std::mem::size_of::<T>()) }
            .to_vec()
    }

    fn header() -> SenseHeader {
        SenseHeader {
            version: 2,
            agent: 3,
            seq: 0x0102_0304_0506_0708,
            step: 99,
            t: 1.25,
            pos: [1.0, -2.0, 3.5],
            vel: [0.1, 0.2, -0.3],
            target: [7.0, 8.0, 9.0],
            n_msgs: 2,
            flags: 2,
        }
    }

    fn msg(k: u32) -> RadioMsg {
        RadioMsg {
            sender: k,
            _reserved: 0,
            sent_at: 0.5 * k as f64,
            arrived_at: 0.75 * k as f64,
            pos: [k as f64, 1.0 / 3.0, f64::MIN_POSITIVE],
            vel: [-0.0, 1e300, -(k as f64)],
        }
    }

    #[test]
    fn the_bytes_are_those_of_the_iceoryx2_payloads_and_read_back_the_same() {
        let (h, msgs) = (header(), [msg(1), msg(5)]);
        let bytes = encode_sense(&h, &msgs);
        let mut expected = memory(&h);
        expected.extend(msgs.iter().flat_map(memory));
        assert_eq!(bytes, expected);
        assert_eq!(bytes.len(), SENSE_HEADER_BYTES + 2 * RADIO_MSG_BYTES);
        let (h2, m2) = decode_sense(&bytes).unwrap();
        assert_eq!((h2, m2.as_slice()), (h, &msgs[..]));

        let c = Command {
            version: 2,
            agent: 3,
            seq: 17,
            desired_vel: [0.5, -0.25, 0.0],
            next_tick: 2.0,
            broadcast: Broadcast {
                pos: [1.0, 2.0, 3.0],
                vel: [4.0, 5.0, 6.0],
                stamp: 1.5,
                enabled: 1,
                _reserved: 0,
            },
            tick_at: 1.5,
            wake_late_ns: 11,
            compute_ns: 12,
            skipped_ticks: 13,
            _reserved: 0,
        };
        let bytes = encode_command(&c);
        assert_eq!(bytes, memory(&c));
        assert_eq!(bytes.len(), COMMAND_BYTES);
        assert_eq!(decode_command(&bytes).unwrap(), c);
    }

    #[test]
    fn a_fix_is_the_bytes_of_the_blackboard_entry_and_reads_back_the_same() {
        let f = Fix {
            version: 2,
            agent: 4,
            step: 0x0a0b_0c0d_0e0f_1011,
            t: 12.5,
            pos: [1.0, -2.0, 1.0 / 3.0],
            vel: [0.5, -0.0, 1e-300],
            target: [9.0, 8.0, 7.0],
            epoch_t: 0.25,
            epoch_ns: 123_456_789_012,
            rejoin: 3,
            flags: 1,
        };
        let bytes = encode_fix(&f);
        assert_eq!(bytes, memory(&f));
        assert_eq!(bytes.len(), FIX_BYTES);
        assert_eq!(decode_fix(&bytes).unwrap(), f);
    }

    #[test]
    fn the_clock_messages_read_back_the_same() {
        let bare = ClockQuery {
            t1_ns: u64::MAX - 5,
            last: None,
        };
        assert_eq!(bare.encode(), (u64::MAX - 5).to_le_bytes());
        assert_eq!(ClockQuery::decode(&bare.encode()).unwrap(), bare);
        let with = ClockQuery {
            t1_ns: 7,
            last: Some(ClockSample {
                rtt_ns: 250_000,
                offset_ns: -1_234_567,
            }),
        };
        let bytes = with.encode();
        assert_eq!(bytes.len(), 24);
        assert_eq!(bytes[16..], (-1_234_567i64).to_le_bytes());
        assert_eq!(ClockQuery::decode(&bytes).unwrap(), with);
        let r = ClockReply {
            t1_ns: 1,
            t2_ns: 1 << 40,
            t3_ns: (1 << 40) + 9,
        };
        let bytes = r.encode();
        assert_eq!(bytes[8..16], (1u64 << 40).to_le_bytes());
        assert_eq!(ClockReply::decode(&bytes).unwrap(), r);
    }

    #[test]
    fn a_payload_of_the_wrong_length_is_refused() {
        assert_eq!(
            decode_fix(&[0; 119]).unwrap_err(),
            WireError::FixLength(119)
        );
        assert_eq!(
            decode_fix(&[0; 121]).unwrap_err(),
            WireError::FixLength(121)
        );
        for n in [0, 7, 9, 16, 23, 25] {
            assert_eq!(
                ClockQuery::decode(&vec![0; n]).unwrap_err(),
                WireError::ClockQueryLength(n)
            );
        }
        for n in [0, 8, 23, 25] {
            assert_eq!(
                ClockReply::decode(&vec![0; n]).unwrap_err(),
                WireError::ClockReplyLength(n)
            );
        }
        assert_eq!(
            decode_command(&[0; 143]).unwrap_err(),
            WireError::CommandLength(143)
        );
        assert_eq!(
            decode_sense(&[0; 111]).unwrap_err(),
            WireError::SenseLength(111)
        );
        assert_eq!(
            decode_sense(&[0; 112 + 71]).unwrap_err(),
            WireError::SenseLength(183)
        );
        assert!(decode_sense(&[0; 112]).unwrap().1.is_empty());
    }
}
