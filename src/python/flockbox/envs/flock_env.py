"""FlockEnv: the whole flock as one Gymnasium environment (one action vector for every agent).

One step of the environment is one step of a flockbox.Simulation with the action as the nominal
command of every agent (the paper's laws are replaced, leader and followers alike); the scenario's
safety filter sits between the action and the physics unless safety_filter=False. docs/python.md,
"Environments", is the reference for the spaces, the reward, termination and info.
"""
import numpy as np

import flockbox

from .spaces import GYMNASIUM, Box

if GYMNASIUM:  # pragma: no cover - depends on the machine
    import gymnasium as _gymnasium

    _EnvBase = _gymnasium.Env
else:
    class _EnvBase:
        """What gymnasium.Env adds that the flockbox environments use: unwrapped and the context manager."""

        metadata = {"render_modes": []}
        render_mode = None
        spec = None

        @property
        def unwrapped(self):
            return self

        def __enter__(self):
            return self

        def __exit__(self, *exc):
            self.close()
            return False

OBSERVATION_COLUMNS = ("x", "y", "heading", "speed", "grad_x", "grad_y")
RENDER_MODES = ["rgb_array"]


def resolve_scenario(scenario, seed, steps, overrides, safety_filter, owner):
    """A Scenario from `scenario` (a Scenario or anything load_scenario takes) and the options; with
    safety_filter=False the filter is switched off ("safety.filter": "off")."""
    if not isinstance(safety_filter, bool):
        raise TypeError(f"{owner}: safety_filter = {safety_filter!r} ({type(safety_filter).__name__}): need True or False")
    overrides = dict(overrides or {})
    if not safety_filter:
        overrides["safety.filter"] = "off"
    sc = scenario
    if not isinstance(sc, flockbox.Scenario) or seed is not None or steps is not None or overrides:
        source = sc.to_dict() if isinstance(sc, flockbox.Scenario) else sc
        sc = flockbox.load_scenario(source, seed=seed, steps=steps, overrides=overrides or None)
    if safety_filter and sc.filter == "off":
        raise ValueError(f"{owner}: safety_filter = True but the scenario's safety.filter is 'off': "
                         "choose a filter in the scenario or pass safety_filter=False")
    return sc


def check_render_mode(render_mode, owner):
    if render_mode is not None and render_mode not in RENDER_MODES:
        raise ValueError(f"{owner}: render_mode = {render_mode!r}: need None or one of {RENDER_MODES}")
    return render_mode


def check_render_size(size, owner):
    ok = isinstance(size, (tuple, list)) and len(size) == 2 and all(
        isinstance(s, (int, np.integer)) and not isinstance(s, bool) and s >= 1 for s in size)
    if not ok:
        raise ValueError(f"{owner}: render_size = {size!r}: need (width, height), two ints >= 1 (pixels)")
    return (int(size[0]), int(size[1]))


def check_options(options, owner):
    """Gymnasium's reset(options=...): None or {} (no option is defined here)."""
    if options is None:
        return
    if not isinstance(options, dict):
        raise TypeError(f"{owner}.reset: options = {options!r} ({type(options).__name__}): need a dict or None")
    for key in options:
        raise ValueError(f"{owner}.reset: options key {key!r} is not known (no option is defined; pass {{}} or None)")


def command_space(scenario, max_speed, shape, owner):
    """Box of (v m/s, omega rad/s) commands: |v| <= max_speed, omega in the filter's [omega_min, omega_max]."""
    if isinstance(max_speed, bool) or not isinstance(max_speed, (int, float, np.integer, np.floating)) \
            or not np.isfinite(max_speed) or max_speed <= 0:
        raise ValueError(f"{owner}: max_speed = {max_speed!r}: need a finite number > 0 (m/s)")
    safety = scenario.to_dict()["safety"]
    low = np.broadcast_to(np.array([-float(max_speed), safety["omega_min"]]), shape)
    high = np.broadcast_to(np.array([float(max_speed), safety["omega_max"]]), shape)
    return Box(low, high, dtype=np.float64)


def checked_action(action, space, what):
    """action as a float64 array of the space's shape, finite and inside the space; else a ValueError or
    TypeError naming `what`, the value and the rule."""
    try:
        a = np.asarray(action, dtype=np.float64)
    except (TypeError, ValueError):
        raise TypeError(f"{what}: a {type(action).__name__} is not convertible to a float64 array") from None
    if a.shape != space.shape:
        raise ValueError(f"{what}: shape {a.shape}, need {space.shape} (v m/s, omega rad/s per agent)")
    bad = ~np.isfinite(a) | (a < space.low) | (a > space.high)
    if bad.any():
        k = tuple(int(i) for i in np.argwhere(bad)[0])
        name = ("v", "omega")[k[-1]]
        raise ValueError(f"{what}[{', '.join(map(str, k))}] = {a[k]!r}: outside the action space, {name} in "
                         f"[{space.low[k]}, {space.high[k]}] (clip it, e.g. np.clip(a, space.low, space.high))")
    return a


