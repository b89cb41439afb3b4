"""flockbox.BatchSimulation (src/python/bind_batch.cpp, thread_pool.cpp)."""
import numpy as np
import pytest

import flockbox
from conftest import DEFAULT, without_timing

SEEDS = [1, 2, 3]


def scenario(steps=80):
    return flockbox.load_scenario(DEFAULT, steps=steps)


def test_batched_results_equal_single_runs_seed_by_seed():
    sc = scenario()
    batch = flockbox.BatchSimulation(sc, seeds=SEEDS, threads=2)
    assert (len(batch), batch.size, batch.n, batch.threads, batch.seeds) == (3, 3, 8, 2, SEEDS)
    batch.step(k=50)
    batch.step(k=30)
    singles = []
    for s in SEEDS:
        sim = flockbox.Simulation(sc.with_seed(s), trails=False)
        sim.step(k=80)
        singles.append(sim)
    for name in ("positions", "headings", "speeds", "gradients", "nominal_commands", "filtered_commands", "filter_status"):
        stacked = getattr(batch, name)
        assert stacked.shape[:2] == (3, 8), name
        for b, sim in enumerate(singles):
            assert np.array_equal(stacked[b], getattr(sim, name)), (name, b)
    for got, sim in zip(batch.summaries(), singles):
        assert without_timing(got) == without_timing(sim.summary())
    # Seeds really differ.
    assert not np.array_equal(batch.positions[0], batch.positions[1])


def test_one_thread_and_two_threads_agree():
    a = flockbox.BatchSimulation(scenario(), seeds=SEEDS + [4], threads=1)
    b = flockbox.BatchSimulation(scenario(), seeds=SEEDS + [4], threads=2)
    a.step(k=60)
    b.step(k=60)
    assert np.array_equal(a.positions, b.positions)


def test_gymnasium_conventions():
    batch = flockbox.BatchSimulation(scenario(steps=20), seeds=SEEDS)
    obs, info = batch.reset(seed=1)
    assert set(obs) == {"positions", "headings", "speeds", "gradients"}
    assert obs["positions"].shape == (3, 8, 2) and obs["headings"].shape == (3, 8)
    assert obs["speeds"].shape == (3, 8) and obs["gradients"].shape == (3, 8, 2)
    assert obs["positions"].dtype == np.float64
    assert list(info["seed"]) == SEEDS and list(info["step_index"]) == [0, 0, 0]
    actions = np.zeros((3, 8, 2))
    actions[:, :, 0] = 0.1
    obs, reward, terminated, truncated, info = batch.step(actions)
    assert reward.shape == (3,) and reward.dtype == np.float64 and np.all(reward < 0)
    assert terminated.dtype == np.bool_ and truncated.dtype == np.bool_
    assert np.allclose(reward, -info["leader_distance"])
    assert not truncated.any()
    assert np.array_equal(batch.nominal_commands, actions)
    # The same actions through a single Simulation give the same member.
    sim = flockbox.Simulation(scenario(steps=20).with_seed(2), trails=False)
    sim.step(nominal=actions[1])
    assert np.array_equal(obs["positions"][1], sim.positions)
    *_, truncated, info = batch.step(actions, k=19)
    assert truncated.all() and list(info["step_index"]) == [20, 20, 20]
    with pytest.raises(ValueError, match="actions"):
        batch.step(np.zeros((2, 8, 2)))


def test_reset_per_member_and_with_seeds():
    batch = flockbox.BatchSimulation(scenario(), seeds=SEEDS, threads=2)
    batch.step(k=10)
    before = batch.positions
    obs, info = batch.reset(7, index=1)
    assert batch.seeds == [1, 7, 3] and list(info["step_index"]) == [10, 0, 10]
    fresh = flockbox.Simulation(scenario().with_seed(7))
    assert np.array_equal(obs["positions"][1], fresh.positions)
    assert np.array_equal(obs["positions"][0], before[0])
    obs, _ = batch.reset(seed=100)  # Gymnasium's vector rule: member k gets seed + k
    assert batch.seeds == [100, 101, 102]
    obs, _ = batch.reset(seed=[5, 6, 7])
    assert batch.seeds == [5, 6, 7]
    with pytest.raises(IndexError):
        batch.reset(index=3)
    with pytest.raises(ValueError, match="2 seeds for 3"):
        batch.reset(seed=[1, 2])
    with pytest.raises(ValueError, match="seeds"):
        flockbox.BatchSimulation(scenario(), seeds=[])
    # One seed rule (issue 24): never negative, never wrapped past 2**64 - 1 by seed + k.
    with pytest.raises(flockbox.ScenarioError, match="reset: seed = -1: a seed must be"):
        batch.reset(seed=-1)
    with pytest.raises(flockbox.ScenarioError, match="the last member's"):
        batch.reset(seed=2**64 - 2)
    with pytest.raises(flockbox.ScenarioError, match=r"reset: seed\[2\] = 18446744073709551616"):
        batch.reset(seed=[1, 2, 2**64])
