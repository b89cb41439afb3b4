"""check_env, check_vector_env, check_parallel_env: the API rules the environments promise, enforced.

Each checker drives the environment through reset, steps with seeded samples of its action space, a
replay with the same seed and actions, an episode to its end, render and close, and raises
EnvCheckError (an AssertionError) naming the first rule broken. RULES says what each rule requires.
The environment needs a horizon of at most max_episode_steps (e.g. steps=20 in the scenario).
"""
import numpy as np

RULES = {
    "spaces": "the spaces have shape, dtype, low, high, seed(), sample() and contains() (a parallel env: the "
              "same object for an agent on every call; a vector env: the batched space is the single one stacked)",
    "metadata": "metadata is a dict with a 'render_modes' list holding render_mode (if set); a vector env's "
                "'autoreset_mode' is next-step",
    "reset-returns": "reset(seed=..., options=None) returns (obs, info) with info a dict (a parallel env: dicts "
                     "keyed by its agents)",
    "observation": "every observation is a numpy array of the space's dtype and shape, inside the space",
    "action-sample": "action_space.sample() is inside action_space, and step() accepts it",
    "sample-seeding": "action_space.seed(s) makes sample() repeat the same actions",
    "step-returns": "step() returns (obs, reward, terminated, truncated, info) (a vector env: arrays over its "
                    "members; a parallel env: dicts keyed by the agents that acted)",
    "reward": "a reward is a finite real number (not a bool); a vector env's rewards a float array",
    "terminated-truncated": "terminated and truncated are bools (a vector env: bool arrays)",
    "bad-action": "an action of the wrong shape raises ValueError or TypeError",
    "seeding": "reset(seed=s) and the same actions give bit-identical observations and rewards again",
    "episode-end": "an episode ends (terminated or truncated) within max_episode_steps",
    "step-after-end": "step() after the episode ended raises RuntimeError (a parallel env: agents is [] too); "
                      "reset() starts again",
    "autoreset": "a vector env: the step after a member ended resets it (reward 0, not terminated or truncated, "
                 "an observation of the single space)",
    "agents": "a parallel env: possible_agents are distinct strs, agents a subset of them, and an agent that "
              "terminated or truncated leaves agents",
    "render": "render() with render_mode 'rgb_array' returns an (H, W, 3) uint8 array with H, W > 0 (a vector "
              "env: one per member); without a render_mode, None",
    "close": "close() can be called twice",
}


class EnvCheckError(AssertionError):
    """A broken API rule: .rule is its name in RULES; the message starts with it."""

    def __init__(self, rule, message):
        self.rule = rule
        super().__init__(f"rule '{rule}' broken: {message} (the rule: {RULES[rule]})")


def _require(ok, rule, message):
    if not ok:
        raise EnvCheckError(rule, message)


def _call(rule, what, f, *args, **kwargs):
    """f(*args, **kwargs); any exception is a broken `rule`."""
    try:
        return f(*args, **kwargs)
    except Exception as e:  # noqa: BLE001 - the checker reports whatever the environment raised
        raise EnvCheckError(rule, f"{what} raised {type(e).__name__}: {e}") from e


def _check_space(space, what):
    for attr in ("shape", "dtype", "low", "high", "seed", "sample", "contains"):
        _require(hasattr(space, attr), "spaces", f"{what} has no {attr}")
    _require(isinstance(space.shape, tuple), "spaces", f"{what}.shape is a {type(space.shape).__name__}, not a tuple")
    for bound in ("low", "high"):
        b = getattr(space, bound)
        _require(isinstance(b, np.ndarray) and b.shape == space.shape, "spaces",
                 f"{what}.{bound} is not an array of shape {space.shape}")


def _check_obs(obs, space, what):
    _require(isinstance(obs, np.ndarray), "observation", f"{what} is of type {type(obs).__name__}, not a numpy array")
    _require(obs.dtype == space.dtype, "observation", f"{what} has dtype {obs.dtype}, the space's is {space.dtype}")
    _require(obs.shape == space.shape, "observation", f"{what} has shape {obs.shape}, the space's is {space.shape}")
    _require(space.contains(obs), "observation", f"{what} is outside the observation space")


def _check_reward(r, what):
    _require(isinstance(r, (int, float, np.integer, np.floating)) and not isinstance(r, (bool, np.bool_)),
             "reward", f"{what} is of type {type(r).__name__}, not a real number")
    _require(bool(np.isfinite(r)), "reward", f"{what} = {r} is not finite")


def _check_flag(x, what):
    _require(isinstance(x, (bool, np.bool_)), "terminated-truncated", f"{what} is of type {type(x).__name__}, not a bool")


