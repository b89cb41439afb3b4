"""flockbox.envs (src/python/flockbox/envs): the environments pass their checkers, agree with the
Simulation they drive, refuse bad arguments, and the checkers fail on envs that break each rule."""
import numpy as np
import pytest

import flockbox
from flockbox import envs
from conftest import DEFAULT

SIZE = (64, 48)


def flock_env(**kw):
    return envs.FlockEnv(DEFAULT, steps=kw.pop("steps", 20), **kw)


def climb(obs, speed=0.5):
    """(n, 2) commands heading every agent up its gradient (FlockEnv observation rows)."""
    g, th = obs[:, 4:6], obs[:, 2]
    err = np.angle(np.exp(1j * (np.arctan2(g[:, 1], g[:, 0]) - th)))
    return np.column_stack([np.full(len(obs), speed), np.clip(2.0 * err, -3.0, 3.0)])


# --- The three environments pass their checkers --------------------------------------------------

@pytest.mark.parametrize("render_mode", [None, "rgb_array"])
@pytest.mark.parametrize("safety_filter", [True, False])
def test_flock_env_passes_check_env(render_mode, safety_filter):
    envs.check_env(flock_env(render_mode=render_mode, render_size=SIZE, safety_filter=safety_filter), seed=3)


def test_vector_env_passes_check_vector_env():
    envs.check_vector_env(envs.FlockVectorEnv(DEFAULT, num_envs=3, steps=20, render_mode="rgb_array",
                                              render_size=SIZE), seed=4)


@pytest.mark.parametrize("max_neighbors", [None, 2, 0])
def test_parallel_env_passes_check_parallel_env(max_neighbors):
    envs.check_parallel_env(envs.FlockParallelEnv(DEFAULT, steps=20, max_neighbors=max_neighbors,
                                                  render_mode="rgb_array", render_size=SIZE), seed=5)


# --- FlockEnv is the Simulation it drives ----------------------------------------------------------

def test_flock_env_steps_the_simulation_with_the_action_as_nominal_command():
    env = flock_env()
    obs, info = env.reset(seed=7)
    assert info == {"leader_distance": info["leader_distance"], "agent_agent_contacts": 0, "step_index": 0, "seed": 7}
    sim = flockbox.Simulation(flockbox.load_scenario(DEFAULT, steps=20, seed=7), trails=False)
    assert np.array_equal(obs, np.column_stack([sim.positions, sim.headings, sim.speeds, sim.gradients]))
    for _ in range(5):
        action = climb(obs)
        obs, reward, terminated, truncated, info = env.step(action)
        sim.step(nominal=action)
        assert np.array_equal(obs[:, :2], sim.positions) and np.array_equal(obs[:, 4:], sim.gradients)
        assert np.array_equal(sim.nominal_commands, action)
        distance = np.linalg.norm(sim.positions[0] - env.scenario.source_position)
        assert reward == -info["leader_distance"] and reward == pytest.approx(-distance, rel=1e-15)
        requested = np.column_stack([sim.nominal_accel, action[:, 1]])
        assert np.array_equal(info["filter_change"], np.linalg.norm(sim.filtered_commands - requested, axis=1))
        assert info["filter_change_max"] == info["filter_change"].max()
        assert np.array_equal(info["certificate_holds"], sim.certificate_holds)
        assert info["certificate_held"] == bool(sim.certificate_holds.all())
        assert type(terminated) is bool and type(truncated) is bool and not (terminated or truncated)
    # The climbing command asks for more than a_max = 2 m/s^2 at the start: the filter changed it.
    env.reset(seed=7)
    assert env.step(climb(env.reset(seed=7)[0]))[4]["filter_change_max"] > 0


def test_safety_filter_off_applies_the_action_as_is():
    env = flock_env(safety_filter=False)
    assert env.simulation is None and env.scenario.filter == "off"
    obs, _ = env.reset(seed=2)
    *_, info = env.step(climb(obs))
    assert np.array_equal(info["filter_change"], np.zeros(8)) and not info["certificate_held"]
    assert env.simulation.scenario.filter == "off"


