"""The ``sfplanner`` console script: Ctrl-C even while the package is being imported (numpy,
numba, Pinocchio: a second or more) ends with one line and exit code 130, never a traceback.

It lives outside the package because importing ``sfplanner.cli`` runs ``sfplanner/__init__.py``
first; only a module outside it can catch an interrupt there.
"""
from __future__ import annotations

import sys
from typing import Sequence

EXIT_INTERRUPTED = 130  # the same as sfplanner.cli.EXIT_INTERRUPTED (128 + SIGINT)


def main(argv: Sequence[str] | None = None) -> int:
    try:
        from sfplanner.cli import main as cli_main

        return cli_main(argv)  # (it answers an interrupt itself; this catches the instants around it)
    except KeyboardInterrupt:
        print("sfplanner: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED


if __name__ == "__main__":
    sys.exit(main())
