"""Builds the flockbox Python package with CMake (pyproject.toml; docs/python.md, "Installing the package").

The compiled module _flockbox and the package files are what CMake puts in <build dir>/python/flockbox
(src/python/CMakeLists.txt); this file configures a build directory if needed, builds only the
`_flockbox` target and copies that directory (with scenarios/, the named scenarios of assets/scenarios)
into the wheel.

Environment:
  FLOCKBOX_BUILD_DIR  CMake build directory to use (default: build/pip in the source tree). An existing
                      configured directory (e.g. the README's ./build) is reused as it is, provided it was
                      configured for an interpreter with the same extension suffix as the installing one.
  FLOCKBOX_BUILD_JOBS parallel build jobs (default 2).
"""
import os
import pathlib
import re
import shutil
import subprocess
import sys
import sysconfig

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = pathlib.Path(__file__).resolve().parent


def version():
    m = re.search(r"project\(flockbox VERSION ([0-9.]+)", (ROOT / "CMakeLists.txt").read_text())
    if not m:
        raise RuntimeError("setup.py: no 'project(flockbox VERSION x.y.z' line in CMakeLists.txt")
    return m.group(1)


def cached(build_dir, key):
    cache = build_dir / "CMakeCache.txt"
    if not cache.exists():
        return None
    for line in cache.read_text().splitlines():
        if line.startswith(key + ":"):
            return line.split("=", 1)[1]
    return None


def interpreter():
    """The base interpreter (a venv's python is a link to it; CMake should see the real one)."""
    return getattr(sys, "_base_executable", None) or sys.executable


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        build_dir = pathlib.Path(os.environ.get("FLOCKBOX_BUILD_DIR", ROOT / "build" / "pip"))
        if not build_dir.is_absolute():
            build_dir = ROOT / build_dir
        jobs = os.environ.get("FLOCKBOX_BUILD_JOBS", "2")
        if cached(build_dir, "CMAKE_HOME_DIRECTORY") is None:
            build_dir.mkdir(parents=True, exist_ok=True)
            subprocess.check_call(["cmake", "-S", str(ROOT), "-B", str(build_dir), "-DCMAKE_BUILD_TYPE=Release",
                                   "-DBUILD_TESTING=OFF", "-DFLOCKBOX_PYTHON=ON",
                                   f"-DPython_EXECUTABLE={interpreter()}"])
        else:
            py = cached(build_dir, "Python_EXECUTABLE")
            if py is None or cached(build_dir, "FLOCKBOX_PYTHON") in ("OFF", "0", "FALSE"):
                raise RuntimeError(f"setup.py: {build_dir} is configured without the Python module "
                                   "(need FLOCKBOX_PYTHON=ON); set FLOCKBOX_BUILD_DIR to another directory")
            theirs = subprocess.run([py, "-c", "import sysconfig; print(sysconfig.get_config_var('EXT_SUFFIX'))"],
                                    capture_output=True, text=True).stdout.strip()
            ours = sysconfig.get_config_var("EXT_SUFFIX")
            if theirs != ours:
                raise RuntimeError(f"setup.py: {build_dir} builds the module for {py} (extension suffix "
                                   f"{theirs!r}), but this interpreter needs {ours!r}; set FLOCKBOX_BUILD_DIR "
                                   "to another directory")
        subprocess.check_call(["cmake", "--build", str(build_dir), "-j", jobs, "--target", "_flockbox"])
        package = build_dir / "python" / "flockbox"
        built = list(package.glob("_flockbox*" + sysconfig.get_config_var("EXT_SUFFIX")))
        if len(built) != 1:
            raise RuntimeError(f"setup.py: expected one _flockbox module in {package}, found {built}")
        out = pathlib.Path(self.get_ext_fullpath(ext.name)).parent
        out.mkdir(parents=True, exist_ok=True)
        for f in package.iterdir():  # the module, the package files and scenarios/ (package data)
            if f.is_file():
                shutil.copy2(f, out / f.name)
            elif f.is_dir() and f.name != "__pycache__":
                shutil.copytree(f, out / f.name, dirs_exist_ok=True)


# setuptools' own scratch (build/lib.*, *.egg-info) under build/setuptools, outside the tracked tree.
SCRATCH = ROOT / "build" / "setuptools"
SCRATCH.mkdir(parents=True, exist_ok=True)

setup(
    version=version(),
    options={"build": {"build_base": str(SCRATCH)}, "egg_info": {"egg_base": str(SCRATCH)}},
    packages=[],
    ext_modules=[Extension("flockbox._flockbox", sources=[])],
    cmdclass={"build_ext": CMakeBuild},
    zip_safe=False,
)