def _check_metadata(env):
    meta = getattr(env, "metadata", None)
    _require(isinstance(meta, dict) and isinstance(meta.get("render_modes"), list), "metadata",
             "metadata is not a dict with a 'render_modes' list")
    mode = getattr(env, "render_mode", None)
    _require(mode is None or mode in meta["render_modes"], "metadata", f"render_mode {mode!r} is not in render_modes")


def _check_frame(frame, what):
    _require(isinstance(frame, np.ndarray), "render", f"{what} is of type {type(frame).__name__}, not a numpy array")
    _require(frame.dtype == np.uint8, "render", f"{what} has dtype {frame.dtype}, need uint8")
    _require(frame.ndim == 3 and frame.shape[2] == 3 and frame.shape[0] > 0 and frame.shape[1] > 0, "render",
             f"{what} has shape {frame.shape}, need (H, W, 3) with H, W > 0")


def _check_render(env, frames):
    """frames(rendered) -> the list of frames to check (one for an env, one per member for a vector env)."""
    out = _call("render", "render()", env.render)
    if getattr(env, "render_mode", None) is None:
        _require(out is None, "render", f"render() without a render_mode returned {type(out).__name__}, not None")
        return
    for k, frame in enumerate(frames(out)):
        _check_frame(frame, f"render()[{k}]")


def _check_close(env):
    _call("close", "the first close()", env.close)
    _call("close", "the second close()", env.close)


def _sample_seeding(space, seed, what):
    space.seed(seed)
    first = [space.sample() for _ in range(3)]
    space.seed(seed)
    again = [space.sample() for _ in range(3)]
    _require(all(np.array_equal(a, b) for a, b in zip(first, again)), "sample-seeding",
             f"{what}.seed({seed}) did not repeat sample()")


def _bits(x):
    """A comparable record of an observation (array or dict of arrays) or reward, bit for bit."""
    if isinstance(x, dict):
        return tuple((k, _bits(v)) for k, v in sorted(x.items()))
    a = np.asarray(x)
    return (a.dtype.str, a.shape, a.tobytes())


def _check_replay(rollout, seed):
    """rollout(seed) -> a list of records; the same seed must give the same list, bit for bit."""
    first, again = rollout(seed), rollout(seed)
    for k, (a, b) in enumerate(zip(first, again)):
        _require(a == b, "seeding", f"reset(seed={seed}) then the same actions: record {k} (0: reset's observation; k: step k) "
                 "differs between two runs")
    _require(len(first) == len(again), "seeding", f"reset(seed={seed}): the two runs lasted {len(first)} and "
             f"{len(again)} steps")


def _env_step(env, action, what):
    out = _call("action-sample", what, env.step, action)
    _require(isinstance(out, tuple) and len(out) == 5, "step-returns",
             f"{what} returned {type(out).__name__} of length {len(out) if hasattr(out, '__len__') else '?'}, need 5")
    obs, reward, terminated, truncated, info = out
    _check_obs(obs, env.observation_space, f"{what}'s observation")
    _check_reward(reward, f"{what}'s reward")
    _check_flag(terminated, f"{what}'s terminated")
    _check_flag(truncated, f"{what}'s truncated")
    _require(isinstance(info, dict), "step-returns", f"{what}'s info is of type {type(info).__name__}, not a dict")
    return out


def _env_reset(env, seed, what):
    out = _call("reset-returns", what, env.reset, seed=seed, options=None)
    _require(isinstance(out, tuple) and len(out) == 2 and isinstance(out[1], dict), "reset-returns",
             f"{what} returned {type(out).__name__}, need (obs, info dict)")
    return out


def _check_bad_action(call, what):
    try:
        call()
    except (ValueError, TypeError):
        return
    except Exception as e:  # noqa: BLE001
        raise EnvCheckError("bad-action", f"{what} raised {type(e).__name__}, not ValueError or TypeError") from e
    raise EnvCheckError("bad-action", f"{what} was accepted")


def _wrong_shape(space):
    return np.zeros(space.shape + (1,))


def _check_step_after_end(call, what):
    try:
        call()
    except RuntimeError:
        return
    except Exception as e:  # noqa: BLE001
        raise EnvCheckError("step-after-end", f"{what} raised {type(e).__name__}, not RuntimeError") from e
    raise EnvCheckError("step-after-end", f"{what} did not raise")


