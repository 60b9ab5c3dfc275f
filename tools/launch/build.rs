//! Bakes the git commit the launch layer is built from (with whether the tree was dirty)
//! into it, for the provenance of every summary.json and sweep.toml
//! (`run_files::provenance`), recomputed when HEAD moves or any source changes.
//! Not for: the source id of `swarm` (see `tools/build.rs`).

include!("../source_id.rs");

/// `git -C root args…`'s standard output, trimmed, if git ran and succeeded.
fn git(root: &std::path::Path, args: &[&str]) -> Option<String> {
    let out = std::process::Command::new("git")
        .arg("-C")
        .arg(root)
        .args(args)
        .output()
        .ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

/// `SWARM_GIT_COMMIT` (the commit, or "unknown") and `SWARM_GIT_DIRTY` ("true",
/// "false" or "unknown"), recomputed when HEAD moves (the sources are watched already).
fn emit_git(manifest_dir: &str) {
    let root = std::path::Path::new(manifest_dir).join("../..");
    let commit = git(&root, &["rev-parse", "HEAD"]).filter(|c| !c.is_empty());
    let dirty = commit.as_ref().and_then(|_| {
        git(&root, &["status", "--porcelain", "--untracked-files=no"]).map(|s| !s.is_empty())
    });
    if let Some(dir) = git(&root, &["rev-parse", "--git-dir"]) {
        let dir = root.join(dir);
        println!("cargo:rerun-if-changed={}", dir.join("HEAD").display());
        if let Some(common) = git(&root, &["rev-parse", "--git-common-dir"]) {
            let common = root.join(common);
            println!(
                "cargo:rerun-if-changed={}",
                common.join("packed-refs").display()
            );
            if let Some(head_ref) = git(&root, &["symbolic-ref", "-q", "HEAD"]) {
                println!("cargo:rerun-if-changed={}", common.join(head_ref).display());
            }
        }
    }
    println!(
        "cargo:rustc-env=SWARM_GIT_COMMIT={}",
        commit.as_deref().unwrap_or("unknown")
    );
    let dirty = dirty.map_or("unknown", |d| if d { "true" } else { "false" });
    println!("cargo:rustc-env=SWARM_GIT_DIRTY={dirty}");
}

fn main() {
    // Every source watched, as for `swarm`'s source id, so that the dirty flag follows
    // the tree. The workspace root is two levels up.
    emit_source_id(concat!(env!("CARGO_MANIFEST_DIR"), "/.."));
    emit_git(env!("CARGO_MANIFEST_DIR"));
}
