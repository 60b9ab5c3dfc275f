//! Bakes the source id (see `source_id.rs`) into `swarm`, for `swarm source-id`.
//! Not for: anything the command does.

include!("source_id.rs");

fn main() {
    emit_source_id(env!("CARGO_MANIFEST_DIR"));
}