def filter_info(sim):
    """How the safety filter changed the last step's command, per agent: the norm of (a, omega) applied
    minus (a_nom, omega_nom) requested (a_nom = k_a (v_nom - v): the acceleration the action asked for)."""
    requested = np.column_stack([sim.nominal_accel, sim.nominal_commands[:, 1]])
    change = np.linalg.norm(sim.filtered_commands - requested, axis=1)
    holds = sim.certificate_holds
    return {"filter_change": change, "filter_change_max": float(change.max()),
            "certificate_holds": holds, "certificate_held": bool(holds.all()), "filter_status": sim.filter_status}


class FlockEnv(_EnvBase):
    """The flock as one Gymnasium environment.

    observation: (n, 6) float64, one row per agent: x, y (m), heading (rad, in [-pi, pi]), speed (m/s),
    grad J x, y (signal/m, the field's at the body now). action: (n, 2) float64, each agent's nominal
    (v m/s, omega rad/s), |v| <= max_speed and omega in the scenario's [safety.omega_min, omega_max];
    an action outside the space raises ValueError (clip it first). reward: -(the leader's distance to
    the source, m) after the step. terminated: the leader has come within metrics.source_tolerance of
    the source; truncated: the scenario's steps are used up without that. After either, step() raises
    RuntimeError until reset(). info: filter_change (n,), filter_change_max, certificate_holds (n,),
    certificate_held, filter_status (n,), leader_distance, agent_agent_contacts, step_index, seed.
    """

    metadata = {"render_modes": RENDER_MODES}

    def __init__(self, scenario="default", *, seed=None, steps=None, overrides=None, safety_filter=True,
                 max_speed=1.0, render_mode=None, render_size=(400, 400)):
        self.scenario = resolve_scenario(scenario, seed, steps, overrides, safety_filter, "FlockEnv")
        self.safety_filter = safety_filter
        self.render_mode = check_render_mode(render_mode, "FlockEnv")
        self.render_size = check_render_size(render_size, "FlockEnv")
        self.metadata = {"render_modes": RENDER_MODES, "render_fps": 1.0 / self.scenario.dt}
        n = self.scenario.n
        self.n = n
        low = np.array([-np.inf, -np.inf, -np.pi, -np.inf, -np.inf, -np.inf])
        self.observation_space = Box(np.broadcast_to(low, (n, 6)), np.broadcast_to(-low, (n, 6)), dtype=np.float64)
        self.action_space = command_space(self.scenario, max_speed, (n, 2), "FlockEnv")
        self._sim = None
        self._ended = False

    @property
    def simulation(self):
        """The flockbox.Simulation of the current episode (None before the first reset() and after close())."""
        return self._sim

    def reset(self, *, seed=None, options=None):
        """Start an episode: seed None continues the environment's own sequence of seeds (the first
        episode is the scenario's seed), an int starts that episode (flockbox's seed rule). -> (obs, info)"""
        check_options(options, "FlockEnv")
        if self._sim is None:
            sc = self.scenario if seed is None else self.scenario.with_seed(seed)
            self._sim = flockbox.Simulation(sc, trails=self.render_mode is not None)
        else:
            self._sim.reset(seed=seed)
        self._ended = False
        return self._observe(), self._info()

    def step(self, action):
        """-> (obs, reward, terminated, truncated, info); RuntimeError before reset() and after the end."""
        sim = self._live("step")
        a = checked_action(action, self.action_space, "FlockEnv.step: action")
        sim.step(nominal=a)
        terminated = sim.time_to_source is not None
        truncated = not terminated and sim.done
        self._ended = terminated or truncated
        info = self._info()
        info.update(filter_info(sim))
        return self._observe(), -info["leader_distance"], terminated, truncated, info

    def render(self):
        """render_mode "rgb_array": the frame of the last step, (H, W, 3) uint8 (flockbox.render); None
        without a render_mode (Gymnasium's rule)."""
        if self.render_mode is None:
            return None
        if self._sim is None:
            raise RuntimeError("FlockEnv.render: no episode yet; call reset() first")
        return flockbox.render(self._sim, size=self.render_size)

    def close(self):
        """Drop the simulation (idempotent; reset() starts again)."""
        self._sim = None
        self._ended = False

    def _live(self, what):
        if self._sim is None:
            raise RuntimeError(f"FlockEnv.{what}: no episode; call reset() first")
        if self._ended:
            raise RuntimeError(f"FlockEnv.{what}: the episode ended (terminated or truncated) at step "
                               f"{self._sim.step_index}; call reset() to start a new one")
        return self._sim

    def _observe(self):
        s = self._sim
        return np.column_stack([s.positions, s.headings, s.speeds, s.gradients])

    def _info(self):
        s = self._sim
        leader = s.positions[self.scenario.leader]
        return {"leader_distance": float(np.hypot(*(leader - self.scenario.source_position))),
                "agent_agent_contacts": int(s.contacts()["agent_agent"]),
                "step_index": int(s.step_index), "seed": int(s.scenario.seed)}
