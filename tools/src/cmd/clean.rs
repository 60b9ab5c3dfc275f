//! `swarm clean`: removes the iceoryx2 files of this namespace's runs whose supervisor
//! is gone (a killed `swarm run` leaves them behind).
//! Not for: the files of live runs, which their supervisor removes itself.

use crate::error::Result;

/// `swarm clean`: removes the files and says how many.
pub fn run() -> Result<()> {
    let ns = swarm_ipc::namespace()?;
    let (runs, files) = swarm_launch::clean_stale(&ns)
        .map_err(|e| anyhow::anyhow!("cannot remove stale iceoryx2 files: {e}"))?;
    println!("removed {files} stale iceoryx2 file(s) of {runs} dead run(s) in namespace {ns:?}");
    Ok(())
}
