"""flockbox.load_scenario / Scenario / ScenarioError (src/python/bind_scenario.cpp)."""
import json
import re

import numpy as np
import pytest

import flockbox
from conftest import DEFAULT, cli


def test_load_file_and_properties():
    s = flockbox.load_scenario(DEFAULT)
    assert (s.name, s.n, s.leader, s.filter, s.seed) == ("default", 8, 0, "flockbox", 5)
    assert s.dt == 0.01 and s.steps == 3000
    assert s.initial_positions.shape == (8, 2) and s.initial_positions.dtype == np.float64


def test_seed_steps_and_overrides_as_the_cli():
    s = flockbox.load_scenario(DEFAULT, seed=3, steps=50, overrides={"safety.filter": "paper", "agents.count": 6})
    assert (s.seed, s.steps, s.filter, s.n) == (3, 50, "paper", 6)
    # Another seed draws other initial states (agents.random).
    other = s.with_seed(4)
    assert other.seed == 4 and not np.array_equal(other.initial_positions, s.initial_positions)
    assert np.array_equal(s.with_seed(3).initial_positions, s.initial_positions)


def test_dict_equals_file():
    doc = json.loads(DEFAULT.read_text())
    a, b = flockbox.load_scenario(doc), flockbox.load_scenario(DEFAULT)
    assert a.source == "<dict>"
    assert a.to_dict() == b.to_dict()
    assert np.array_equal(a.initial_positions, b.initial_positions)


@pytest.mark.parametrize("key,value,words", [
    ("safety.d_r", -1, ["d_r", "-1"]),
    ("agents.colour", "red", ["colour"]),
    ("safety.filter", "magic", ["filter", "magic"]),
])
def test_errors_name_the_key_with_the_clis_line(tmp_path, key, value, words):
    with pytest.raises(flockbox.ScenarioError) as e:
        flockbox.load_scenario(str(DEFAULT), overrides={key: value})
    msg = str(e.value)
    assert "\n" not in msg
    for w in words:
        assert w in msg
    assert isinstance(e.value, ValueError)
    # The CLI prints the same line and exits 2, writing nothing.
    out = tmp_path / "run"
    p = cli("run", DEFAULT, "--set", f"{key}={json.dumps(value)}", "--out", out, "--quiet", check=False)
    assert p.returncode == 2
    assert p.stderr == f"flockbox: error: {msg}\n"
    assert not out.exists()


def test_missing_file_and_bad_values():
    with pytest.raises(flockbox.ScenarioError, match="nope.json"):
        flockbox.load_scenario("nope.json")
    with pytest.raises(TypeError, match="safety.d_r"):
        flockbox.load_scenario(DEFAULT, overrides={"safety.d_r": object()})
    # numpy values are plain JSON values
    s = flockbox.load_scenario(DEFAULT, overrides={"safety.d_r": np.float64(0.4), "agents.count": np.int64(5)})
    assert s.n == 5


def test_bench_scene_is_a_scenario():
    s = flockbox.load_scenario(flockbox.bench_scene(50, "off", 10))
    assert (s.n, s.filter, s.steps) == (50, "off", 10)


# One seed rule, as the CLI's: an integer in [0, 2**64 - 1]; -1 used to say "Unable to cast" (issue 24).
@pytest.mark.parametrize("bad", [-1, 2**64, 1.5, True, "7"])
def test_seeds_follow_the_one_seed_rule(bad):
    sc = flockbox.load_scenario(DEFAULT)
    rule = "a seed must be an integer in [0, 18446744073709551615]"
    with pytest.raises(flockbox.ScenarioError, match=r"load_scenario: seed = .*" + re.escape(rule)):
        flockbox.load_scenario(DEFAULT, seed=bad)
    with pytest.raises(flockbox.ScenarioError, match=re.escape(repr(bad)) + ": " + re.escape(rule)):
        sc.with_seed(bad)
    with pytest.raises(flockbox.ScenarioError, match=r"seeds\[1\]"):
        flockbox.BatchSimulation(sc, seeds=[1, bad])


def test_the_largest_seed_is_kept():
    assert flockbox.load_scenario(DEFAULT, seed=2**64 - 1).seed == 2**64 - 1
    assert flockbox.load_scenario(DEFAULT).with_seed(2**64 - 1).seed == 2**64 - 1


def test_scenario_keys_are_the_loaders_tables():
    keys = {k["key"]: k for k in flockbox.scenario_keys()}
    assert keys["dt"]["default"] == "0.01" and keys["dt"]["unit"] == "s"
    assert keys["safety.flockbox.margin"]["default"] == "auto"
    assert keys["followers.K_f"]["applies"] == 'followers.law = "orientation_free"'
    # Every key that always applies and has a JSON default loads with that default (one home for defaults).
    for key, k in keys.items():
        if k["applies"] or k["default"] in ("auto", "required", "none") or key == "agents.count":
            continue
        try:
            value = json.loads(k["default"])
        except ValueError:
            continue  # described in words ("fit")
        if key.startswith("field."):
            continue  # default.json gives the field by eigenvalues, which excludes field.H
        flockbox.load_scenario(DEFAULT, overrides={key: value})
