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
