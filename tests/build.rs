//! Bakes the source id of the `swarm` executable's sources (see `tools/source_id.rs`)
//! into the test helpers, which refuse a `target/release/swarm` built from others.
//! Not for: building the executable (the README's test command does that first).

include!("../tools/source_id.rs");

fn main() {
    emit_source_id(env!("CARGO_MANIFEST_DIR"));
}
