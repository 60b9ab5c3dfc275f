//! Finding out the provenance of a run or a sweep at its start: the build (baked in by
//! `tools/build.rs`), this process's command line, the time, the host and its CPU.
//! Not for: the format (see `swarm_rundir::Provenance`).

use super::directory::iso8601_utc;
use swarm_rundir::provenance::{Provenance, UNKNOWN};

/// The provenance of something this process starts now.
pub fn now() -> Provenance {
    Provenance {
        swarm_version: env!("CARGO_PKG_VERSION").to_string(),
        git_commit: env!("SWARM_GIT_COMMIT").to_string(),
        git_dirty: match env!("SWARM_GIT_DIRTY") {
            "true" => Some(true),
            "false" => Some(false),
            _ => None,
        },
        command_line: std::env::args_os()
            .map(|a| a.to_string_lossy().into_owned())
            .collect(),
        started_utc: iso8601_utc(),
        host: host_name(),
        cpu_model: cpu_model(),
        cores: std::thread::available_parallelism().map_or(0, |n| n.get() as u32),
    }
}

/// The kernel's host name.
pub fn host_name() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|s| s.trim().to_string())
        .ok()
        .filter(|s| !s.is_empty())
        .unwrap_or_else(|| UNKNOWN.to_string())
}

/// The first `model name` of `/proc/cpuinfo`.
fn cpu_model() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|text| model_name(&text))
        .unwrap_or_else(|| UNKNOWN.to_string())
}

/// The value of the first `model name` line of a `/proc/cpuinfo` text.
fn model_name(cpuinfo: &str) -> Option<String> {
    cpuinfo.lines().find_map(|l| {
        let (k, v) = l.split_once(':')?;
        (k.trim() == "model name").then(|| v.trim().to_string())
    })
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_cpu_model_is_the_first_model_name() {
        let text = "processor\t: 0\nvendor_id\t: AuthenticAMD\nmodel name\t: AMD EPYC 7B13\nprocessor\t: 1\nmodel name\t: other\n";
        assert_eq!(super::model_name(text).as_deref(), Some("AMD EPYC 7B13"));
        assert_eq!(super::model_name("processor : 0\n"), None);
    }

    #[test]
    fn the_build_and_the_process_are_described() {
        let p = super::now();
        assert_eq!(p.swarm_version, env!("CARGO_PKG_VERSION"));
        // Built in a git checkout (as the tests are), the commit is a full hash.
        let c = &p.git_commit;
        assert!(
            c == "unknown" || (c.len() == 40 && c.chars().all(|x| x.is_ascii_hexdigit())),
            "{c}"
        );
        assert_eq!(p.git_dirty.is_none(), c == "unknown");
        assert!(!p.command_line.is_empty());
        assert!(p.started_utc.ends_with('Z'));
        assert!(p.cores >= 1);
    }
}