def check_env(env, *, seed=0, steps=5, max_episode_steps=10_000):
    """Check a single-agent Gymnasium-style env (FlockEnv); raises EnvCheckError naming the rule."""
    _check_space(env.observation_space, "observation_space")
    _check_space(env.action_space, "action_space")
    _check_metadata(env)
    _sample_seeding(env.action_space, seed, "action_space")
    obs, _ = _env_reset(env, seed, f"reset(seed={seed})")
    _check_obs(obs, env.observation_space, "reset()'s observation")
    env.action_space.seed(seed)
    action = env.action_space.sample()
    _require(env.action_space.contains(action), "action-sample", "action_space.sample() is outside action_space")
    _env_step(env, action, "step(action_space.sample())")
    _check_render(env, lambda frame: [frame])
    _check_bad_action(lambda: env.step(_wrong_shape(env.action_space)), "step() with an action of the wrong shape")

    def rollout(s):
        records = [_bits(_env_reset(env, s, f"reset(seed={s})")[0])]
        env.action_space.seed(s)
        for _ in range(steps):
            obs, reward, terminated, truncated, _ = _env_step(env, env.action_space.sample(), "step()")
            records.append((_bits(obs), _bits(reward), bool(terminated), bool(truncated)))
            if terminated or truncated:
                break
        return records

    _check_replay(rollout, seed)
    _env_reset(env, seed, f"reset(seed={seed})")
    for _ in range(max_episode_steps):
        _, _, terminated, truncated, _ = _env_step(env, env.action_space.sample(), "step()")
        if terminated or truncated:
            break
    else:
        raise EnvCheckError("episode-end", f"no end in {max_episode_steps} steps")
    _check_step_after_end(lambda: env.step(env.action_space.sample()), "step() after the end")
    obs, _ = _env_reset(env, seed, "reset() after the end")
    _check_obs(obs, env.observation_space, "reset()'s observation after the end")
    _check_close(env)


def _members(frames, count):
    _require(isinstance(frames, (tuple, list)) and len(frames) == count, "render",
             f"a vector env's render() returned {type(frames).__name__}, need a tuple of num_envs = {count} frames")
    return frames


def _vector_step(env, actions, what):
    out = _call("action-sample", what, env.step, actions)
    _require(isinstance(out, tuple) and len(out) == 5, "step-returns", f"{what} did not return a 5-tuple")
    obs, rewards, terminations, truncations, info = out
    count = env.num_envs
    _check_obs(obs, env.observation_space, f"{what}'s observations")
    _require(isinstance(rewards, np.ndarray) and rewards.shape == (count,) and rewards.dtype.kind == "f", "reward",
             f"{what}'s rewards are not a float array of shape ({count},)")
    _require(bool(np.isfinite(rewards).all()), "reward", f"{what}'s rewards are not finite")
    for name, flags in (("terminations", terminations), ("truncations", truncations)):
        _require(isinstance(flags, np.ndarray) and flags.dtype == np.bool_ and flags.shape == (count,),
                 "terminated-truncated", f"{what}'s {name} are not a bool array of shape ({count},)")
    _require(isinstance(info, dict), "step-returns", f"{what}'s info is of type {type(info).__name__}, not a dict")
    return out


def check_vector_env(env, *, seed=0, steps=5, max_episode_steps=10_000):
    """Check a Gymnasium-style VectorEnv with next-step autoreset (FlockVectorEnv)."""
    count = env.num_envs
    for name in ("single_observation_space", "single_action_space", "observation_space", "action_space"):
        _check_space(getattr(env, name), name)
    for single, both in (("single_observation_space", "observation_space"), ("single_action_space", "action_space")):
        _require(getattr(env, both).shape == (count,) + getattr(env, single).shape, "spaces",
                 f"{both}.shape is not (num_envs,) + {single}.shape")
    _check_metadata(env)
    mode = env.metadata.get("autoreset_mode")
    _require(getattr(mode, "value", mode) == "NextStep", "metadata", f"autoreset_mode is {mode!r}, not next-step")
    _sample_seeding(env.action_space, seed, "action_space")
    obs, _ = _env_reset(env, seed, f"reset(seed={seed})")
    _check_obs(obs, env.observation_space, "reset()'s observations")
    env.action_space.seed(seed)
    _vector_step(env, env.action_space.sample(), "step(action_space.sample())")
    _check_render(env, lambda frames: _members(frames, count))
    _check_bad_action(lambda: env.step(_wrong_shape(env.action_space)), "step() with actions of the wrong shape")

    def rollout(s):
        env.action_space.seed(s)
        records = [_bits(_env_reset(env, s, f"reset(seed={s})")[0])]
        for _ in range(steps):
            obs, rewards, terminations, truncations, _ = _vector_step(env, env.action_space.sample(), "step()")
            records.append((_bits(obs), _bits(rewards), _bits(terminations), _bits(truncations)))
        return records

    _check_replay(rollout, seed)
    _env_reset(env, seed, f"reset(seed={seed})")
    for _ in range(max_episode_steps):
        _, _, terminations, truncations, _ = _vector_step(env, env.action_space.sample(), "step()")
        ended = terminations | truncations
        if ended.any():
            break
    else:
        raise EnvCheckError("episode-end", f"no member ended in {max_episode_steps} steps")
    obs, rewards, terminations, truncations, _ = _vector_step(env, env.action_space.sample(), "the step after an end")
    for b in np.flatnonzero(ended):
        _require(rewards[b] == 0 and not terminations[b] and not truncations[b], "autoreset",
                 f"member {b} ended, and the next step gave reward {rewards[b]}, terminated {terminations[b]}, "
                 f"truncated {truncations[b]}")
        _check_obs(obs[b], env.single_observation_space, f"member {b}'s observation after its autoreset")
    _check_close(env)


