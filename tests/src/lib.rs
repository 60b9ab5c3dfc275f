//! Helpers shared by the tests of the workspace (the one integration-test binary
//! `tests/tests/integration/`): find the release `swarm` executable, run it and read what
//! it left (`run`), take the one process-wide guard of the tests that start processes
//! (`serial`), find, signal and account for processes and their shared memory
//! (`process`), runs with agents on other machines over loopback (`remote`), a second
//! host on this machine (two network namespaces joined by a veth pair: `netns`), and the
//! proptest strategies of the property tests (`strategies`).
//! Not for: anything the product uses.

pub mod netns;
pub mod process;
pub mod python;
pub mod remote;
pub mod run;
pub mod serial;
pub mod strategies;