def test_terminated_is_the_batch_verdict_at_the_same_step():
    # A wide success radius makes the leader arrive within a few hundred steps under climb().
    sc = flockbox.load_scenario(DEFAULT, steps=1500, overrides={"metrics.source_tolerance": 6.5})
    env = envs.FlockEnv(sc)
    batch = flockbox.BatchSimulation(sc, seeds=[1])
    obs, _ = env.reset(seed=1)
    for k in range(1, 1500):
        action = climb(obs)
        obs, reward, terminated, truncated, info = env.step(action)
        _, b_reward, b_terminated, b_truncated, b_info = batch.step(action[None])
        assert (terminated, truncated) == (bool(b_terminated[0]), bool(b_truncated[0])), k
        assert reward == pytest.approx(b_reward[0], rel=1e-14)
        if terminated:
            break
    assert terminated and 0 < k < 1400 and env.simulation.time_to_source == pytest.approx((k - 1) * sc.dt)
    with pytest.raises(RuntimeError, match=r"FlockEnv.step: the episode ended .* at step \d+; call reset\(\)"):
        env.step(action)
    env.reset()
    assert env.simulation.time_to_source is None and env.step(action)[2] is False


def test_reset_seeds_follow_the_simulation_rule():
    env = flock_env()
    _, info = env.reset()
    assert info["seed"] == env.scenario.seed  # the first episode is the scenario's own seed
    seeds = [env.reset()[1]["seed"] for _ in range(3)]
    again = flock_env()
    again.reset()
    assert [again.reset()[1]["seed"] for _ in range(3)] == seeds and len(set(seeds)) == 3
    first = env.reset(seed=11)[0]
    assert np.array_equal(env.reset(seed=11)[0], first)
    with pytest.raises(flockbox.ScenarioError, match=r"seed = -1"):
        env.reset(seed=-1)
    with pytest.raises(ValueError, match=r"FlockEnv.reset: options key 'x' is not known"):
        env.reset(options={"x": 1})
    with pytest.raises(TypeError, match=r"FlockEnv.reset: options = 3 \(int\): need a dict or None"):
        env.reset(options=3)


def test_render_is_the_simulations_frame():
    env = flock_env(render_mode="rgb_array", render_size=SIZE)
    with pytest.raises(RuntimeError, match="render: no episode yet"):
        env.render()
    obs, _ = env.reset(seed=1)
    env.step(climb(obs))
    frame = env.render()
    assert frame.shape == (48, 64, 3) and frame.dtype == np.uint8
    assert np.array_equal(frame, flockbox.render(env.simulation, size=SIZE))
    assert flock_env().render() is None
    assert env.metadata["render_modes"] == ["rgb_array"] and env.metadata["render_fps"] == 100.0


def test_close_is_idempotent_and_reset_starts_again():
    env = flock_env()
    env.reset(seed=1)
    env.close()
    env.close()
    assert env.simulation is None
    with pytest.raises(RuntimeError, match=r"FlockEnv.step: no episode; call reset\(\) first"):
        env.step(np.zeros((8, 2)))
    env.reset(seed=1)
    with flock_env() as e:
        e.reset()
    assert e.simulation is None


def test_bad_actions_name_the_argument_the_value_and_the_rule():
    env = flock_env(max_speed=0.8)
    env.reset(seed=1)
    assert np.array_equal(env.action_space.low[0], [-0.8, -3.0]) and np.array_equal(env.action_space.high[3], [0.8, 3.0])
    a = np.zeros((8, 2))
    cases = [
        (np.zeros((7, 2)), ValueError, r"FlockEnv.step: action: shape \(7, 2\), need \(8, 2\)"),
        (np.where(np.arange(16).reshape(8, 2) == 7, 3.5, a), ValueError,
         r"action\[3, 1\] = 3.5: outside the action space, omega in \[-3.0, 3.0\]"),
        (np.where(np.arange(16).reshape(8, 2) == 4, 0.81, a), ValueError, r"action\[2, 0\] = 0.81: outside the action "
         r"space, v in \[-0.8, 0.8\] \(clip it"),
        (np.where(np.arange(16).reshape(8, 2) == 1, np.nan, a), ValueError, r"action\[0, 1\] = nan"),
        ("fast", TypeError, r"FlockEnv.step: action: a str is not convertible to a float64 array"),
    ]
    for action, error, message in cases:
        with pytest.raises(error, match=message):
            env.step(action)
    assert env.simulation.step_index == 0  # nothing was stepped
    env.step(np.full((8, 2), [0.8, -3.0]))  # the bounds themselves are inside
    env.step(a.astype(np.float32))