def _parallel_spaces(env):
    agents = env.possible_agents
    _require(isinstance(agents, list) and agents and all(isinstance(a, str) for a in agents)
             and len(set(agents)) == len(agents), "agents", "possible_agents is not a non-empty list of distinct strs")
    for a in agents:
        for kind in ("observation_space", "action_space"):
            space = getattr(env, kind)(a)
            _require(space is getattr(env, kind)(a), "spaces", f"{kind}({a!r}) is a new object on each call")
            _check_space(space, f"{kind}({a!r})")


def _parallel_actions(env, seed):
    """A sampler of action dicts for env.agents, seeded: each distinct space object once, in agent order."""
    spaces = {}
    for a in env.possible_agents:
        spaces.setdefault(id(env.action_space(a)), env.action_space(a))
    for k, space in enumerate(spaces.values()):
        space.seed(seed + k)
    return lambda: {a: env.action_space(a).sample() for a in env.agents}


def _parallel_reset(env, seed, what):
    obs, infos = _env_reset(env, seed, what)
    _require(isinstance(obs, dict) and set(obs) == set(env.agents) and isinstance(infos, dict)
             and set(infos) == set(env.agents), "reset-returns", f"{what}: obs and infos are not dicts keyed by agents")
    _require(set(env.agents) <= set(env.possible_agents), "agents", f"{what}: agents are not all possible_agents")
    for a, o in obs.items():
        _check_obs(o, env.observation_space(a), f"{what}'s observation of {a!r}")
    return obs


def _parallel_step(env, actions, what):
    acting = list(env.agents)
    out = _call("action-sample", what, env.step, actions)
    _require(isinstance(out, tuple) and len(out) == 5, "step-returns", f"{what} did not return a 5-tuple")
    for name, d in zip(("observations", "rewards", "terminations", "truncations", "infos"), out):
        _require(isinstance(d, dict) and set(acting) <= set(d), "step-returns",
                 f"{what}'s {name} is not a dict keyed by the agents that acted")
    obs, rewards, terminations, truncations, _ = out
    for a in acting:
        _check_obs(obs[a], env.observation_space(a), f"{what}'s observation of {a!r}")
        _check_reward(rewards[a], f"{what}'s reward of {a!r}")
        _check_flag(terminations[a], f"{what}'s termination of {a!r}")
        _check_flag(truncations[a], f"{what}'s truncation of {a!r}")
        _require(not (terminations[a] or truncations[a]) or a not in env.agents, "agents",
                 f"{a!r} ended at {what} but is still in agents")
    return out


def check_parallel_env(env, *, seed=0, steps=5, max_episode_steps=10_000):
    """Check a PettingZoo-style parallel env (FlockParallelEnv); raises EnvCheckError naming the rule."""
    _parallel_spaces(env)
    _check_metadata(env)
    _sample_seeding(env.action_space(env.possible_agents[0]), seed, f"action_space({env.possible_agents[0]!r})")
    _parallel_reset(env, seed, f"reset(seed={seed})")
    sample = _parallel_actions(env, seed)
    actions = sample()
    for a, act in actions.items():
        _require(env.action_space(a).contains(act), "action-sample", f"action_space({a!r}).sample() is outside it")
    _parallel_step(env, actions, "step(sampled actions)")
    _check_render(env, lambda frame: [frame])
    if env.agents:
        wrong = {a: _wrong_shape(env.action_space(a)) for a in env.agents}
        _check_bad_action(lambda: env.step(wrong), "step() with actions of the wrong shape")

    def rollout(s):
        records = [_bits(_parallel_reset(env, s, f"reset(seed={s})"))]
        sample = _parallel_actions(env, s)
        for _ in range(steps):
            if not env.agents:
                break
            obs, rewards, *_ = _parallel_step(env, sample(), "step()")
            records.append((_bits(obs), _bits(rewards)))
        return records

    _check_replay(rollout, seed)
    _parallel_reset(env, seed, f"reset(seed={seed})")
    sample = _parallel_actions(env, seed)
    for _ in range(max_episode_steps):
        _parallel_step(env, sample(), "step()")
        if not env.agents:
            break
    else:
        raise EnvCheckError("episode-end", f"agents still live after {max_episode_steps} steps")
    _check_step_after_end(lambda: env.step({}), "step({}) after the end")
    _parallel_reset(env, seed, "reset() after the end")
    _check_close(env)
