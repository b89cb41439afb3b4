"""flockbox from Python: scenarios, stepping, state as NumPy arrays, your own controller under a
safety filter, batched simulations, frames and run folders (docs/python.md).

Everything runs in the compiled C++ module (_flockbox); this file only re-exports it.
"""
from ._flockbox import (  # noqa: F401
    BatchSimulation,
    RunData,
    Scenario,
    ScenarioError,
    Simulation,
    __version__,
    bench_scene,
    eval,
    load_scenario,
    read_png,
    read_run,
    render,
    run,
    save_png,
)


def _to_pandas(self):
    """(agents, edges) as pandas DataFrames, one row per trace row (needs pandas)."""
    import pandas as pd  # optional: only this method needs it

    agents = pd.DataFrame({k: v.reshape(-1) for k, v in self.agents.items()})
    return agents, pd.DataFrame(dict(self.edges))


RunData.to_pandas = _to_pandas

__all__ = [
    "BatchSimulation",
    "RunData",
    "Scenario",
    "ScenarioError",
    "Simulation",
    "bench_scene",
    "eval",
    "load_scenario",
    "read_png",
    "read_run",
    "render",
    "run",
    "save_png",
]
