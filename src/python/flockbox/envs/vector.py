"""FlockVectorEnv: B FlockEnvs stepped together, Gymnasium's VectorEnv conventions, next-step autoreset.

Member b is a FlockEnv (the same scenario and options); step() steps the members one after another
in this process. Autoreset is Gymnasium 1.x's "next step" mode: the step at which member b
terminates or truncates returns its real final observation, reward and flags; the following step()
ignores b's action, resets b (the next seed of its own sequence) and returns b's first observation
with reward 0, terminated and truncated False and info["autoreset"][b] True. info is Gymnasium's
vector dict: each key holds an array over the members and "_key" a bool mask of the members that
reported it (a member that was just reset has no filter_* or certificate_* entries).
"""
import numpy as np

from .flock_env import RENDER_MODES, FlockEnv, checked_action
from .spaces import GYMNASIUM, batched

if GYMNASIUM:  # pragma: no cover - depends on the machine
    from gymnasium.vector import AutoresetMode as _AutoresetMode
    from gymnasium.vector import VectorEnv as _VectorBase

    NEXT_STEP = _AutoresetMode.NEXT_STEP
else:
    _VectorBase = object
    NEXT_STEP = "NextStep"  # the value of gymnasium.vector.AutoresetMode.NEXT_STEP

SEED_MAX = 2**64 - 1


def merge_infos(infos):
    """Gymnasium's vector info from one dict per member: key -> (B, ...) array, '_key' -> (B,) mask."""
    out = {}
    for key in dict.fromkeys(k for info in infos for k in info):
        present = np.array([key in info for info in infos])
        given = np.array([info[key] for info in infos if key in info])  # one dtype for all (uint64 seeds)
        values = np.zeros((len(infos),) + given.shape[1:], dtype=given.dtype)
        values[present] = given
        out[key], out["_" + key] = values, present
    return out


class FlockVectorEnv(_VectorBase):
    """num_envs FlockEnvs as one Gymnasium VectorEnv (next-step autoreset; see the module docstring)."""

    def __init__(self, scenario="default", num_envs=2, **options):
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise ValueError(f"FlockVectorEnv: num_envs = {num_envs!r}: need an int >= 1")
        self.num_envs = int(num_envs)
        self.envs = [FlockEnv(scenario, **options) for _ in range(self.num_envs)]
        first = self.envs[0]
        self.render_mode = first.render_mode
        self.metadata = {"render_modes": RENDER_MODES, "render_fps": first.metadata["render_fps"],
                         "autoreset_mode": NEXT_STEP}
        self.single_observation_space = first.observation_space
        self.single_action_space = first.action_space
        self.observation_space = batched(first.observation_space, self.num_envs)
        self.action_space = batched(first.action_space, self.num_envs)
        self._needs_reset = None  # (B,) bool once reset() ran: the member ended at the last step

    def reset(self, *, seed=None, options=None):
        """seed: None (first call: the scenario's seed + b for member b; later: each member's next seed),
        an int s (member b gets s + b, Gymnasium's rule) or a list of num_envs seeds. -> (obs, info)"""
        if seed is None and self._needs_reset is None:
            seed = self.envs[0].scenario.seed
        results = [env.reset(seed=s, options=options) for env, s in zip(self.envs, self._member_seeds(seed))]
        self._needs_reset = np.zeros(self.num_envs, dtype=bool)
        return np.stack([o for o, _ in results]), merge_infos([i for _, i in results])

    def _member_seeds(self, seed):
        count = self.num_envs
        if seed is None:
            return [None] * count
        if np.ndim(seed) == 1:
            if len(seed) != count:
                raise ValueError(f"FlockVectorEnv.reset: {len(seed)} seeds for num_envs = {count}: need one per member")
            return list(seed)
        if isinstance(seed, (int, np.integer)) and not isinstance(seed, (bool, np.bool_)) and seed >= 0:
            if int(seed) > SEED_MAX - (count - 1):
                raise ValueError(f"FlockVectorEnv.reset: seed = {seed}: seed + {count - 1} (the last member's seed) "
                                 "would pass 2**64 - 1, the largest seed")
            return [int(seed) + b for b in range(count)]
        return [seed] * count  # not a seed: the members refuse it by flockbox's seed rule (ScenarioError)

    def step(self, actions):
        """actions (num_envs, n, 2) -> (obs, rewards, terminations, truncations, info), arrays over members."""
        if self._needs_reset is None:
            raise RuntimeError("FlockVectorEnv.step: no episode; call reset() first")
        a = checked_action(actions, self.action_space, "FlockVectorEnv.step: actions")
        obs, infos = [], []
        rewards = np.zeros(self.num_envs)
        terminations = np.zeros(self.num_envs, dtype=bool)
        truncations = np.zeros(self.num_envs, dtype=bool)
        for b, env in enumerate(self.envs):
            if self._needs_reset[b]:
                o, info = env.reset()
                info["autoreset"] = True
            else:
                o, rewards[b], terminations[b], truncations[b], info = env.step(a[b])
                info["autoreset"] = False
            obs.append(o)
            infos.append(info)
        self._needs_reset = terminations | truncations
        return np.stack(obs), rewards, terminations, truncations, merge_infos(infos)

    def render(self):
        """render_mode "rgb_array": a tuple of num_envs (H, W, 3) uint8 frames; else None."""
        if self.render_mode is None:
            return None
        return tuple(env.render() for env in self.envs)

    def close(self):
        """Close every member (idempotent)."""
        for env in self.envs:
            env.close()
        self._needs_reset = None

    @property
    def unwrapped(self):
        return self
