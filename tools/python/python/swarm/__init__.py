"""swarm from Python: the flocking emulator of Virágh et al. (2014).

Not for: the command line (see ``swarm --help``).
"""

from swarm._swarm import __version__

__all__ = ["__version__"]
