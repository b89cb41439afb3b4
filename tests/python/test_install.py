"""`pip install --no-build-isolation .` (pyproject.toml + setup.py, docs/python.md "Installing the package"):
into a fresh venv, offline, then imported from outside the source tree."""
import os
import shutil
import subprocess
import sys

import pytest

from conftest import BUILD, PYTHON, SOURCE


def test_pip_install_into_a_fresh_venv_imports_outside_the_tree(tmp_path):
    if subprocess.run([PYTHON, "-c", "import setuptools, wheel, venv, pip"], capture_output=True).returncode != 0:
        pytest.skip("needs venv, pip, setuptools and wheel in the interpreter (python3-venv, python3-pip, python3-wheel)")
    venv = tmp_path / "venv"
    subprocess.run([PYTHON, "-m", "venv", "--system-site-packages", str(venv)], check=True)
    py = venv / "bin" / "python"
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    env["FLOCKBOX_BUILD_DIR"] = str(BUILD)  # reuse this build: the install only copies the module
    env["PIP_NO_INDEX"] = "1"  # offline: nothing may be fetched
    # The documented command, on a copy of the sources so that the checkout stays untouched.
    src = tmp_path / "src"
    shutil.copytree(SOURCE, src, ignore=shutil.ignore_patterns("build*", ".git", "renders", "__pycache__"))
    p = subprocess.run([str(py), "-m", "pip", "install", "--no-build-isolation", "--no-deps", "-q", str(src)],
                       env=env, capture_output=True, text=True)
    assert p.returncode == 0, p.stdout + p.stderr
    probe = ("import flockbox, numpy as np; st = {'positions': np.array([[0., 0.], [0.6, 0.]]), "
             "'headings': np.array([0., 3.14]), 'speeds': np.ones(2)}; "
             "safe, status = flockbox.filter(st, np.ones((2, 2))); print(flockbox.__file__, len(status))")
    p = subprocess.run([str(py), "-c", probe], cwd=tmp_path, env=env, capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    path, n = p.stdout.split()
    assert path.startswith(str(venv)) and n == "2"
    # Issue 33 item 6: the named scenarios are package data, loaded from outside any checkout.
    probe = ("import flockbox; sc = flockbox.load_scenario('default', steps=20); "
             "paper = flockbox.load_scenario('paper/fig6_collision_free_cbf'); "
             "print(sc.name, sc.source.startswith(flockbox.__path__[0]), paper.n, 'clutter_forest' in flockbox.scenarios()); "
             "flockbox.run(sc.source, out='run', steps=20, plots=False)")
    p = subprocess.run([str(py), "-c", probe], cwd=tmp_path, env=env, capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert p.stdout.split() == ["default", "True", "5", "True"], p.stdout
    # Issue 33 item 5: the `flockbox` command the docstrings name is installed with the package.
    p = subprocess.run([str(venv / "bin" / "flockbox"), "render", "run", "--size", "64x64", "--no-frames"],
                       cwd=tmp_path, env=env, capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert (tmp_path / "run" / "final.png").is_file()
    p = subprocess.run([str(venv / "bin" / "flockbox"), "list"], cwd=tmp_path, env=env, capture_output=True, text=True)
    assert p.returncode == 0 and str(venv) in p.stdout and "default.json" in p.stdout, p.stdout + p.stderr
