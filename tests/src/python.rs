//! The Python of the tests of the Python agent (`examples/python/raw/flocking_agent.py`): a
//! virtual environment with the pinned iceoryx2 and zenoh bindings of
//! `examples/python/requirements.txt`, made once from PyPI in
//! `<workspace>/target/py-venv-0.10.0` (`python3 -m venv` + `python -m pip install -r`)
//! under a file lock, and made again whenever the requirements change (the file it was
//! made from is kept beside it). A test that needs it fails with what went wrong when it
//! cannot be made; it is never skipped. The package's tests get the same environment
//! with the package (tools/python) installed from this checkout ([`package_python`]),
//! again whenever its sources change.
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

/// The same virtual environment's python with the package `swarm` (tools/python, pip
/// installed from this checkout: maturin comes from PyPI) and pytest, installed again
/// whenever the package's sources changed (a stamp of them is kept beside it,
/// [`package_stamp`]).
///
/// # Panics
/// As [`venv_python`], and when `pip install ./tools/python` fails (its output is in the
/// message).
pub fn package_python() -> PathBuf {
    static PY: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    PY.get_or_init(install_package).clone()
}

fn install_package() -> PathBuf {
    let python = venv_python();
    let ws = workspace();
    let target = ws.join("target");
    let lock =
        File::create(target.join("py-venv-0.10.0.lock")).expect("create the venv's lock file");
    // SAFETY: flock on a descriptor this function owns; released when `lock` is dropped.
    let r = unsafe { libc::flock(lock.as_raw_fd(), libc::LOCK_EX) };
    assert_eq!(r, 0, "flock: {}", std::io::Error::last_os_error());
    let stamp_file = target.join("py-venv-0.10.0/swarm-flock.installed");
    let stamp = package_stamp();
    if fs::read_to_string(&stamp_file).ok().as_deref() == Some(stamp.as_str()) {
        return python;
    }
    step(
        "install numpy and pytest from PyPI into the venv",
        Command::new(&python).args([
            "-m",
            "pip",
            "install",
            "--disable-pip-version-check",
            "-q",
            "numpy>=1.24",
            "pytest>=8",
        ]),
    );
    step(
        "pip install ./tools/python (maturin from PyPI builds it)",
        Command::new(&python).current_dir(&ws).args([
            "-m",
            "pip",
            "install",
            "--disable-pip-version-check",
            "-q",
            "--force-reinstall",
            "--no-deps",
            "./tools/python",
        ]),
    );
    step(
        "import the package and numpy",
        Command::new(&python).args(["-c", "import swarm, numpy"]),
    );
    fs::write(&stamp_file, &stamp).expect("write the package's stamp");
    python
}

/// A stamp of everything the installed package is built from: the Rust sources
/// (`SWARM_SOURCE_ID`, which covers tools/python/src) and, hashed here, the Python
/// sources, pyproject.toml and the presets (scenarios/, built into the module).
pub fn package_stamp() -> String {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        let Ok(rd) = fs::read_dir(dir) else {
            return;
        };
        for e in rd.flatten() {
            let p = e.path();
            if p.is_dir() {
                if p.file_name().is_some_and(|n| n != "__pycache__") {
                    walk(&p, out);
                }
            } else {
                out.push(p);
            }
        }
    }
    let ws = workspace();
    let mut files = vec![ws.join("tools/python/pyproject.toml")];
    walk(&ws.join("tools/python/python"), &mut files);
    walk(&ws.join("scenarios"), &mut files);
    files.sort();
    // FNV-1a (64 bit) over each file's path and bytes.
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for f in &files {
        let rel = f
            .strip_prefix(&ws)
            .unwrap_or(f)
            .to_string_lossy()
            .into_owned();
        for b in rel.bytes().chain(fs::read(f).unwrap_or_default()) {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    }
    format!("{} {h:016x}\n", env!("SWARM_SOURCE_ID"))
}
