"""Agents in Python: write the controller, the helper does the rest.

An agent program for ``swarm run --agent-cmd 'python my_agent.py'`` is a controller and one
call::

    import swarm.agent

    class Still:
        def __init__(self, config):           # the run's resolved configuration, a dict
            self.v = config["flocking"]["v_flock"]

        def desired_velocity(self, own, neighbours):
            return (0.0, 0.0, 0.0)             # three finite floats (m/s)

    swarm.agent.run(Still)

:func:`run` runs *our* agent process (the Rust one of ``swarm agent``) with your
controller in it: the hello, the sensor clock (phase, drift, jitter), the neighbour table,
the v_max cap, the broadcast of the robot's fix, the three clock modes (lockstep,
realtime, free), the restart on failsafe, shutdown and SIGINT/SIGTERM are its, so a
controller that computes what ours does gives the same run, bit for bit, in lockstep. At
each sensor tick it calls ``desired_velocity(own, neighbours)`` with the GIL held (and
only then):

* ``own`` (:class:`swarm._swarm.Own`): ``id``, ``t`` (the tick's time, s), ``pos``,
  ``vel``, ``target`` (numpy float64 arrays of shape (3,), as measured);
* ``neighbours`` (:class:`swarm._swarm.Neighbours`): the neighbours heard, in ascending
  id: ``ids`` (uint32, (k,)), ``pos`` and ``vel`` (float64, (k, 3)), ``sent_at`` and
  ``arrived_at`` (float64, (k,)); ``len(neighbours)`` is k.

Both objects and their arrays are reused at the next tick: copy what you keep. The answer
is the desired velocity (vx, vy, vz): a tuple, a list or a numpy array of three finite
numbers, capped at ``robot.v_max`` by the agent. An exception in the controller (or in its
factory), or another answer, ends the agent: the traceback (or what was wrong) on stderr,
its ports closed, exit code 1; the run treats it as any agent that dies.

The command line is the agent's: the four arguments ``--run-dir DIR --run-id ID --id K
--world-pid PID`` that ``--agent-cmd`` appends, or the remote form ``--connect ENDPOINT
--run RUN --id K --token-file F [--zenoh-config FILE]`` (docs/AGENT_PROTOCOL.md §10).

Not for: writing the protocol yourself (see ``examples/python/raw/flocking_agent.py`` and
docs/AGENT_PROTOCOL.md), or running a whole run from Python (see :func:`swarm.run`).
"""

from __future__ import annotations

import os
import sys
import tomllib
from typing import Any, Callable, NoReturn, Protocol, Sequence

from swarm import _swarm
from swarm._swarm import Neighbours, Own

__all__ = ["Controller", "Neighbours", "Own", "config", "run"]

_config: dict[str, Any] | None = None


class Controller(Protocol):
    """What :func:`run`'s factory returns: an object with ``desired_velocity`` (or a
    callable taking the same two arguments)."""

    def desired_velocity(self, own: Own, neighbours: Neighbours) -> Sequence[float]: ...


def config() -> dict[str, Any]:
    """The run's resolved configuration (the run directory's ``config.toml``, or the one
    the world sent a remote agent) as a dict, once :func:`run` has read it (in the
    controller's factory and after)."""
    if _config is None:
        raise RuntimeError("swarm.agent.config() is known once swarm.agent.run() has started")
    return _config


def run(
    make_controller: Callable[[dict[str, Any]], Any],
    argv: Sequence[str] | None = None,
) -> NoReturn:
    """Runs this process as agent K of a run and exits with the agent's exit code.

    ``make_controller(config)`` is called once with the run's configuration (a dict) and
    returns the controller: an object with a ``desired_velocity(own, neighbours)`` method,
    or a callable ``f(own, neighbours)``; a class taking the config is the usual factory.
    ``argv`` defaults to ``sys.argv[1:]``. The exit code is the agent's: 0 when the run
    ends or on SIGINT/SIGTERM, 1 when the controller fails, 2 for a bad command line, 3
    when the world is gone.
    """
    args = list(sys.argv[1:] if argv is None else argv)
    prog = os.path.basename(sys.argv[0]) if sys.argv and sys.argv[0] else "agent"

    def factory(text: str) -> Callable[[Own, Neighbours], Any]:
        global _config
        _config = tomllib.loads(text)
        controller = make_controller(_config)
        call = getattr(controller, "desired_velocity", None)
        if call is None:
            call = controller
        if not callable(call):
            raise TypeError(
                f"the controller factory returned {controller!r}: it has no "
                "desired_velocity(own, neighbours) and is not callable"
            )
        return call

    code = _swarm.agent_main(prog, args, factory)
    sys.stdout.flush()
    sys.stderr.flush()
    sys.exit(code)