def test_bad_constructor_arguments_name_the_argument_the_value_and_the_rule():
    off = flockbox.load_scenario(DEFAULT, overrides={"safety.filter": "off"})
    cases = [
        (lambda: envs.FlockEnv(DEFAULT, safety_filter="yes"), TypeError,
         r"FlockEnv: safety_filter = 'yes' \(str\): need True or False"),
        (lambda: envs.FlockEnv(off), ValueError, r"safety_filter = True but the scenario's safety.filter is 'off'"),
        (lambda: envs.FlockEnv(DEFAULT, render_mode="human"), ValueError,
         r"FlockEnv: render_mode = 'human': need None or one of \['rgb_array'\]"),
        (lambda: envs.FlockEnv(DEFAULT, render_size=(0, 10)), ValueError, r"FlockEnv: render_size = \(0, 10\)"),
        (lambda: envs.FlockEnv(DEFAULT, max_speed=-1), ValueError, r"FlockEnv: max_speed = -1: need a finite number > 0"),
        (lambda: envs.FlockEnv(DEFAULT, overrides={"agents.cuont": 3}), flockbox.ScenarioError, r"cuont"),
        (lambda: envs.FlockVectorEnv(DEFAULT, num_envs=0), ValueError, r"FlockVectorEnv: num_envs = 0: need an int >= 1"),
        (lambda: envs.FlockParallelEnv(DEFAULT, max_neighbors=-2), ValueError,
         r"FlockParallelEnv: max_neighbors = -2: need an int >= 0"),
    ]
    for make, error, message in cases:
        with pytest.raises(error, match=message):
            make()
    assert envs.FlockEnv(off, safety_filter=False).scenario.filter == "off"
    sc = flockbox.load_scenario(DEFAULT, seed=9)
    assert envs.FlockEnv(sc).scenario is sc and envs.FlockEnv(sc, steps=5).scenario.steps == 5


# --- The vector env ------------------------------------------------------------------------------------

def test_vector_members_are_flock_envs_with_seed_plus_index_and_reset_on_the_next_step():
    vec = envs.FlockVectorEnv(DEFAULT, num_envs=2, steps=6)
    assert vec.metadata["autoreset_mode"] in ("NextStep", getattr(vec.metadata["autoreset_mode"], "value", None))
    obs, info = vec.reset(seed=30)
    assert list(info["seed"]) == [30, 31] and info["_seed"].all()
    singles = [flock_env(steps=6) for _ in range(2)]
    single_obs = [e.reset(seed=30 + b)[0] for b, e in enumerate(singles)]
    assert np.array_equal(obs, np.stack(single_obs))
    for k in range(6):
        actions = np.stack([climb(o) for o in single_obs])
        obs, rewards, terminations, truncations, info = vec.step(actions)
        for b, e in enumerate(singles):
            o, r, t, tr, i = e.step(actions[b])
            single_obs[b] = o
            assert np.array_equal(obs[b], o) and rewards[b] == r and (terminations[b], truncations[b]) == (t, tr)
            assert np.array_equal(info["filter_change"][b], i["filter_change"])
    assert truncations.all() and not terminations.any()
    # Next step: both members are reset (their actions ignored), reward 0, flags False, no filter entries.
    obs, rewards, terminations, truncations, info = vec.step(np.zeros((2, 8, 2)))
    assert np.array_equal(rewards, [0.0, 0.0]) and not terminations.any() and not truncations.any()
    assert info["autoreset"].all() and "filter_change" not in info and list(info["step_index"]) == [0, 0]
    for b, e in enumerate(singles):
        o, i = e.reset()  # the next seed of member b's own sequence
        assert np.array_equal(obs[b], o) and info["seed"][b] == i["seed"]
    obs, rewards, *_, info = vec.step(np.zeros((2, 8, 2)))
    assert not info["autoreset"].any() and info["_filter_change"].all() and (rewards < 0).all()


