"""Type stubs of the extension module ``swarm._swarm``."""

import os
from typing import Any, Callable, Sequence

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
class ConfigError(ValueError):
    """A configuration is wrong; ``key`` is the key named (None when none is)."""

    key: str | None

class RunError(RuntimeError):
    """A run or sweep could not start (``bad_input`` True) or failed."""

    bad_input: bool

class Config:
    """A configuration of swarm, built and checked as ``swarm run`` does."""

    def __init__(self) -> None: ...
    @staticmethod
    def load(path: str | os.PathLike[str]) -> Config: ...
    @staticmethod
    def from_toml(text: str) -> Config: ...
    @staticmethod
    def preset(name: str) -> Config: ...
    @staticmethod
    def presets() -> list[str]: ...
    def set(self, key: str, value: bool | int | float | str | Sequence[Any]) -> None: ...
    def update(self, values: dict[str, Any]) -> None: ...
    def get(self, key: str) -> Any: ...
    def __getitem__(self, key: str) -> Any: ...
    def __setitem__(self, key: str, value: Any) -> None: ...
    def to_toml(self) -> str: ...
    @property
    def overrides(self) -> list[str]: ...
    def copy(self) -> Config: ...
    def __copy__(self) -> Config: ...
    def __deepcopy__(self, memo: Any) -> Config: ...

def run(
    config: Config,
    mode: str,
    out: str | None = None,
    agent_cmd: list[str] = ...,
    program: str | None = None,
    restart: bool = True,
    world_restart: bool = False,
    namespace: str | None = None,
    progress: Callable[[float, float], None] | None = None,
) -> dict[str, Any]: ...
def steady_after_warning(config: Config) -> str | None: ...
def read_trajectory(
    dir: str | os.PathLike[str],
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
def read_metrics(dir: str | os.PathLike[str]) -> dict[str, npt.NDArray[np.float64]]: ...
def read_summary(dir: str | os.PathLike[str]) -> dict[str, Any]: ...
def sweep(
    config: Config,
    grid: list[tuple[list[str], list[list[Any]]]],
    seeds: int,
    out: str | None = None,
    jobs: int | None = None,
    quiet: bool = False,
) -> dict[str, Any]: ...
def read_sweep_table(
    path: str | os.PathLike[str],
) -> tuple[list[str], list[npt.NDArray[np.float64] | list[str]]]: ...
