"""swarm.sweep: swarm sweep's own code; its table holds the values of swarm sweep's CSV."""

import csv
import math

import swarm


def test_the_sweep_table_equals_swarm_sweeps_csv(tmp_path, cli):
    c = swarm.Config()
    c.update({"agents": 3, "duration": 2.0, "record.steady_after": 0.5})
    t = swarm.sweep(c, grid={"flocking.friction": [10, 50.5]}, seeds=2, out=tmp_path / "py", jobs=2, quiet=True)
    assert t.dir == tmp_path / "py" and len(t) == 4
    cli(
        "sweep", "--set", "agents=3", "--set", "duration=2.0", "--set", "record.steady_after=0.5",
        "--vary", "flocking.friction=10,50.5", "--seeds", "2", "--out", "cli", "--jobs", "2", "-q",
    )
    for name, table in [("sweep.csv", t), ("sweep-summary.csv", t.summary)]:
        with open(tmp_path / "cli" / name, newline="") as f:
            rows = list(csv.reader(f))
        assert list(table.columns) == rows[0]
        for k, col in enumerate(rows[0]):
            if "wall" in col:
                continue  # the wall time of each run is its own
            got = list(table[col])
            want = [r[k] for r in rows[1:]]
            if isinstance(table[col], list):
                assert got == want, col
            else:
                want = [float(w) if w else math.nan for w in want]
                assert all(g == w or (math.isnan(g) and math.isnan(w)) for g, w in zip(got, want)), col
    assert list(t["status"]) == ["completed"] * 4
    assert list(t["seed"]) == [1, 2, 1, 2]
    # Each run directory is the CLI's, byte for byte.
    run = "flocking.friction=50.5/seed=2"
    for f in ["config.toml", "metrics.csv", "trajectory.csv"]:
        assert (tmp_path / "py" / run / f).read_bytes() == (tmp_path / "cli" / run / f).read_bytes()


def test_a_bad_grid_value_is_a_config_error_naming_its_key(tmp_path):
    try:
        swarm.sweep(grid={"radio.delay": [0.1, -1]}, seeds=1, out=tmp_path / "s", quiet=True)
    except swarm.ConfigError as e:
        assert e.key == "radio.delay"
    else:
        raise AssertionError("no ConfigError")
    assert not (tmp_path / "s").exists()


def test_ctrl_c_stops_a_sweep_as_swarm_sweep_stops(tmp_path):
    import os
    import signal
    import subprocess
    import sys
    import time

    out = tmp_path / "s"
    script = (
        "import swarm\n"
        "c = swarm.Config()\n"
        "c.update({'agents': 10, 'duration': 600.0})\n"
        f"swarm.sweep(c, grid={{'flocking.friction': list(range(10, 40))}}, seeds=1, out={str(out)!r}, jobs=1, quiet=True)\n"
    )
    p = subprocess.Popen([sys.executable, "-c", script], stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while not list(out.glob("*/seed=1/summary.json")):
        assert p.poll() is None, f"the sweep ended early: {p.stderr.read()}"
        assert time.monotonic() < deadline, "no run finished within 60 s"
        time.sleep(0.05)
    os.kill(p.pid, signal.SIGINT)
    try:
        _, err = p.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        p.kill()
        raise AssertionError("the interrupted sweep did not end within 60 s")
    assert p.returncode == -signal.SIGINT and "KeyboardInterrupt" in err, err
    t = swarm.SweepTable(out)
    # The runs that finished are tabulated, the others are not: a rerun resumes them.
    assert 1 <= len(t) < 30 and set(t["status"]) == {"completed"}