def test_vector_reset_arguments():
    vec = envs.FlockVectorEnv(DEFAULT, num_envs=3, steps=6)
    with pytest.raises(RuntimeError, match=r"FlockVectorEnv.step: no episode; call reset\(\) first"):
        vec.step(np.zeros((3, 8, 2)))
    assert list(vec.reset()[1]["seed"]) == [5, 6, 7]  # default.json's seed 5, + member index
    assert list(vec.reset(seed=[9, 3, 4])[1]["seed"]) == [9, 3, 4]
    with pytest.raises(ValueError, match=r"2 seeds for num_envs = 3: need one per member"):
        vec.reset(seed=[1, 2])
    with pytest.raises(ValueError, match=r"seed = 18446744073709551614: seed \+ 2 .* would pass 2\*\*64 - 1"):
        vec.reset(seed=2**64 - 2)
    with pytest.raises(flockbox.ScenarioError, match=r"seed = 1.5"):
        vec.reset(seed=1.5)
    with pytest.raises(ValueError, match=r"FlockVectorEnv.step: actions: shape \(8, 2\), need \(3, 8, 2\)"):
        vec.step(np.zeros((8, 2)))
    frames = envs.FlockVectorEnv(DEFAULT, num_envs=2, steps=6, render_mode="rgb_array", render_size=SIZE)
    frames.reset()
    assert [f.shape for f in frames.render()] == [(48, 64, 3)] * 2 and vec.render() is None


# --- The parallel env ------------------------------------------------------------------------------------

def test_parallel_observations_are_local_views_of_the_last_steps_neighbours():
    env = envs.FlockParallelEnv(DEFAULT, steps=20, max_neighbors=3)
    assert env.possible_agents == [f"agent_{i}" for i in range(8)] and env.agents == []
    assert env.observation_space("agent_2").shape == (4 + 7 * 3,) and env.action_space("agent_2").shape == (2,)
    obs, infos = env.reset(seed=3)
    assert env.agents == env.possible_agents and infos["agent_0"]["leader"] and not infos["agent_1"]["leader"]
    sim = env.simulation
    for i, a in enumerate(env.agents):  # no step yet: no message, every slot empty
        assert np.array_equal(obs[a], np.concatenate([[sim.headings[i], sim.speeds[i]], sim.gradients[i], np.zeros(21)]))
    single = flock_env()
    single_obs, _ = single.reset(seed=3)
    for _ in range(3):
        command = climb(single_obs)
        obs, rewards, terminations, truncations, infos = env.step({a: command[i] for i, a in enumerate(env.agents)})
        single_obs, reward, *_ = single.step(command)
        assert rewards["agent_0"] == reward  # the leader's reward is FlockEnv's
    p, th, v, g = sim.positions, sim.headings, sim.speeds, sim.gradients
    for i, a in enumerate(env.possible_agents):
        assert rewards[a] == -np.hypot(*(p[i] - env._env.scenario.source_position))
        assert terminations[a] is False and truncations[a] is False
        js = sorted({int(j) for (k, j) in sim.edges if k == i}, key=lambda j: (np.hypot(*(p[j] - p[i])), j))[:3]
        assert infos[a]["neighbors"] == len(js) and len(js) == 3
        slots = obs[a][4:].reshape(3, 7)
        for s, j in zip(slots, js):
            dth = (th[j] - th[i] + np.pi) % (2 * np.pi) - np.pi
            assert np.allclose(s, [1.0, *(p[j] - p[i]), dth, v[j] - v[i], *(g[j] - g[i])], rtol=0, atol=1e-12)
        assert infos[a]["filter_change"] >= 0 and isinstance(infos[a]["certificate_holds"], bool)


def test_parallel_pads_missing_neighbours_and_ends_with_no_agents():
    env = envs.FlockParallelEnv(DEFAULT, steps=2, max_neighbors=12)
    env.reset(seed=1)
    obs, *_, truncations, infos = env.step({a: np.zeros(2) for a in env.agents})
    for a in env.possible_agents:
        slots = obs[a][4:].reshape(12, 7)
        k = infos[a]["neighbors"]
        assert k <= 7 and (slots[:k, 0] == 1).all() and not slots[k:].any()
    obs, _, terminations, truncations, _ = env.step({a: np.zeros(2) for a in env.agents})
    assert all(truncations.values()) and not any(terminations.values()) and env.agents == []
    with pytest.raises(RuntimeError, match=r"FlockParallelEnv.step: no live agents .* call reset\(\)"):
        env.step({})


