# Type stubs for the flockbox Python module (the compiled _flockbox, re-exported). Shapes in comments:
# n agents, E directed edges, B batch members, S recorded steps, R edge rows.
from os import PathLike
from typing import Any, Callable, Mapping, Sequence

import numpy as np
import numpy.typing as npt

__version__: str

F64 = npt.NDArray[np.float64]
I32 = npt.NDArray[np.int32]

class ScenarioError(ValueError):
    """A bad scenario: the CLI's one-line message (file, key, value, rule)."""

class Scenario:
    @property
    def name(self) -> str: ...
    @property
    def n(self) -> int: ...
    @property
    def leader(self) -> int: ...
    @property
    def dt(self) -> float: ...  # s
    @property
    def steps(self) -> int: ...
    @property
    def seed(self) -> int: ...
    @property
    def filter(self) -> str: ...  # "off" | "paper" | "flockbox" | "si_barrier" | "dcbf"
    @property
    def source(self) -> str: ...
    @property
    def initial_positions(self) -> F64: ...  # (n, 2) m
    @property
    def radius(self) -> float: ...  # m
    @property
    def source_position(self) -> F64: ...  # (2,) m, argmax J
    @property
    def obstacles(self) -> list[dict[str, Any]]: ...  # {'kind': 'circle'|'box'|'polygon', ...} m
    @property
    def arena(self) -> dict[str, float] | None: ...
    def J(self, points: npt.ArrayLike) -> F64: ...  # (m, 2) -> (m,)
    def grad_J(self, points: npt.ArrayLike) -> F64: ...  # (m, 2) -> (m, 2)
    def hessian_J(self, points: npt.ArrayLike) -> F64: ...  # (m, 2) -> (m, 2, 2)
    def to_dict(self) -> dict[str, Any]: ...
    def with_seed(self, seed: int) -> Scenario: ...

def load_scenario(
    source: str | PathLike[str] | Mapping[str, Any],
    *,
    seed: int | None = None,
    steps: int | None = None,
    overrides: Mapping[str, Any] | None = None,
) -> Scenario: ...
def scenarios() -> list[str]: ...  # named scenarios shipped with the package: 'default', 'paper/fig6_collision_free_cbf', ...
def bench_scene(n: int, filter: str = "flockbox", steps: int = 1000) -> dict[str, Any]: ...
def scenario_keys() -> list[dict[str, str]]: ...  # {'key', 'type', 'default', 'unit', 'rule', 'meaning', 'applies'}

class Simulation:
    def __init__(
        self, scenario: Scenario, *, trace_dir: str | PathLike[str] | None = None, trails: bool = True, record_inputs: bool = True
    ) -> None: ...
    def step(
        self,
        k: int = 1,
        *,
        nominal: npt.ArrayLike | None = None,  # (n, 2): v m/s, omega rad/s
        controller: Callable[[Simulation], npt.ArrayLike] | None = None,  # -> (n, 2)
    ) -> tuple[F64, I32]: ...  # filtered commands (n, 2) a m/s^2, omega rad/s; status (n,)
    def reset(self, seed: int | None = None) -> None: ...
    def snapshot(self) -> Snapshot: ...
    def restore(self, snapshot: Snapshot) -> None: ...  # rebuild and replay: costs step_index steps
    def copy(self) -> Simulation: ...
    def sensed_state(self) -> dict[str, Any]: ...  # SafetyFilter's state: positions, headings, speeds, gradients, hessians, edges, leader
    @property
    def velocities(self) -> F64: ...  # (n, 2) m/s world frame
    @property
    def omegas(self) -> F64: ...  # (n,) rad/s
    @property
    def radius(self) -> float: ...  # m
    @property
    def t(self) -> float: ...  # s
    @property
    def step_index(self) -> int: ...
    @property
    def done(self) -> bool: ...
    @property
    def time_to_source(self) -> float | None: ...  # s: the leader first within metrics.source_tolerance; None: not yet
    @property
    def n(self) -> int: ...
    @property
    def scenario(self) -> Scenario: ...
    @property
    def positions(self) -> F64: ...  # (n, 2) m
    @property
    def headings(self) -> F64: ...  # (n,) rad
    @property
    def speeds(self) -> F64: ...  # (n,) m/s
    @property
    def gradients(self) -> F64: ...  # (n, 2) signal/m
    @property
    def nominal_commands(self) -> F64: ...  # (n, 2) v m/s, omega rad/s
    @property
    def nominal_accel(self) -> F64: ...  # (n,) m/s^2
    @property
    def filtered_commands(self) -> F64: ...  # (n, 2) a m/s^2, omega rad/s
    @property
    def filter_status(self) -> I32: ...  # (n,)
    @property
    def filter_active(self) -> I32: ...  # (n,)
    @property
    def edges(self) -> I32: ...  # (E, 2)
    @property
    def mu(self) -> F64: ...  # (E,) signal/m
    @property
    def h(self) -> F64: ...  # (E,)
    @property
    def mu_true(self) -> F64: ...  # (E,) signal/m, noise-free, no delay
    @property
    def message_ages(self) -> I32: ...  # (E,) steps; -1: nothing arrived yet
    @property
    def filter_slack(self) -> F64: ...  # (n,)
    @property
    def max_slack(self) -> float: ...
    @property
    def certificate_holds(self) -> npt.NDArray[np.bool_]: ...  # (n,)
    def contacts(self) -> dict[str, int | float]: ...  # agent_agent, agent_obstacle, touching_agent_pairs: int; min_surface_gap: float (m, now)
    def summary(self) -> dict[str, Any]: ...
    def finish_trace(self) -> str: ...

