//! The clock exchange's arithmetic (placeholder until the far end's module is merged:
//! only the sample type the wire needs).
//! Not for: the wire bytes (see `wire`).

/// One clock exchange's result: the round-trip time and the offset (world clock minus
/// agent clock), ns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ClockSample {
    pub rtt_ns: u64,
    pub offset_ns: i64,
}