def test_parallel_bad_arguments():
    env = envs.FlockParallelEnv(DEFAULT, steps=5)
    with pytest.raises(KeyError, match=r"agent 'robot_1' is not one of possible_agents \(agent_0 .. agent_7\)"):
        env.observation_space("robot_1")
    env.reset(seed=1)
    actions = {a: np.zeros(2) for a in env.agents}
    with pytest.raises(KeyError, match=r"missing \['agent_7'\], unknown \[\]"):
        env.step({a: v for a, v in actions.items() if a != "agent_7"})
    with pytest.raises(KeyError, match=r"missing \[\], unknown \['agent_8'\]"):
        env.step(dict(actions, agent_8=np.zeros(2)))
    with pytest.raises(TypeError, match=r"actions is a list, need a dict keyed by agent"):
        env.step(list(actions.values()))
    with pytest.raises(ValueError, match=r"actions\['agent_2'\]\[0\] = 5.0: outside the action space, v in"):
        env.step(dict(actions, agent_2=np.array([5.0, 0.0])))
    assert env.simulation.step_index == 0


# --- The stand-in Box ------------------------------------------------------------------------------------

def test_stand_in_box_follows_gymnasiums_rules():
    box = envs.StandInBox(np.array([-1.0, 0.0, -np.inf, -np.inf]), np.array([1.0, np.inf, 2.0, np.inf]))
    assert box.shape == (4,) and box.dtype == np.float64 and not box.is_bounded() and box.is_bounded("above") is False
    box.seed(3)
    first = np.stack([box.sample() for _ in range(200)])
    box.seed(3)
    assert np.array_equal(first, np.stack([box.sample() for _ in range(200)]))
    assert all(box.contains(x) for x in first) and first[:, 0].min() >= -1 and first[:, 1].min() >= 0
    assert first[:, 2].max() <= 2 and first[:, 3].min() < -1 < 1 < first[:, 3].max()
    assert box.contains([0.0, 1.0, 1.0, 7.0]) and [0.0, 1.0, 1.0, 7.0] in box
    assert not box.contains([1.5, 1.0, 1.0, 7.0]) and not box.contains(np.zeros(3))
    assert not box.contains(np.zeros(4, dtype=np.complex128)) and not box.contains("abcd")
    assert envs.StandInBox(-1.0, 1.0, shape=(2, 3)).low.shape == (2, 3)
    with pytest.raises(ValueError, match=r"Box: low\[1\] = 2.0 > high\[1\] = 1.0: need low <= high"):
        envs.StandInBox(np.array([0.0, 2.0]), np.array([1.0, 1.0]))
    with pytest.raises(ValueError, match=r"Box.seed: seed = -4: need None or an int >= 0"):
        box.seed(-4)
    with pytest.raises(ValueError, match=r"dtype = int64: the stand-in Box takes floating dtypes only"):
        envs.StandInBox(0, 1, shape=(2,), dtype=np.int64)
    if not envs.GYMNASIUM:
        assert envs.Box is envs.StandInBox


# --- The checkers fail on envs that break a rule ---------------------------------------------------------
# Each broken env changes one thing of a working one; the checker must raise EnvCheckError naming the rule.

class FourTuple(envs.FlockEnv):
    def step(self, action):
        return super().step(action)[:4]


class Float32Obs(envs.FlockEnv):
    def _observe(self):
        return super()._observe().astype(np.float32)


class HeadingOutside(envs.FlockEnv):
    def _observe(self):
        obs = super()._observe()
        obs[0, 2] = 4.0  # beyond pi
        return obs


class ObsOnlyReset(envs.FlockEnv):
    def reset(self, *, seed=None, options=None):
        return super().reset(seed=seed, options=options)[0]


class BoolReward(envs.FlockEnv):
    def step(self, action):
        obs, _, terminated, truncated, info = super().step(action)
        return obs, True, terminated, truncated, info


class NanReward(envs.FlockEnv):
    def step(self, action):
        obs, _, terminated, truncated, info = super().step(action)
        return obs, float("nan"), terminated, truncated, info


class IntFlags(envs.FlockEnv):
    def step(self, action):
        obs, reward, terminated, truncated, info = super().step(action)
        return obs, reward, int(terminated), truncated, info


