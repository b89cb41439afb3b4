"""The package as installed into build/python/flockbox (src/python/CMakeLists.txt, flockbox/*.py[i])."""
import ast
import pathlib
import subprocess

import flockbox
from conftest import BUILD, PYTHON, SOURCE, python_env


def test_the_documented_import_command_works():
    # docs/python.md: PYTHONPATH=build/python /usr/bin/python3 ... from the checkout.
    p = subprocess.run([PYTHON, "-c", "import flockbox, numpy; print(flockbox.__version__, flockbox.__file__)"],
                       cwd=SOURCE, env=python_env(), capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    version, path = p.stdout.split()
    assert version == flockbox.__version__
    assert pathlib.Path(path).resolve() == (BUILD / "python" / "flockbox" / "__init__.py").resolve()


def stub_names():
    tree = ast.parse((BUILD / "python" / "flockbox" / "__init__.pyi").read_text())
    top, members = set(), {}
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            top.add(node.name)
        if isinstance(node, ast.ClassDef):
            members[node.name] = {b.name for b in node.body if isinstance(b, ast.FunctionDef)} | {
                b.target.id for b in node.body if isinstance(b, ast.AnnAssign)}
    return top, members


def test_the_stub_covers_every_public_name():
    top, members = stub_names()
    assert set(flockbox.__all__) == top
    for cls, names in members.items():
        if issubclass(getattr(flockbox, cls), BaseException):
            continue
        public = {n for n in dir(getattr(flockbox, cls)) if not n.startswith("_")}
        assert public == names - {"__init__", "__len__", "__call__"}, cls
