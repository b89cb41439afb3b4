"""FlockParallelEnv: the flock as a PettingZoo-style parallel environment, one agent per robot.

Agent "agent_i" is robot i (the scenario's leader is one of them: info[agent]["leader"]). Each agent
sees only its own local view: its heading, speed and gradient, and one slot per neighbour (up to
max_neighbors, nearest first, zero-padded) with that neighbour's state relative to its own. The
neighbours are the agents whose messages it used in the last step (Simulation.edges, i's view of j);
at reset no step has been taken, so no message has arrived and every slot is empty. Each agent's
action is its own (v m/s, omega rad/s); all of them go through the scenario's safety filter as in
FlockEnv (one Simulation step). docs/python.md, "Environments", is the reference.
"""
import numpy as np

from .flock_env import RENDER_MODES, FlockEnv, checked_action
from .spaces import Box

OWN_FEATURES = ("heading", "speed", "grad_x", "grad_y")
NEIGHBOUR_FEATURES = ("present", "dx", "dy", "dheading", "dspeed", "dgrad_x", "dgrad_y")


def wrap_angle(a):
    """a wrapped to (-pi, pi]."""
    return np.pi - np.mod(np.pi - a, 2 * np.pi)


class FlockParallelEnv:
    """One agent per robot, PettingZoo's parallel API (see the module docstring).

    observation_space(agent): Box (4 + 7 max_neighbors,) float64: heading (rad), speed (m/s), grad J
    (2, signal/m), then per neighbour slot: present (1 or 0), its position minus ours (2, m), heading
    difference (rad, wrapped to [-pi, pi]), speed difference (m/s), gradient difference (2, signal/m).
    action_space(agent): Box (2,) (v m/s, omega rad/s), the bounds of FlockEnv's rows. rewards: each
    agent's own -(distance to the source, m) after the step. Every agent terminates together (the
    leader within metrics.source_tolerance of the source) or truncates together (the scenario's steps
    used up); then agents becomes [] and step() raises RuntimeError until reset().
    """

    metadata = {"render_modes": RENDER_MODES, "name": "flockbox_flock_v0", "is_parallelizable": True}

    def __init__(self, scenario="default", *, max_neighbors=None, **options):
        self._env = FlockEnv(scenario, **options)
        n = self._env.n
        if max_neighbors is None:
            max_neighbors = n - 1
        if isinstance(max_neighbors, bool) or not isinstance(max_neighbors, (int, np.integer)) or max_neighbors < 0:
            raise ValueError(f"FlockParallelEnv: max_neighbors = {max_neighbors!r}: need an int >= 0 (or None: n - 1)")
        self.max_neighbors = int(max_neighbors)
        self.render_mode = self._env.render_mode
        self.metadata = dict(self.metadata, render_fps=self._env.metadata["render_fps"])
        self.possible_agents = [f"agent_{i}" for i in range(n)]
        self._index = {a: i for i, a in enumerate(self.possible_agents)}
        self.agents = []
        own = [np.pi, np.inf, np.inf, np.inf]
        slot = [1.0, np.inf, np.inf, np.pi, np.inf, np.inf, np.inf]
        high = np.array(own + slot * self.max_neighbors)
        low = -high
        low[len(own)::len(slot)] = 0.0  # present is 0 or 1
        observation = Box(low, high, dtype=np.float64)
        command = self._env.action_space
        action = Box(command.low[0], command.high[0], dtype=np.float64)
        # One space object per agent, the same one on every call (PettingZoo's rule).
        self._observation_spaces = {a: observation for a in self.possible_agents}
        self._action_spaces = {a: action for a in self.possible_agents}

    @property
    def num_agents(self):
        return len(self.agents)

    @property
    def max_num_agents(self):
        return len(self.possible_agents)

    @property
    def simulation(self):
        """The flockbox.Simulation of the current episode (None before reset())."""
        return self._env.simulation

    def observation_space(self, agent):
        return self._observation_spaces[self._agent(agent)]

    def action_space(self, agent):
        return self._action_spaces[self._agent(agent)]

    def reset(self, seed=None, options=None):
        """-> (observations, infos), dicts keyed by agent. seed as FlockEnv.reset."""
        self._env.reset(seed=seed, options=options)
        self.agents = list(self.possible_agents)
        infos = {a: {"leader": self._index[a] == self._env.scenario.leader, "neighbors": 0} for a in self.agents}
        return self._observe(infos), infos

    def step(self, actions):
        """actions: {agent: (2,) command} for every agent in self.agents ->
        (observations, rewards, terminations, truncations, infos), dicts keyed by agent."""
        if not self.agents:
            raise RuntimeError("FlockParallelEnv.step: no live agents (not reset yet, or the episode ended); "
                               "call reset()")
        if not isinstance(actions, dict):
            raise TypeError(f"FlockParallelEnv.step: actions is a {type(actions).__name__}, need a dict keyed by agent")
        missing = [a for a in self.agents if a not in actions]
        unknown = [a for a in actions if a not in self._index]
        if missing or unknown:
            raise KeyError(f"FlockParallelEnv.step: actions need exactly the keys of agents: missing {missing}, "
                           f"unknown {unknown}")
        command = np.stack([checked_action(actions[a], self._action_spaces[a], f"FlockParallelEnv.step: actions[{a!r}]")
                            for a in self.possible_agents])
        _, _, terminated, truncated, info = self._env.step(command)
        sim = self._env.simulation
        distance = np.hypot(*(sim.positions - self._env.scenario.source_position).T)
        infos = {a: {"leader": i == self._env.scenario.leader, "filter_change": float(info["filter_change"][i]),
                     "certificate_holds": bool(info["certificate_holds"][i])}
                 for a, i in self._index.items()}
        obs = self._observe(infos)
        rewards = {a: -float(distance[i]) for a, i in self._index.items()}
        terminations = {a: terminated for a in self.agents}
        truncations = {a: truncated for a in self.agents}
        if terminated or truncated:
            self.agents = []
        return obs, rewards, terminations, truncations, infos

    def render(self):
        """As FlockEnv.render: the whole flock's frame, (H, W, 3) uint8, or None without a render_mode."""
        return self._env.render()

    def close(self):
        """Drop the simulation (idempotent)."""
        self._env.close()
        self.agents = []

    def _agent(self, agent):
        if agent not in self._index:
            raise KeyError(f"agent {agent!r} is not one of possible_agents ({self.possible_agents[0]} .. "
                           f"{self.possible_agents[-1]})")
        return agent

    def _observe(self, infos):
        """Each agent's local view; adds 'neighbors' (the slots filled) to infos."""
        sim = self._env.simulation
        p, th, v, g = sim.positions, sim.headings, sim.speeds, sim.gradients
        edges = sim.edges if sim.step_index > 0 else np.zeros((0, 2), dtype=np.int32)
        obs = {}
        for agent, i in self._index.items():
            js = edges[edges[:, 0] == i, 1]
            js = js[np.lexsort((js, np.hypot(*(p[js] - p[i]).T)))][: self.max_neighbors]  # nearest first
            slots = np.zeros((self.max_neighbors, len(NEIGHBOUR_FEATURES)))
            slots[: len(js)] = np.column_stack([np.ones(len(js)), p[js] - p[i], wrap_angle(th[js] - th[i]),
                                                v[js] - v[i], g[js] - g[i]])
            obs[agent] = np.concatenate([[th[i], v[i]], g[i], slots.ravel()])
            infos[agent]["neighbors"] = len(js)
        return obs
