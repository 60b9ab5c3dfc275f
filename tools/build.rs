//! Bakes the source id (see `source_id.rs`) into `swarm`, for `swarm source-id`.
//! Not for: anything the command does.

include!("source_id.rs");

fn main() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let (id, watch) = source_id(&root);
    for p in watch {
        println!("cargo:rerun-if-changed={}", p.display());
    }
    println!("cargo:rustc-env=SWARM_SOURCE_ID={id}");
}
