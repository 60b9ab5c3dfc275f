"""Type stubs of the extension module ``swarm._swarm``."""

from typing import Any, Callable

import numpy as np
import numpy.typing as npt

__version__: str

def role_main(argv: list[str]) -> int: ...

class Own:
    """What an agent measured of itself at a tick (reused at the next tick: copy what you keep)."""

    @property
    def id(self) -> int:
        """This agent's id."""
    @property
    def t(self) -> float:
        """The tick's simulated time on the agent's clock (s)."""
    @property
    def pos(self) -> npt.NDArray[np.float64]:
        """The measured position (m), shape (3,)."""
    @property
    def vel(self) -> npt.NDArray[np.float64]:
        """The measured velocity (m/s), shape (3,)."""
    @property
    def target(self) -> npt.NDArray[np.float64]:
        """The target's position as sensed (m), shape (3,)."""

class Neighbours:
    """The neighbour table at a tick, in ascending id (reused at the next tick: copy what you keep)."""

    @property
    def ids(self) -> npt.NDArray[np.uint32]:
        """The neighbours' ids, ascending, shape (k,)."""
    @property
    def pos(self) -> npt.NDArray[np.float64]:
        """Their positions as last heard (m), shape (k, 3)."""
    @property
    def vel(self) -> npt.NDArray[np.float64]:
        """Their velocities as last heard (m/s), shape (k, 3)."""
    @property
    def sent_at(self) -> npt.NDArray[np.float64]:
        """When each message was sent (s), shape (k,)."""
    @property
    def arrived_at(self) -> npt.NDArray[np.float64]:
        """When each message arrived (s), shape (k,)."""
    def __len__(self) -> int: ...

def agent_main(
    prog: str,
    argv: list[str],
    factory: Callable[[str], Callable[[Own, Neighbours], Any]],
) -> int:
    """Runs our agent with the controller ``factory(config_toml)`` returns; the exit code (see swarm.agent.run)."""
