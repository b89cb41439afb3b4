"""flockbox.run / read_run (src/python/bind_run.cpp)."""
import json

import numpy as np
import pytest

import flockbox
from conftest import DEFAULT, cli, without_timing


def test_run_mirrors_the_cli(tmp_path):
    s = flockbox.run(DEFAULT, out=tmp_path / "py", steps=100, seed=2, overrides={"safety.filter": "paper"}, plots=False)
    assert s == json.loads((tmp_path / "py" / "summary.json").read_text())
    assert s["filter"] == "paper" and s["steps"] == 100 and s["seed"] == 2
    cli("run", DEFAULT, "--steps", 100, "--seed", 2, "--set", "safety.filter=paper", "--out", tmp_path / "cli",
        "--no-plots", "--quiet")
    c = json.loads((tmp_path / "cli" / "summary.json").read_text())
    assert s["trace_hash"] == c["trace_hash"] and without_timing(s) == without_timing(c)


def test_run_rejects_a_bad_scenario_and_writes_nothing(tmp_path):
    with pytest.raises(flockbox.ScenarioError, match="d_r"):
        flockbox.run(DEFAULT, out=tmp_path / "bad", overrides={"safety.d_r": -1})
    assert not (tmp_path / "bad").exists()
    with pytest.raises(ValueError, match="size"):
        flockbox.run(DEFAULT, out=tmp_path / "bad", size=(4, 4))


def test_read_run_loads_the_folder(tmp_path):
    flockbox.run(DEFAULT, out=tmp_path, steps=100, frames=True, every=50, size=(160, 120))
    r = flockbox.read_run(tmp_path)
    S = len(range(0, 100, 5)) + 1  # record_every 5, plus the last step 99
    assert (r.n, r.recorded_steps) == (8, S)
    assert r.agents["x"].shape == (S, 8) and r.agents["x"].dtype == np.float64
    assert r.positions.shape == (S, 8, 2) and r.t.shape == (S,)
    assert list(r.agents["step"][:, 0][-2:]) == [95, 99]
    assert np.all(r.agents["agent"] == np.arange(8))
    assert "role" not in r.agents
    assert r.edges["mu_ij"].ndim == 1 and len(r.edges["mu_ij"]) == len(r.edges["i"])
    assert r.summary["steps"] == 100 and r.scenario["name"] == "default"
    assert (tmp_path / "frames" / "frame_000001.png").exists() and (tmp_path / "final.png").exists()
    assert np.array_equal(r.positions[:, :, 1], r.agents["y"])
    with pytest.raises(RuntimeError):
        flockbox.read_run(tmp_path / "nothing")
