//! Bakes the source id of the `swarm` executable's sources (see `tools/source_id.rs`)
//! into the test helpers, which refuse a `target/release/swarm` built from others.
//! Not for: building the executable (the README's test command does that first).

include!("../tools/source_id.rs");

fn main() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let (id, watch) = source_id(&root);
    for p in watch {
        println!("cargo:rerun-if-changed={}", p.display());
    }
    println!("cargo:rustc-env=SWARM_SOURCE_ID={id}");
}
