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


def test_reset_takes_gymnasiums_options_and_numpy_seeds():
    # Issue 33 item 4: options= was a TypeError; np.int64 and 1.5 gave "not iterable" TypeErrors.
    batch = flockbox.BatchSimulation(scenario(), seeds=SEEDS)
    obs, info = batch.reset(seed=10, options={})
    assert batch.seeds == [10, 11, 12] and list(info["seed"]) == [10, 11, 12]
    batch.reset(seed=np.int64(5), options=None)
    assert batch.seeds == [5, 6, 7]
    batch.reset(seed=np.uint64(2), index=np.int64(1))
    assert batch.seeds == [5, 2, 7]
    batch.reset(seed=np.array([3, 4, 5]))
    assert batch.seeds == [3, 4, 5]
    with pytest.raises(flockbox.ScenarioError, match=r"reset: seed = 1.5: a seed must be"):
        batch.reset(seed=1.5)
    with pytest.raises(flockbox.ScenarioError, match=r"reset: seed = True: a seed must be"):
        batch.reset(seed=True)
    with pytest.raises(flockbox.ScenarioError, match=r"reset: seed\[1\] = 2.5"):
        batch.reset(seed=[1, 2.5, 3])
    with pytest.raises(ValueError, match=r"options key 'render_mode' is not known"):
        batch.reset(options={"render_mode": "human"})
    with pytest.raises(TypeError, match=r"reset: options = 3 \(int\): need a dict or None"):
        batch.reset(options=3)
    assert batch.seeds == [3, 4, 5]  # the refused calls changed nothing


def test_a_terminated_member_is_frozen_and_stays_terminated():
    # Issue 33 item 4: members kept stepping after the leader reached the source. A wide success radius
    # makes the leaders arrive early, at different steps.
    sc = flockbox.load_scenario(DEFAULT, steps=1500, overrides={"metrics.source_tolerance": 6.5})
    batch = flockbox.BatchSimulation(sc, seeds=SEEDS, threads=2)
    frozen = {}  # member -> (step_index, positions) when it terminated
    for _ in range(30):
        before = batch.positions
        obs, reward, terminated, truncated, info = batch.step(k=50)
        for b in range(len(SEEDS)):
            if b in frozen:
                assert terminated[b] and not truncated[b]
                assert info["step_index"][b] == frozen[b][0] and info["steps_taken"][b] == 0 and reward[b] == 0.0
                assert np.array_equal(obs["positions"][b], frozen[b][1]) and np.array_equal(before[b], frozen[b][1])
            elif terminated[b]:
                frozen[b] = (info["step_index"][b], obs["positions"][b])
        if terminated.all():
            break
    assert len(frozen) >= 2 and len({s for s, _ in frozen.values()}) >= 2, frozen
    for b, (stop, positions) in frozen.items():
        assert 0 < stop < sc.steps
        # It stopped at the step the leader arrived: a single run of that many steps has just arrived.
        sim = flockbox.Simulation(sc.with_seed(SEEDS[b]), trails=False)
        sim.step(k=stop)
        assert np.array_equal(sim.positions, positions)
        assert sim.summary()["leader"]["reached_source"]
        sim2 = flockbox.Simulation(sc.with_seed(SEEDS[b]), trails=False)
        sim2.step(k=stop - 1)
        assert not sim2.summary()["leader"]["reached_source"]


def test_wrong_calls_are_one_line_naming_the_argument():
    # Issue 33 item 9 for the batch: pybind11's message listed the whole (B, n, 2) actions array.
    batch = flockbox.BatchSimulation(scenario(), seeds=SEEDS)
    actions = np.zeros((3, 8, 2))
    cases = [
        (lambda: batch.step(actions, 5), r"BatchSimulation.step: positional argument 2 = 5 \(int\) is not taken"),
        (lambda: batch.step(actions, k=1.5), r"step: k = 1.5 \(float\): need an int >= 0"),
        (lambda: batch.step(actoins=actions), r"unknown keyword argument 'actoins' \(numpy.ndarray of shape \(3, 8, 2\)"),
        (lambda: batch.reset(index=0.5), r"reset: index = 0.5 \(float\): need an int >= 0"),
    ]
    for call, message in cases:
        with pytest.raises(TypeError, match=message) as e:
            call()
        assert "\n" not in str(e.value) and "array(" not in str(e.value), str(e.value)
    assert list(batch.step(actions, k=np.int64(2))[4]["steps_taken"]) == [2, 2, 2]


def test_info_counts_the_agent_steps_whose_certificate_broke():
    # Issue 33 item 7 for the batch: dcbf relaxes its rows (slack) while its status stays "optimal".
    for name, expect_broken in (("flockbox", False), ("dcbf", True)):
        sc = flockbox.load_scenario(DEFAULT, steps=300, overrides={"safety.filter": name})
        batch = flockbox.BatchSimulation(sc, seeds=[5])
        sim = flockbox.Simulation(sc.with_seed(5), trails=False)
        total, broken = 0, 0
        for _ in range(30):
            *_, info = batch.step(k=10)
            total += int(info["certificate_broken"][0])
            for _ in range(10):
                sim.step()
                broken += int((~sim.certificate_holds).sum())
        assert total == broken and (total > 0) == expect_broken, (name, total)
