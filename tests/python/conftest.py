"""Shared fixtures: where the source tree, the build and the CLI are (set by ctest, see CMakeLists.txt)."""
import json
import os
import pathlib
import subprocess

import pytest

SOURCE = pathlib.Path(os.environ.get("FLOCKBOX_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
BUILD = pathlib.Path(os.environ.get("FLOCKBOX_BINARY_DIR", SOURCE / "build"))
PYTHON = os.environ.get("FLOCKBOX_PYTHON", "/usr/bin/python3")
DEFAULT = SOURCE / "assets" / "scenarios" / "default.json"

# summary.json keys that measure time, not behaviour.
TIMING_KEYS = [("wall_seconds",), ("steps_per_second",), ("safety", "qp_time_us", "p50"),
               ("safety", "qp_time_us", "p90"), ("safety", "qp_time_us", "p99")]


def without_timing(summary):
    s = json.loads(json.dumps(summary))
    for path in TIMING_KEYS:
        d = s
        for k in path[:-1]:
            d = d[k]
        d.pop(path[-1], None)
    return s


def cli(*args, check=True):
    """Runs build/flockbox; returns the CompletedProcess (text)."""
    p = subprocess.run([str(BUILD / "flockbox"), *map(str, args)], capture_output=True, text=True)
    if check and p.returncode != 0:
        raise AssertionError(f"flockbox {' '.join(map(str, args))} failed ({p.returncode}): {p.stderr}")
    return p


def python_env():
    """The documented way to import the module: PYTHONPATH=build/python (relative to the checkout)."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.path.relpath(BUILD / "python", SOURCE)
    return env


@pytest.fixture
def default_path():
    return DEFAULT
