//! The Python of the tests of the Python agent (`examples/python/raw/flocking_agent.py`): a
//! virtual environment with the pinned iceoryx2 and zenoh bindings of
//! `examples/python/requirements.txt`, made once from PyPI in
//! `<workspace>/target/py-venv-0.10.0` (`python3 -m venv` + `python -m pip install -r`)
//! under a file lock, and made again whenever the requirements change (the file it was
//! made from is kept beside it). A test that needs it fails with what went wrong when it
//! cannot be made; it is never skipped.
//! Not for: running the agent (the tests give `PY examples/python/raw/flocking_agent.py` to
//! `swarm run --agent-cmd`).

use std::fs::{self, File};
use std::os::fd::AsRawFd;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The workspace root (the parent of `tests/`).
pub fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("the tests crate is in the workspace")
        .to_path_buf()
}

/// The agent program, relative to the workspace root (the tests run `swarm` there).
pub const AGENT: &str = "examples/python/raw/flocking_agent.py";

/// The path of the virtual environment's python, made first if need be.
///
/// # Panics
/// When the environment cannot be made (no `python3`, no network to PyPI, a failing
/// `pip install`): the message says which step failed and its output.
pub fn venv_python() -> PathBuf {
    static PY: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    PY.get_or_init(make_venv).clone()
}

fn make_venv() -> PathBuf {
    let ws = workspace();
    let target = ws.join("target");
    fs::create_dir_all(&target).expect("create target/");
    let dir = target.join("py-venv-0.10.0");
    let requirements = ws.join("examples/python/requirements.txt");
    let wanted = fs::read_to_string(&requirements)
        .unwrap_or_else(|e| panic!("{}: {e}", requirements.display()));
    // One maker at a time, across test processes too: flock(2) on a lock file beside it.
    let lock =
        File::create(target.join("py-venv-0.10.0.lock")).expect("create the venv's lock file");
    // SAFETY: flock on a descriptor this function owns; released when `lock` is dropped.
    let r = unsafe { libc::flock(lock.as_raw_fd(), libc::LOCK_EX) };
    assert_eq!(
        r,
        0,
        "flock on the venv's lock file: {}",
        std::io::Error::last_os_error()
    );
    let python = dir.join("bin/python");
    let stamp = dir.join("requirements.installed");
    if python.exists() && fs::read_to_string(&stamp).ok().as_deref() == Some(wanted.as_str()) {
        return python;
    }
    if dir.exists() {
        fs::remove_dir_all(&dir).unwrap_or_else(|e| panic!("remove {}: {e}", dir.display()));
    }
    step(
        "create the Python virtual environment",
        Command::new("python3").arg("-m").arg("venv").arg(&dir),
    );
    // Its own python's pip: a venv copied from elsewhere keeps scripts (bin/pip) whose
    // first line names the original's python.
    step(
        "install examples/python/requirements.txt from PyPI into it",
        Command::new(&python)
            .args([
                "-m",
                "pip",
                "install",
                "--disable-pip-version-check",
                "-q",
                "-r",
            ])
            .arg(&requirements),
    );
    step(
        "import the iceoryx2 and zenoh bindings",
        Command::new(&python).args(["-c", "import iceoryx2, zenoh, tomllib"]),
    );
    fs::write(&stamp, &wanted).expect("write the venv's stamp");
    python
}

fn step(what: &str, cmd: &mut Command) {
    let out = cmd
        .output()
        .unwrap_or_else(|e| panic!("cannot {what}: {cmd:?}: {e}"));
    assert!(
        out.status.success(),
        "cannot {what}: {cmd:?} exited with {:?}\nstdout:\n{}\nstderr:\n{}",
        out.status.code(),
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// The venv's python with the package (`swarm`, tools/python) installed from this
/// checkout (`pip install ./tools/python`, under the venv's lock), again whenever a
/// source of the workspace is newer than the installed module. A stop-gap of the agent
/// helper's tests until the package helper's venv lands.
///
/// # Panics
/// When the venv cannot be made or the package not installed.
pub fn venv_python_with_package() -> PathBuf {
    static PY: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    PY.get_or_init(|| {
        let python = venv_python();
        let target = workspace().join("target");
        let lock =
            File::create(target.join("py-venv-0.10.0.lock")).expect("create the venv's lock file");
        // SAFETY: flock on a descriptor this function owns; released when `lock` is dropped.
        let r = unsafe { libc::flock(lock.as_raw_fd(), libc::LOCK_EX) };
        assert_eq!(r, 0, "flock: {}", std::io::Error::last_os_error());
        let installed = installed_module(&target.join("py-venv-0.10.0"));
        let sources = [
            "agent",
            "common",
            "world",
            "tools",
            "Cargo.toml",
            "Cargo.lock",
        ]
        .iter()
        .filter_map(|d| newest(&workspace().join(d)))
        .max();
        if installed.is_none() || sources > installed {
            step(
                "install the package from the checkout (pip install ./tools/python)",
                Command::new(&python)
                    .args(["-m", "pip", "install", "--disable-pip-version-check", "-q"])
                    .arg(workspace().join("tools/python")),
            );
        }
        python
    })
    .clone()
}

/// When the venv's `swarm/_swarm*.so` was written, if it is there.
fn installed_module(venv: &Path) -> Option<std::time::SystemTime> {
    let lib = fs::read_dir(venv.join("lib")).ok()?;
    lib.flatten()
        .filter_map(|py| fs::read_dir(py.path().join("site-packages/swarm")).ok())
        .flat_map(|d| d.flatten())
        .filter(|f| f.file_name().to_string_lossy().starts_with("_swarm"))
        .filter_map(|f| f.metadata().and_then(|m| m.modified()).ok())
        .max()
}

/// The newest modification time of the sources (`.rs`, `.py`, `.toml`, `.lock`) at or
/// under `path`.
fn newest(path: &Path) -> Option<std::time::SystemTime> {
    let meta = fs::metadata(path).ok()?;
    if meta.is_file() {
        let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
        return ["rs", "py", "pyi", "toml", "lock"]
            .contains(&ext)
            .then(|| meta.modified().ok())
            .flatten();
    }
    fs::read_dir(path)
        .ok()?
        .flatten()
        .filter(|e| e.file_name() != "target")
        .filter_map(|e| newest(&e.path()))
        .max()
}
