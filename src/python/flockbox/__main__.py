"""The `flockbox` command from the installed package (`flockbox render DIR`, `python -m flockbox run ...`).

It is the CLI's own C++ entry point (run_cli, linked into _flockbox), called in this process, so the
package needs no separate binary; arguments and exit codes are the CLI's (docs/python.md).
"""
import sys

from ._flockbox import _cli


def main(argv=None):
    """Runs `flockbox ARGS...` (default: sys.argv[1:]) and returns its exit code."""
    args = sys.argv[1:] if argv is None else list(argv)
    return _cli(["flockbox", *map(str, args)])


if __name__ == "__main__":
    sys.exit(main())