class Unseeded(envs.FlockEnv):
    """Observations carry noise that reset(seed=...) does not reproduce."""
    rng = np.random.default_rng()

    def _observe(self):
        obs = super()._observe()
        obs[:, 0] += self.rng.normal(scale=1e-9, size=len(obs))
        return obs


class KeepsStepping(envs.FlockEnv):
    """Does not refuse a step after the end (the sim does at its horizon: reset it silently)."""
    def step(self, action):
        if self._ended:
            self._ended = False
            self._sim.reset()
        return super().step(action)


class NeverEnds(envs.FlockEnv):
    def step(self, action):
        if self._sim.done:
            self._sim.reset(seed=1)
        obs, reward, _, _, info = super().step(action)
        self._ended = False
        return obs, reward, False, False, info


class AcceptsAnyShape(envs.FlockEnv):
    def step(self, action):
        a = np.asarray(action)
        return super().step(a.reshape(self.action_space.shape) if a.size == self.n * 2 else np.zeros((self.n, 2)))


class RgbaFrame(envs.FlockEnv):
    def render(self):
        return np.zeros((4, 4, 4), dtype=np.uint8)


class FloatFrame(envs.FlockEnv):
    def render(self):
        return super().render().astype(np.float64)


class FrameWithoutMode(envs.FlockEnv):
    def render(self):
        return np.zeros((4, 4, 3), dtype=np.uint8)


class CloseOnce(envs.FlockEnv):
    def close(self):
        if getattr(self, "closed", False):
            raise RuntimeError("already closed")
        self.closed = True


class NoRenderModes(envs.FlockEnv):
    def __init__(self, *a, **kw):
        super().__init__(*a, **kw)
        self.metadata = {"render_fps": 100}


class BadSample(envs.StandInBox):
    def sample(self):
        return self.high + 1.0


class SampleOutside(envs.FlockEnv):
    def __init__(self, *a, **kw):
        super().__init__(*a, **kw)
        self.action_space = BadSample(self.action_space.low, self.action_space.high)


class UnseededSample(envs.StandInBox):
    def seed(self, seed=None):
        return super().seed(None)


class SampleIgnoresSeed(envs.FlockEnv):
    def __init__(self, *a, **kw):
        super().__init__(*a, **kw)
        self.action_space = UnseededSample(self.action_space.low, self.action_space.high)


class SpaceWithoutLow(envs.FlockEnv):
    def __init__(self, *a, **kw):
        super().__init__(*a, **kw)
        self.observation_space = type("NoLow", (), {"shape": (8, 6), "dtype": np.float64, "high": None,
                                                    "seed": None, "sample": None, "contains": None})()


BROKEN_ENVS = [
    (FourTuple, {}, "step-returns"),
    (Float32Obs, {}, "observation"),
    (HeadingOutside, {}, "observation"),
    (ObsOnlyReset, {}, "reset-returns"),
    (BoolReward, {}, "reward"),
    (NanReward, {}, "reward"),
    (IntFlags, {}, "terminated-truncated"),
    (Unseeded, {}, "seeding"),
    (KeepsStepping, {}, "step-after-end"),
    (NeverEnds, {}, "episode-end"),
    (AcceptsAnyShape, {}, "bad-action"),
    (RgbaFrame, {"render_mode": "rgb_array"}, "render"),
    (FloatFrame, {"render_mode": "rgb_array", "render_size": SIZE}, "render"),
    (FrameWithoutMode, {}, "render"),
    (CloseOnce, {}, "close"),
    (NoRenderModes, {}, "metadata"),
    (SampleOutside, {}, "action-sample"),
    (SampleIgnoresSeed, {}, "sample-seeding"),
    (SpaceWithoutLow, {}, "spaces"),
]


@pytest.mark.parametrize("cls, options, rule", BROKEN_ENVS, ids=[c.__name__ for c, _, _ in BROKEN_ENVS])
def test_check_env_names_the_broken_rule(cls, options, rule):
    env = cls(DEFAULT, steps=20, **options)
    with pytest.raises(envs.EnvCheckError, match=rf"^rule '{rule}' broken: ") as e:
        envs.check_env(env, max_episode_steps=40)
    assert e.value.rule == rule and envs.RULES[rule] in str(e.value)


