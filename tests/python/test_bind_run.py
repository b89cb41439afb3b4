"""flockbox.run / read_run (src/python/bind_run.cpp)."""
import csv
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
    with pytest.raises(flockbox.ScenarioError, match="--size '4x4': width and height must be in"):
        flockbox.run(DEFAULT, out=tmp_path / "bad", frames=True, size=(4, 4))
    with pytest.raises(flockbox.ScenarioError, match="--size needs --frames"):
        flockbox.run(DEFAULT, out=tmp_path / "bad", size=(400, 400))
    assert not (tmp_path / "bad").exists()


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


FAMILIES = DEFAULT.parents[1] / "families" / "mission_quick.json"


def test_eval_mirrors_the_cli(tmp_path):
    rows = flockbox.eval(FAMILIES, out=tmp_path / "py", filters=["flockbox"], seeds=[1], plots=False)
    cli("eval", FAMILIES, "--filters", "flockbox", "--seeds", "1", "--no-plots", "--out", tmp_path / "cli")
    with open(tmp_path / "cli" / "scorecard.csv", newline="") as f:
        cli_rows = list(csv.DictReader(f))
    assert len(rows) == len(cli_rows) > 0
    for a, b in zip(rows, cli_rows):
        assert a["family"] == b["family"] and a["filter"] == "flockbox"
        for k in a:
            if k != "steps_per_second":
                assert str(a[k]) == b[k] or a[k] == float(b[k]), k
    assert (tmp_path / "py" / "results.csv").read_text() == (tmp_path / "cli" / "results.csv").read_text()


def test_eval_bad_input_is_the_clis_line(tmp_path):
    with pytest.raises(flockbox.ScenarioError) as e:
        flockbox.eval(FAMILIES, out=tmp_path / "py", filters="magic", seeds=[1])
    p = cli("eval", FAMILIES, "--filters", "magic", "--seeds", "1", "--out", tmp_path / "cli", check=False)
    assert p.returncode == 2
    assert p.stderr.splitlines()[0] == f"flockbox eval: error: {e.value}"
    assert "magic" in str(e.value)


def test_render_draws_a_run_folder_as_flockbox_render_does(tmp_path):
    # Issue 33 item 5: render(read_run(dir)) was a raw pybind cast error.
    out = tmp_path / "r"
    flockbox.run(DEFAULT, out=out, steps=60, plots=False)
    cli("render", out, "--size", "320x240", "--no-frames")  # final.png: the last recorded step
    ref = flockbox.read_png(out / "final.png")[:, :, :3]
    run = flockbox.read_run(out)
    img = flockbox.render(run, size=(320, 240))
    assert img.shape == (240, 320, 3) and np.array_equal(img, ref)
    assert np.array_equal(flockbox.render(out, size=(320, 240)), ref)  # a path
    assert np.array_equal(flockbox.render(str(out), size=(320, 240), step=59), ref)  # the last step by number
    early = flockbox.render(run, size=(320, 240), step=0)
    assert not np.array_equal(early, ref)
    with pytest.raises(ValueError, match=r"render: step = 3 is not a recorded step of .* \(steps 0..59, every"):
        flockbox.render(run, step=3)
    with pytest.raises(TypeError, match=r"render: source = 42 \(int\): need a Simulation, a RunData \(read_run\) or a run folder path"):
        flockbox.render(42)
    with pytest.raises(TypeError, match=r"render: size = '320x240' \(str\): need \(width, height\)"):
        flockbox.render(run, size="320x240")
    with pytest.raises(ValueError, match=r"render: size \(4, 4\): need \(width, height\), two ints in \[16, 8192\]"):
        flockbox.render(run, size=(4, 4))


def test_the_cli_runs_from_the_package(tmp_path):
    # Issue 33 item 5: docstrings point to `flockbox render DIR`; the package runs the CLI itself
    # (python -m flockbox, and the installed `flockbox` script, tests/python/test_install.py).
    import subprocess
    import sys

    from conftest import python_env, SOURCE
    flockbox.run(DEFAULT, out=tmp_path / "r", steps=30, plots=False)
    p = subprocess.run([sys.executable, "-m", "flockbox", "render", str(tmp_path / "r"), "--size", "64x64", "--no-frames"],
                       cwd=SOURCE, env=python_env(), capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert flockbox.read_png(tmp_path / "r" / "final.png").shape == (64, 64, 4)
    p = subprocess.run([sys.executable, "-m", "flockbox", "render", str(tmp_path / "none")],
                       cwd=SOURCE, env=python_env(), capture_output=True, text=True)
    assert p.returncode == cli("render", tmp_path / "none", check=False).returncode != 0
    from flockbox.__main__ import main
    assert main(["--version"]) == 0
