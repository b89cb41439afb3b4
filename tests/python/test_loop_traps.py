"""The seeding and loop traps of issue 23, item 3, as regression tests."""
import os
import signal
import threading
import time

import numpy as np
import pytest

import flockbox
from conftest import DEFAULT, cli


LISTED = {"count": 3, "leader": 0, "radius": 0.1, "initial": [[3, 3, 0], [4, 3, 0], [3, 4, 0]]}


def listed_starts(**overrides):
    """The default scenario with three listed starts instead of random ones (nothing else is drawn)."""
    return flockbox.load_scenario(DEFAULT, steps=40, overrides={"agents": LISTED, **overrides})


def test_sensing_noise_follows_the_seed_on_listed_starts():
    a, b, c = (flockbox.Simulation(listed_starts(**{"sensing.noise_std": 0.05}).with_seed(s), trails=False)
               for s in (1, 2, 1))
    for sim in (a, b, c):
        sim.step(k=10)
    ga, gb, gc = (s.sensed_state()["gradients"] for s in (a, b, c))
    assert not np.array_equal(ga, gb)  # another seed, other noise
    assert np.array_equal(ga, gc)  # the same seed, the same noise
    # ... and an explicit sensing.noise_seed pins the noise whatever the run seed.
    pinned = [flockbox.Simulation(listed_starts(**{"sensing.noise_std": 0.05, "sensing.noise_seed": 9}).with_seed(s),
                                  trails=False) for s in (1, 2)]
    for sim in pinned:
        sim.step(k=10)
    assert np.array_equal(pinned[0].sensed_state()["gradients"], pinned[1].sensed_state()["gradients"])
    # Without noise nothing is drawn: every seed is the same run (documented, docs/python.md).
    exact = [flockbox.Simulation(listed_starts().with_seed(s), trails=False) for s in (1, 2)]
    for sim in exact:
        sim.step(k=10)
    assert np.array_equal(exact[0].positions, exact[1].positions)


def test_reset_without_a_seed_starts_a_new_reproducible_episode():
    sc = flockbox.load_scenario(DEFAULT, steps=40, overrides={"sensing.noise_std": 0.05})
    sim = flockbox.Simulation(sc, trails=False)
    seeds = []
    for _ in range(3):
        sim.reset()
        seeds.append(sim.scenario.seed)
    assert len(set(seeds)) == 3 and sc.seed not in seeds
    again = flockbox.Simulation(sc, trails=False)
    assert [again.reset() or again.scenario.seed for _ in range(3)] == seeds
    sim.reset(seed=5)
    assert sim.scenario.seed == 5 and sim.step_index == 0
    with pytest.raises(flockbox.ScenarioError, match=r"reset: seed = -3: a seed must be an integer in \[0, "):
        sim.reset(seed=-3)
    with pytest.raises(flockbox.ScenarioError, match="reset: seed = 1.5"):
        sim.reset(seed=1.5)


def test_batch_reset_without_a_seed_draws_fresh_seeds():
    batch = flockbox.BatchSimulation(listed_starts(), seeds=[1, 2])
    batch.reset()
    first = batch.seeds
    batch.reset()
    assert first != [1, 2] and batch.seeds != first


def test_batch_reward_does_not_depend_on_k():
    sc = flockbox.load_scenario(DEFAULT, steps=100)
    one = flockbox.BatchSimulation(sc, seeds=[1, 2])
    ten = flockbox.BatchSimulation(sc, seeds=[1, 2])
    r1 = sum(one.step()[1] for _ in range(100))
    r10 = sum(ten.step(k=10)[1] for _ in range(10))
    assert np.allclose(r1, r10, rtol=1e-12, atol=0)
    assert np.all(r1 < 0)


def test_batch_reports_the_filters_intervention_and_edges():
    batch = flockbox.BatchSimulation(flockbox.load_scenario(DEFAULT, steps=50), seeds=[1, 2])
    *_, info = batch.step(k=50)
    assert info["filter_cost"].shape == (2,) and np.all(info["filter_cost"] > 0)
    assert list(info["steps_taken"]) == [50, 50]
    assert len(batch.edges) == 2 and batch.edges[0].shape[1] == 2
    assert batch.mu[0].shape == batch.h[0].shape == (batch.edges[0].shape[0],)
    off = flockbox.BatchSimulation(flockbox.load_scenario(DEFAULT, steps=20, overrides={"safety.filter": "off"}),
                                   seeds=[1])
    assert off.step(k=20)[-1]["filter_cost"][0] == 0.0


