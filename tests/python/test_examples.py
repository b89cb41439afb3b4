"""examples/python/*.py, each run exactly as docs/python.md says: from the checkout, with
PYTHONPATH=build/python and Debian's interpreter."""
import re
import subprocess

from conftest import PYTHON, SOURCE, python_env


def run_example(name, *args):
    p = subprocess.run([PYTHON, f"examples/python/{name}", *map(str, args)], cwd=SOURCE, env=python_env(),
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    return p.stdout


def contacts(line):
    return int(re.search(r"contacts\s+(\d+)", line).group(1))


def test_fig6(tmp_path):
    lines = run_example("fig6.py", tmp_path).splitlines()
    paper, fb = [l for l in lines if l.startswith("paper")][0], [l for l in lines if l.startswith("flockbox")][0]
    assert contacts(paper) > 0  # the paper's filter fails on its own Fig. 6 (docs/safety.md)
    assert contacts(fb) == 0 and "initial edges broken 0" in fb
    assert (tmp_path / "fig6_paper.png").exists() and (tmp_path / "fig6_flockbox.png").exists()


def test_consensus_controller():
    lines = run_example("consensus_controller.py").splitlines()
    off = [l for l in lines if "filter off" in l][0]
    fb = [l for l in lines if "filter flockbox" in l][0]
    assert contacts(off) > 0
    assert contacts(fb) == 0 and "initial edges broken 0" in fb
    assert int(re.search(r"changed by the filter (\d+)", fb).group(1)) > 0


def test_batched_rollout():
    lines = [l for l in run_example("batched_rollout.py").splitlines() if l.startswith("seed")]
    assert len(lines) == 8
    assert all(contacts(l) == 0 for l in lines)


def test_environments():
    lines = run_example("environments.py").splitlines()
    env = [l for l in lines if l.startswith("FlockEnv ")][0]
    assert contacts(env) == 0 and "certificate held True" in env
    assert float(re.search(r"max filter change ([\d.]+)", env).group(1)) >= 0.0
    assert any(l.startswith("FlockVectorEnv members 2") for l in lines)
    assert any(l.startswith("FlockParallelEnv agents 6") for l in lines)


def test_filter_another_simulator():
    lines = run_example("filter_another_simulator.py").splitlines()
    steps = [l for l in lines if l.startswith("step ")]
    assert len(steps) == 4
    assert all(float(re.search(r"min mu ([\d.]+)", l).group(1)) > 0.5 for l in steps)  # d_r = 0.5 kept
    gap = float(re.search(r"final min gap to box (-?[\d.]+)", lines[-1]).group(1))
    assert 0.0 < gap < 0.5  # drove up to the box (at 1 m/s it would have passed it) and stopped before it
