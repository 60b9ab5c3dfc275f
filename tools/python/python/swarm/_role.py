"""The process roles of a run started from Python: ``python -m swarm._role world ...``.

A process run launched by :func:`swarm.run` re-executes the Python interpreter with this
module as its program, so the world and agent processes are the Rust code linked into
``swarm._swarm`` and no ``swarm`` executable is needed. Not for: users (internal).
"""

import os
import sys

from swarm import _swarm


def _main() -> None:
    code = _swarm.role_main(sys.argv[1:])
    sys.stdout.flush()
    sys.stderr.flush()
    # The role has closed its ports; skip the interpreter's teardown (atexit, module
    # finalisers) so the process ends as the `swarm` executable's roles do.
    os._exit(code)


if __name__ == "__main__":
    _main()