class SameStepReset(envs.FlockVectorEnv):
    """Resets a member within the step it ended (Gymnasium's same-step mode) but claims next-step."""
    def step(self, actions):
        obs, rewards, terminations, truncations, info = super().step(actions)
        for b in np.flatnonzero(self._needs_reset):
            obs[b] = self.envs[b].reset()[0]
        self._needs_reset[:] = False
        return obs, rewards, terminations, truncations, info


class SameStepMode(envs.FlockVectorEnv):
    def __init__(self, *a, **kw):
        super().__init__(*a, **kw)
        self.metadata = dict(self.metadata, autoreset_mode="SameStep")


class ListRewards(envs.FlockVectorEnv):
    def step(self, actions):
        obs, rewards, *rest = super().step(actions)
        return (obs, list(rewards), *rest)


class OneFrame(envs.FlockVectorEnv):
    def render(self):
        return super().render()[0]


class FlatActionSpace(envs.FlockVectorEnv):
    def __init__(self, *a, **kw):
        super().__init__(*a, **kw)
        self.action_space = envs.StandInBox(-1.0, 1.0, shape=(self.num_envs * 16,))


BROKEN_VECTOR_ENVS = [
    (SameStepReset, {}, "autoreset"),
    (SameStepMode, {}, "metadata"),
    (ListRewards, {}, "reward"),
    (OneFrame, {"render_mode": "rgb_array", "render_size": SIZE}, "render"),
    (FlatActionSpace, {}, "spaces"),
]


@pytest.mark.parametrize("cls, options, rule", BROKEN_VECTOR_ENVS, ids=[c.__name__ for c, _, _ in BROKEN_VECTOR_ENVS])
def test_check_vector_env_names_the_broken_rule(cls, options, rule):
    env = cls(DEFAULT, num_envs=2, steps=20, **options)
    with pytest.raises(envs.EnvCheckError, match=rf"^rule '{rule}' broken: "):
        envs.check_vector_env(env, max_episode_steps=40)


class NewSpaceEachCall(envs.FlockParallelEnv):
    def observation_space(self, agent):
        space = super().observation_space(agent)
        return envs.StandInBox(space.low, space.high)


class AgentsStay(envs.FlockParallelEnv):
    def step(self, actions):
        live = list(self.agents)
        out = super().step(actions)
        self.agents = live
        return out


class RewardsMissAnAgent(envs.FlockParallelEnv):
    def step(self, actions):
        obs, rewards, *rest = super().step(actions)
        rewards.pop("agent_3")
        return (obs, rewards, *rest)


class DuplicateAgents(envs.FlockParallelEnv):
    def __init__(self, *a, **kw):
        super().__init__(*a, **kw)
        self.possible_agents = self.possible_agents[:-1] + self.possible_agents[:1]


class ObsListsNotArrays(envs.FlockParallelEnv):
    def _observe(self, infos):
        return {a: list(o) for a, o in super()._observe(infos).items()}


class InfoForSomeAgents(envs.FlockParallelEnv):
    def reset(self, seed=None, options=None):
        obs, infos = super().reset(seed=seed, options=options)
        return obs, {"agent_0": infos["agent_0"]}


BROKEN_PARALLEL_ENVS = [
    (NewSpaceEachCall, "spaces"),
    (AgentsStay, "agents"),
    (RewardsMissAnAgent, "step-returns"),
    (DuplicateAgents, "agents"),
    (ObsListsNotArrays, "observation"),
    (InfoForSomeAgents, "reset-returns"),
]


@pytest.mark.parametrize("cls, rule", BROKEN_PARALLEL_ENVS, ids=[c.__name__ for c, _ in BROKEN_PARALLEL_ENVS])
def test_check_parallel_env_names_the_broken_rule(cls, rule):
    env = cls(DEFAULT, steps=20, max_neighbors=2)
    with pytest.raises(envs.EnvCheckError, match=rf"^rule '{rule}' broken: "):
        envs.check_parallel_env(env, max_episode_steps=40)


def test_every_rule_is_shown_broken_by_some_env():
    shown = {r for *_, r in BROKEN_ENVS} | {r for *_, r in BROKEN_VECTOR_ENVS} | {r for _, r in BROKEN_PARALLEL_ENVS}
    assert shown == set(envs.RULES)
