//! Bakes the source id (see `source_id.rs`) into `swarm`, for `swarm source-id` (the git
//! commit of the provenance is baked into swarm-launch, see `launch/build.rs`); and links `swarm` as a position-dependent
//! executable on Linux (see `link_without_pie`).
//! Not for: anything the command does.

include!("source_id.rs");

/// Links `swarm` with `-no-pie` on Linux: a run starts it once per agent, and as a
/// position-independent executable each start had the dynamic loader apply its 14 000
/// relative relocations and copy the 70 pages they touch (about 0.4 ms of the 4–5 ms
/// of an agent's start-up; docs/PERFORMANCE.md, "Start-up"). Position-dependent, the
/// linker resolves them once and the pages stay shared. Only this binary: proc macros
/// and the other crates' binaries are linked as before.
fn link_without_pie() {
    if std::env::var("CARGO_CFG_TARGET_OS").as_deref() == Ok("linux") {
        println!("cargo:rustc-link-arg-bin=swarm=-no-pie");
    }
}

fn main() {
    emit_source_id(env!("CARGO_MANIFEST_DIR"));
    link_without_pie();
}
