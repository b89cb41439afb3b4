"""The `flockbox` command from the installed package (`flockbox render DIR`, `python -m flockbox run ...`).

It is the CLI's own C++ entry point (run_cli, linked into _flockbox), called in this process, so the
package needs no separate binary; arguments and exit codes are the CLI's (docs/python.md).
"""
import os
import sys

from ._flockbox import _cli


def main(argv=None):
    """Runs `flockbox ARGS...` (default: sys.argv[1:]) and returns its exit code."""
    args = [str(a) for a in (sys.argv[1:] if argv is None else argv)]
    # `list` reads <assets>/scenarios: outside a checkout, the package's own copy (its scenarios/ folder),
    # not the source tree the module was built from, which an installed package may not have.
    if args[:1] == ["list"] and not any(a.startswith("--assets") for a in args) and not os.path.isdir("assets"):
        args += ["--assets", os.path.dirname(os.path.abspath(__file__))]
    return _cli(["flockbox", *args])


if __name__ == "__main__":
    sys.exit(main())
