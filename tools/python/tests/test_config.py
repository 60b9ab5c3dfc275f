"""swarm.Config: the CLI's resolution and its messages, raised as swarm.ConfigError
naming the key."""

import pytest

import swarm
from conftest import WORKSPACE


def test_defaults_and_set_get_round_trip():
    c = swarm.Config()
    assert c.get("agents") == 10 and c.get("clock.mode") == "lockstep"
    c.set("agents", 7)
    c.set("radio.delay", 0.25)
    c.set("clock.mode", "free")
    c.set("target.position", [10, 0.5, 0])
    c["seed"] = 3
    assert (c["agents"], c["radio.delay"], c["clock.mode"], c["seed"]) == (7, 0.25, "free", 3)
    assert c.get("target.position") == [10.0, 0.5, 0.0]
    d = c.copy()
    d.set("agents", 8)
    assert c["agents"] == 7 and d["agents"] == 8
    assert swarm.Config.from_toml(c.to_toml()) == c


def test_a_bad_key_or_value_is_a_config_error_naming_the_key_as_the_cli_says_it(cli):
    c = swarm.Config()
    with pytest.raises(swarm.ConfigError) as e:
        c.set("radio.dely", 0.5)
    assert isinstance(e.value, ValueError)
    assert e.value.key == "radio.dely"
    assert "did you mean `radio.delay`?" in str(e.value)
    # The very message `swarm run --set` prints.
    r = cli("run", "--in-process", "--set", "radio.dely=0.5", check=False)
    assert r.returncode == 2
    assert r.stderr.strip() == f"swarm: {e.value}"
    with pytest.raises(swarm.ConfigError) as e:
        c.set("radio.delay", -1)
    assert e.value.key == "radio.delay" and "out of range" in str(e.value)
    r = cli("run", "--in-process", "--set", "radio.delay=-1", check=False)
    assert r.stderr.strip() == f"swarm: {e.value}"
    with pytest.raises(swarm.ConfigError) as e:
        c.set("clock.mode", "lockstop")
    assert e.value.key == "clock.mode" and 'did you mean "lockstep"?' in str(e.value)
    with pytest.raises(swarm.ConfigError) as e:
        c.get("agnets")
    assert e.value.key == "agnets" and "did you mean `agents`?" in str(e.value)
    # A refused set leaves the configuration as it was.
    assert c["radio.delay"] == swarm.Config()["radio.delay"]


def test_keys_that_depend_on_each_other_change_together_with_update():
    c = swarm.Config()
    with pytest.raises(swarm.ConfigError) as e:
        c.set("clock.dt", 0.5)
    assert e.value.key is None and "inconsistent" in str(e.value)
    # The same change with the key it depends on, checked once at the end.
    c.update({"clock.dt": 0.5, "robot.sensor_period": 0.5, "record.interval": 0.5})
    assert c["clock.dt"] == 0.5


def test_a_file_is_loaded_as_swarm_run_reads_it_and_its_errors_name_it(tmp_path, cli):
    f = tmp_path / "bad.toml"
    f.write_text("[radio]\ndelay = 'x'\n")
    with pytest.raises(swarm.ConfigError) as e:
        swarm.Config.load(f)
    assert e.value.key == "radio.delay" and str(e.value).startswith(f"{f}: ")
    r = cli("run", "--in-process", str(f), check=False)
    assert r.stderr.strip() == f"swarm: {e.value}"
    with pytest.raises(swarm.ConfigError, match="cannot read config file"):
        swarm.Config.load(tmp_path / "missing.toml")


def test_the_presets_are_the_files_of_scenarios():
    names = sorted(p.stem for p in (WORKSPACE / "scenarios").glob("*.toml"))
    assert sorted(swarm.Config.presets()) == names
    for n in names:
        text = (WORKSPACE / "scenarios" / f"{n}.toml").read_text()
        assert swarm.Config.preset(n) == swarm.Config.from_toml(text)
    with pytest.raises(swarm.ConfigError, match='did you mean "fig1-flocking"'):
        swarm.Config.preset("fig1-flock")