class Snapshot:
    @property
    def step_index(self) -> int: ...
    @property
    def scenario(self) -> Scenario: ...
    @property
    def input_runs(self) -> int: ...

class BatchSimulation:
    def __init__(self, scenario: Scenario, *, seeds: Sequence[int], threads: int | None = None) -> None: ...
    def __len__(self) -> int: ...
    @property
    def size(self) -> int: ...
    @property
    def n(self) -> int: ...
    @property
    def threads(self) -> int: ...
    @property
    def seeds(self) -> list[int]: ...
    def reset(
        self, seed: int | Sequence[int] | None = None, *, index: int | None = None, options: Mapping[str, Any] | None = None
    ) -> tuple[dict[str, F64], dict[str, np.ndarray]]: ...
    def step(
        self, actions: npt.ArrayLike | None = None, *, k: int = 1  # (B, n, 2)
    ) -> tuple[dict[str, F64], F64, npt.NDArray[np.bool_], npt.NDArray[np.bool_], dict[str, np.ndarray]]: ...
    @property
    def positions(self) -> F64: ...  # (B, n, 2) m
    @property
    def headings(self) -> F64: ...  # (B, n) rad
    @property
    def speeds(self) -> F64: ...  # (B, n) m/s
    @property
    def gradients(self) -> F64: ...  # (B, n, 2) signal/m
    @property
    def nominal_commands(self) -> F64: ...  # (B, n, 2)
    @property
    def filtered_commands(self) -> F64: ...  # (B, n, 2)
    @property
    def filter_status(self) -> I32: ...  # (B, n)
    @property
    def filter_active(self) -> I32: ...  # (B, n)
    @property
    def edges(self) -> list[I32]: ...  # B x (E_b, 2)
    @property
    def mu(self) -> list[F64]: ...  # B x (E_b,)
    @property
    def h(self) -> list[F64]: ...  # B x (E_b,)
    def summaries(self) -> list[dict[str, Any]]: ...

class SafetyFilter:
    def __init__(
        self, scenario: Scenario | None = None, *, n: int | None = None,
        obstacles: list[Mapping[str, Any]] | None = None,  # replaces the scenario's (safety.obstacles)
    ) -> None: ...
    def __call__(
        self, state: Mapping[str, Any], nominal: npt.ArrayLike  # (n, 2) v m/s, omega rad/s
    ) -> tuple[F64, I32]: ...  # safe (n, 2) a m/s^2, omega rad/s; status (n,)
    @property
    def n(self) -> int: ...
    @property
    def name(self) -> str: ...
    @property
    def calls(self) -> int: ...
    @property
    def active(self) -> I32: ...  # (n,)
    @property
    def v_next(self) -> F64: ...  # (n,) m/s
    @property
    def min_h(self) -> F64: ...  # (n,)
    @property
    def slack(self) -> F64: ...  # (n,)
    @property
    def certificate_holds(self) -> npt.NDArray[np.bool_]: ...  # (n,)
    @property
    def edges(self) -> I32: ...  # (E, 2) undirected, i < j

def filter(
    state: Mapping[str, Any], nominal: npt.ArrayLike, *, scenario: Scenario | None = None
) -> tuple[F64, I32]: ...

class RunData:
    dir: PathLike[str]
    scenario: dict[str, Any]
    summary: dict[str, Any] | None
    agents: dict[str, F64]  # column -> (S, n)
    edges: dict[str, F64]  # column -> (R,)
    n: int
    recorded_steps: int
    @property
    def t(self) -> F64: ...  # (S,) s
    @property
    def positions(self) -> F64: ...  # (S, n, 2) m
    def to_pandas(self) -> tuple[Any, Any]: ...

def read_run(dir: str | PathLike[str]) -> RunData: ...
def run(
    scenario: str | PathLike[str],
    *,
    out: str | PathLike[str],
    seed: int | None = None,
    steps: int | None = None,
    overrides: Mapping[str, Any] | None = None,
    frames: bool = False,
    every: int = 0,
    size: tuple[int, int] | None = None,
    video: bool = False,
    trace: bool = True,
    plots: bool = True,
    quiet: bool = True,
) -> dict[str, Any]: ...
def eval(
    families: str | PathLike[str],
    *,
    out: str | PathLike[str],
    filters: str | Sequence[str] | None = None,
    seeds: str | Sequence[int] | None = None,
    jobs: int = 1,
    timeout: float | None = None,
    plots: bool = True,
    quiet: bool = True,
) -> list[dict[str, float | str]]: ...
def render(
    source: Simulation | RunData | str | PathLike[str], *, size: tuple[int, int] = (800, 800), title: str = "", step: int | None = None
) -> npt.NDArray[np.uint8]: ...  # (H, W, 3)
def read_png(path: str | PathLike[str]) -> npt.NDArray[np.uint8]: ...  # (H, W, 4)
def save_png(image: npt.ArrayLike, path: str | PathLike[str]) -> None: ...  # uint8 as is; float: round(255 x) clipped; other ints clipped to [0, 255]