def test_step_stops_at_the_horizon_and_the_hash_is_the_clis(tmp_path):
    sim = flockbox.Simulation(flockbox.load_scenario(DEFAULT, steps=300), trace_dir=tmp_path / "py", trails=False)
    sim.step(k=333)
    assert sim.step_index == 300 and sim.done
    with pytest.raises(RuntimeError, match=r"the run is over \(step_index = scenario.steps = 300\)"):
        sim.step()
    batch = flockbox.BatchSimulation(flockbox.load_scenario(DEFAULT, steps=30), seeds=[1])
    *_, truncated, info = batch.step(k=50)
    assert list(info["step_index"]) == [30] and list(info["steps_taken"]) == [30]
    cli("run", DEFAULT, "--steps", 300, "--out", tmp_path / "cli", "--no-plots", "--quiet")
    import json
    assert sim.finish_trace() == json.loads((tmp_path / "cli" / "summary.json").read_text())["trace_hash"]


@pytest.mark.parametrize("kind", ["single", "batch"])
def test_ctrl_c_interrupts_a_long_step_at_a_step_boundary(kind):
    sc = flockbox.load_scenario(flockbox.bench_scene(200, "flockbox", 10**6))
    target = flockbox.Simulation(sc, trails=False) if kind == "single" else flockbox.BatchSimulation(sc, seeds=[1, 2])
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    old = signal.signal(signal.SIGINT, signal.default_int_handler)
    t0 = time.monotonic()
    try:
        timer.start()
        with pytest.raises(KeyboardInterrupt):
            target.step(k=10**6)
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, old)
    assert time.monotonic() - t0 < 3.0
    if kind == "single":
        done = target.step_index
        assert 0 < done < 10**6
        target.step()  # left at a step boundary: it goes on
        assert target.step_index == done + 1
    else:
        *_, info = target.step()
        assert info["step_index"][0] == info["step_index"][1] > 1


def test_a_controller_cannot_step_or_reset_its_own_simulation():
    sim = flockbox.Simulation(listed_starts())
    with pytest.raises(RuntimeError, match="already inside step"):
        sim.step(controller=lambda s: s.step())
    with pytest.raises(RuntimeError, match="already inside step"):
        sim.step(controller=lambda s: s.reset())
    sim.step()  # and the Simulation is usable afterwards
    assert sim.step_index == 1


def test_save_png_converts_floats_and_clips_with_a_stated_rule(tmp_path):
    img = np.zeros((2, 3, 3))
    img[0, 0] = (0.5, 1.0, 1.7)
    img[0, 1] = (-0.2, 0.0, 0.25)
    flockbox.save_png(img, tmp_path / "f.png")
    back = flockbox.read_png(tmp_path / "f.png")[:, :, :3]
    assert list(back[0, 0]) == [128, 255, 255] and list(back[0, 1]) == [0, 0, 64]
    flockbox.save_png(np.full((1, 1, 3), 300.0 / 255.0), tmp_path / "g.png")
    assert list(flockbox.read_png(tmp_path / "g.png")[0, 0, :3]) == [255, 255, 255]
    flockbox.save_png(np.array([[[300, -4, 7]]]), tmp_path / "i.png")
    assert list(flockbox.read_png(tmp_path / "i.png")[0, 0, :3]) == [255, 0, 7]
    with pytest.raises(ValueError, match="NaN"):
        flockbox.save_png(np.full((1, 1, 3), np.nan), tmp_path / "n.png")
    with pytest.raises(ValueError, match=r"shape \(2, 2\)"):
        flockbox.save_png(np.zeros((2, 2)), tmp_path / "s.png")


def test_eval_quiet_prints_nothing(tmp_path, capfd):
    fam = DEFAULT.parents[1] / "families" / "mission_quick.json"
    flockbox.eval(fam, out=tmp_path / "e", filters=["flockbox"], seeds=[1], plots=False, quiet=True)
    out, err = capfd.readouterr()
    assert out == "" and err == ""
