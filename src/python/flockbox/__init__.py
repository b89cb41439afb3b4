"""flockbox from Python: scenarios, stepping, state as NumPy arrays, your own controller under a
safety filter, batched simulations, frames and run folders (docs/python.md).

Everything runs in the compiled C++ module (_flockbox); this file re-exports it and adds
the named scenarios (package data), save_png's dtype rule and RunData.to_pandas.
"""
from ._flockbox import (  # noqa: F401
    BatchSimulation,
    RunData,
    SafetyFilter,
    Scenario,
    ScenarioError,
    Simulation,
    Snapshot,
    __version__,
    bench_scene,
    eval,
    read_png,
    filter,
    read_run,
    render,
    run,
    scenario_keys,
)
from ._flockbox import load_scenario as _load_scenario
from ._flockbox import save_png as _save_png_uint8

import os as _os
import pathlib as _pathlib

# Package data: assets/scenarios of the checkout, copied in by the build (and so into the wheel).
_SCENARIOS = _pathlib.Path(__file__).resolve().parent / "scenarios"


def scenarios():
    """The named scenarios shipped with the package, e.g. 'default', 'paper/fig6_collision_free_cbf'."""
    return sorted(p.relative_to(_SCENARIOS).with_suffix("").as_posix() for p in _SCENARIOS.rglob("*.json"))


def load_scenario(source, *, seed=None, steps=None, overrides=None):
    """Load and validate a scenario: a JSON file, a dict, or a named scenario (flockbox.scenarios()).

    A str that is no existing file and does not end in .json is a name: load_scenario("default") is the
    package's copy of assets/scenarios/default.json. seed, steps, overrides and errors as the compiled
    load_scenario (ScenarioError with the CLI's one line; unknown keys are errors).
    """
    if isinstance(source, (str, _os.PathLike)) and not isinstance(source, bytes):
        text = _os.fspath(source)
        if not text.endswith(".json") and not _os.path.exists(text):
            named = _SCENARIOS / (text + ".json")
            if not named.is_file():
                raise ScenarioError(f"load_scenario: '{text}' is neither a file nor a named scenario "
                                    f"(named: {', '.join(scenarios())})")
            source = str(named)
    return _load_scenario(source, seed=seed, steps=steps, overrides=overrides)



def _to_pandas(self):
    """(agents, edges) as pandas DataFrames, one row per trace row (needs pandas)."""
    import pandas as pd  # optional: only this method needs it

    agents = pd.DataFrame({k: v.reshape(-1) for k, v in self.agents.items()})
    return agents, pd.DataFrame(dict(self.edges))


RunData.to_pandas = _to_pandas


def save_png(image, path):
    """Write an (H, W, 3) RGB or (H, W, 4) RGBA image as PNG (atomically: temporary file, then rename).

    The conversion rule, by dtype: uint8 is written as is; floating point is intensity in [0, 1]:
    round(255 * x) clipped to [0, 255] (so 0.5 -> 128, 1.7 -> 255, -0.2 -> 0); any other integer or
    bool dtype is clipped to [0, 255] (300 -> 255, -4 -> 0). NaN raises ValueError.
    """
    import numpy as np

    a = np.asarray(image)
    if a.ndim != 3 or a.shape[2] not in (3, 4):
        raise ValueError(f"save_png: image has shape {a.shape}, need (H, W, 3) or (H, W, 4)")
    if a.dtype != np.uint8:
        if np.issubdtype(a.dtype, np.floating):
            if np.isnan(a).any():
                raise ValueError("save_png: image has NaN values (a float image must be intensities in [0, 1])")
            a = np.clip(np.rint(a * 255.0), 0, 255).astype(np.uint8)
        elif np.issubdtype(a.dtype, np.integer) or a.dtype == np.bool_:
            a = np.clip(a.astype(np.int64), 0, 255).astype(np.uint8)
        else:
            raise ValueError(f"save_png: image dtype {a.dtype} is neither integer nor floating point")
    _save_png_uint8(np.ascontiguousarray(a), path)

__all__ = [
    "BatchSimulation",
    "RunData",
    "SafetyFilter",
    "Scenario",
    "ScenarioError",
    "Simulation",
    "Snapshot",
    "bench_scene",
    "eval",
    "filter",
    "load_scenario",
    "read_png",
    "read_run",
    "render",
    "run",
    "save_png",
    "scenario_keys",
    "scenarios",
]
