//! The Python package (tools/python): its pytest tests (tools/python/tests), run in the
//! tests' venv with the package installed from this checkout, against the release
//! `swarm`. Every pytest exit but 0 fails the test: 1 tests failed, 2 interrupted, 3
//! internal error, 4 usage error, 5 no tests collected (a broken collection must not
//! pass).
//! Not for: the package's behaviour itself (the pytest files say it).

use std::process::Command;
use swarm_e2e::python::{package_python, workspace};
use swarm_e2e::run::{swarm_bin, NAMESPACE};
use swarm_e2e::serial::serial;

#[test]
fn the_python_package_passes_its_pytest_tests() {
    let _serial = serial();
    let python = package_python();
    let ws = workspace();
    let out = Command::new(&python)
        .current_dir(&ws)
        .args([
            "-m",
            "pytest",
            "-q",
            "-p",
            "no:cacheprovider",
            "tools/python/tests",
        ])
        .env("SWARM_BIN", swarm_bin())
        .env("SWARM_NAMESPACE", NAMESPACE)
        .output()
        .expect("run pytest");
    let code = out.status.code();
    let why = match code {
        Some(0) => None,
        Some(1) => Some("tests failed"),
        Some(2) => Some("interrupted"),
        Some(3) => Some("pytest's internal error"),
        Some(4) => Some("pytest usage error"),
        Some(5) => Some("no tests collected"),
        _ => Some("pytest ended abnormally"),
    };
    assert!(
        why.is_none(),
        "pytest: {} (exit {code:?})\nstdout:\n{}\nstderr:\n{}",
        why.unwrap_or_default(),
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains(" passed"), "{stdout}");
}
