"""swarm.run: the arrays equal the CLI's CSV bit for bit, the GIL is released while a
run steps, Ctrl-C in Python stops a process run leaving nothing behind."""

import csv
import os
import pathlib
import signal
import subprocess
import sys
import textwrap
import threading
import time

import numpy as np
import pytest

import swarm

SMALL = {"agents": 4, "duration": 4.0, "record.steady_after": 1.0}


def small() -> swarm.Config:
    c = swarm.Config()
    c.update(SMALL)
    return c


def cli_sets() -> list:
    return [a for k, v in SMALL.items() for a in ("--set", f"{k}={v}")]


def read_csv(path: pathlib.Path) -> tuple:
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def assert_arrays_are_the_csv(r: swarm.Result, cli_dir: pathlib.Path, n: int) -> None:
    header, rows = read_csv(cli_dir / "trajectory.csv")
    assert header == ["t", "agent", "x", "y", "z", "vx", "vy", "vz"]
    assert len(rows) == r.t.shape[0] * n and r.x.shape == r.v.shape == (r.t.shape[0], n, 3)
    cols = np.array([[float(x) for x in row] for row in rows])
    # float() of the shortest round-trip text is the number written: equality is bit for bit.
    assert np.array_equal(cols[::n, 0], r.t)
    assert np.array_equal(cols[:, 1], np.tile(np.arange(n), r.t.shape[0]))
    assert np.array_equal(cols[:, 2:5], r.x.reshape(-1, 3))
    assert np.array_equal(cols[:, 5:8], r.v.reshape(-1, 3))
    header, rows = read_csv(cli_dir / "metrics.csv")
    assert list(r.metrics) == header
    for k, name in enumerate(header):
        want = np.array([float(row[k]) if row[k] else np.nan for row in rows])
        assert np.array_equal(r.metrics[name], want, equal_nan=True), name
    # And the files themselves are the CLI's, byte for byte.
    for name in ["config.toml", "trajectory.csv", "metrics.csv"]:
        assert (r.run_dir / name).read_bytes() == (cli_dir / name).read_bytes(), name


def test_in_process_arrays_equal_the_cli_csv_bit_for_bit(tmp_path, cli):
    r = swarm.run(small(), out=tmp_path / "py", quiet=True)
    assert r.run_dir == tmp_path / "py" and not r.interrupted
    assert r.summary["status"] == "completed" and r.summary["engine"] == "in-process"
    assert r.t.shape[0] > 10
    cli("run", "--in-process", *cli_sets(), "--out", "cli", "-q")
    assert_arrays_are_the_csv(r, tmp_path / "cli", 4)


def test_lockstep_arrays_equal_the_cli_csv_and_the_in_process_run(tmp_path, cli):
    r = swarm.run(small(), mode="lockstep", out=tmp_path / "py", quiet=True)
    assert r.summary["status"] == "completed" and r.summary["engine"] == "lockstep"
    cli("run", "--mode", "lockstep", *cli_sets(), "--out", "cli", "-q")
    assert_arrays_are_the_csv(r, tmp_path / "cli", 4)
    ref = swarm.run(small(), out=tmp_path / "ref", quiet=True)
    assert np.array_equal(r.x, ref.x) and np.array_equal(r.v, ref.v)


def test_a_run_that_cannot_start_is_a_run_error_with_bad_input(tmp_path):
    c = small()
    c.set("clock.mode", "realtime")
    with pytest.raises(swarm.RunError) as e:
        swarm.run(c, out=tmp_path / "a", quiet=True)
    assert e.value.bad_input and "drop --in-process" in str(e.value)
    swarm.run(small(), out=tmp_path / "b", quiet=True)
    with pytest.raises(swarm.RunError) as e:
        swarm.run(small(), out=tmp_path / "b", quiet=True)
    assert e.value.bad_input and "already holds a run" in str(e.value)
    with pytest.raises(swarm.RunError, match='did you mean "lockstep"'):
        swarm.run(small(), mode="lockstop", quiet=True)


def test_a_python_thread_keeps_running_while_a_run_steps(tmp_path):
    c = swarm.Config()
    c.update({"agents": 40, "duration": 1200.0})
    count = [0]
    stop = threading.Event()

    def spin():
        while not stop.is_set():
            count[0] += 1

    th = threading.Thread(target=spin)
    th.start()
    try:
        time.sleep(0.05)
        before, t0 = count[0], time.perf_counter()
        swarm.run(c, out=tmp_path / "r", quiet=True)
        during, wall = count[0] - before, time.perf_counter() - t0
    finally:
        stop.set()
        th.join()
    assert wall > 0.3, f"the run took {wall:.2f} s: too short to tell"
    # Held GIL: the thread would get ~no iterations (one switch per 5 ms at most, and
    # none while Rust holds it). Released: hundreds of thousands per second.
    assert during > 20_000 * wall, f"{during} iterations in {wall:.2f} s"


def test_ctrl_c_in_python_stops_a_process_run_and_leaves_nothing(tmp_path):
    # Realtime: 600 s of wall time, certainly still going when Ctrl-C comes (a lockstep
    # run of 3 agents ends in a fraction of a second).
    out = tmp_path / "r"
    script = textwrap.dedent(
        f"""
        import swarm
        c = swarm.Config()
        c.update({{"agents": 3, "duration": 600.0}})
        swarm.run(c, mode="realtime", out={str(out)!r}, quiet=True)
        """
    )
    p = subprocess.Popen(
        [sys.executable, "-c", script], stderr=subprocess.PIPE, text=True, env=dict(os.environ)
    )
    metrics = out / "metrics.csv"
    deadline = time.monotonic() + 60
    while not (metrics.exists() and metrics.read_text().count("\n") > 3):
        assert p.poll() is None, f"the run ended early: {p.stderr.read()}"
        assert time.monotonic() < deadline, "the run did not record within 60 s"
        time.sleep(0.05)
    os.kill(p.pid, signal.SIGINT)
    try:
        _, err = p.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        p.kill()
        pytest.fail("the interrupted run did not end within 60 s")
    # Python's own end at an uncaught KeyboardInterrupt: killed by SIGINT.
    assert p.returncode == -signal.SIGINT, err
    assert "KeyboardInterrupt" in err
    r = swarm.load(out)
    assert r.interrupted and r.summary["status"] == "interrupted"
    assert 0 < r.t[-1] < 600 and r.t.shape[0] == r.metrics["t"].shape[0]
    needle = f"--run-dir {out}"
    left = []
    for d in pathlib.Path("/proc").iterdir():
        try:
            cmd = (d / "cmdline").read_bytes().replace(b"\0", b" ").decode()
        except OSError:
            continue
        if needle in cmd:
            left.append(d.name)
    assert not left, f"processes of the run left: {left}"
    prefix = f"{os.environ['SWARM_NAMESPACE']}{p.pid}x"
    shm = [f for f in os.listdir("/dev/shm") if f.startswith(prefix)]
    assert not shm, f"/dev/shm files of the run left: {shm}"


def test_a_progress_callable_is_told_the_simulated_time(tmp_path):
    seen = []
    c = swarm.Config()
    c.update({"agents": 40, "duration": 1200.0})
    swarm.run(c, out=tmp_path / "r", quiet=True, progress=lambda t, d: seen.append((t, d)))
    assert seen and all(d == 1200.0 for _, d in seen)
    assert all(a[0] <= b[0] for a, b in zip(seen, seen[1:]))
