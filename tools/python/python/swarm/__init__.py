"""swarm from Python: the flocking emulator of Virágh et al. (2014).

* :class:`Config`: a configuration, built and checked as ``swarm run`` builds one (a TOML
  file, a preset of ``scenarios/``, ``--set key=value``), with the CLI's messages raised
  as :class:`ConfigError`.
* :func:`run`: one experiment, in-process or as processes (lockstep, realtime, free),
  returning a :class:`Result`: the trajectory and metrics as numpy arrays, the summary
  as a dict, the run directory.
* :func:`sweep`: a grid of experiments over seeds, ``swarm sweep``'s own code, returning
  its table (:class:`SweepTable`, into pandas or polars).

The runs are the ``swarm`` command's own code, linked into ``swarm._swarm``: the files a
run leaves are those ``swarm run`` leaves for the same configuration, byte for byte.

Not for: the command line (see ``swarm --help``) or plotting (matplotlib does; see
docs/PYTHON.md).
"""

from __future__ import annotations

import os
import pathlib
import sys
from typing import Any, Callable, Iterable, Mapping, Sequence, Union

from swarm._swarm import Config, ConfigError, RunError, __version__
from swarm import _swarm

__all__ = [
    "__version__",
    "Config",
    "ConfigError",
    "RunError",
    "Result",
    "SweepTable",
    "run",
    "load",
    "sweep",
]

PathLike = Union[str, "os.PathLike[str]"]


class Result:
    """A finished run: its run directory and what its files say.

    The arrays are read from the run directory on first use (through the same Rust
    readers as the ``swarm`` tools), so they are the numbers ``trajectory.csv`` and
    ``metrics.csv`` hold, bit for bit, and a run's wall time does not include them.

    Attributes:
        run_dir: the run directory (``pathlib.Path``).
        interrupted: whether the run stopped before its end (its files cover what ran).
        t: float64 array (T,), the recorded instants (s).
        x: float64 array (T, N, 3), every agent's true position (m) at each instant,
            agents in id order.
        v: float64 array (T, N, 3), their velocities (m/s).
        metrics: dict of float64 arrays, one per column of ``metrics.csv`` (``t``,
            ``psi_scal``, ``psi_vel``, ``min_dist``, ``mean_nn_dist``, ``collisions``);
            an empty distance (fewer than two agents) is NaN.
        summary: dict, what ``summary.json`` says.
    """

    def __init__(self, run_dir: PathLike, interrupted: bool = False) -> None:
        self.run_dir = pathlib.Path(run_dir)
        self.interrupted = bool(interrupted)
        self._trajectory: Any = None
        self._metrics: Any = None
        self._summary: Any = None

    @classmethod
    def load(cls, run_dir: PathLike) -> "Result":
        """The result of the run in ``run_dir`` (any run directory, e.g. of ``swarm run``
        or of a run interrupted from Python); ``interrupted`` is read from its summary."""
        r = cls(run_dir)
        r.interrupted = r.summary.get("status") == "interrupted"
        return r

    def _traj(self) -> Any:
        if self._trajectory is None:
            self._trajectory = _swarm.read_trajectory(self.run_dir)
        return self._trajectory

    @property
    def t(self) -> Any:
        """float64 (T,): the recorded instants (s)."""
        return self._traj()[0]

    @property
    def x(self) -> Any:
        """float64 (T, N, 3): the agents' true positions (m), agents in id order."""
        return self._traj()[1]

    @property
    def v(self) -> Any:
        """float64 (T, N, 3): the agents' true velocities (m/s)."""
        return self._traj()[2]

    @property
    def metrics(self) -> dict:
        """dict of float64 arrays, one per column of ``metrics.csv``."""
        if self._metrics is None:
            self._metrics = _swarm.read_metrics(self.run_dir)
        return self._metrics

    @property
    def summary(self) -> dict:
        """dict: what ``summary.json`` says (status, means, timings...)."""
        if self._summary is None:
            self._summary = _swarm.read_summary(self.run_dir)
        return self._summary

    def __repr__(self) -> str:
        return f"swarm.Result(run_dir={str(self.run_dir)!r}, interrupted={self.interrupted})"


def load(run_dir: PathLike) -> Result:
    """The :class:`Result` of the run in ``run_dir`` (same as :meth:`Result.load`)."""
    return Result.load(run_dir)


def _in_notebook() -> bool:
    """Whether this is a Jupyter kernel (where tqdm.auto draws a widget)."""
    ip = sys.modules.get("IPython")
    if ip is None:
        return False
    try:
        shell = ip.get_ipython()  # type: ignore[attr-defined]
    except Exception:
        return False
    return shell is not None and type(shell).__name__ == "ZMQInteractiveShell"


class _Bar:
    """The progress bar of a run: tqdm's (``tqdm.auto``: a widget in a notebook) when
    tqdm is installed, else a plain line redrawn on stderr; only on a terminal or in a
    notebook."""

    def __init__(self, total: float) -> None:
        self.total = total
        self.bar: Any = None
        self.plain = False
        tty = hasattr(sys.stderr, "isatty") and sys.stderr.isatty()
        if not (tty or _in_notebook()):
            return
        try:
            from tqdm.auto import tqdm  # type: ignore[import-untyped]
        except ImportError:
            self.plain = tty
            return
        self.bar = tqdm(total=round(total, 3), unit="s sim", leave=False)

    def __call__(self, t: float, total: float) -> None:
        if self.bar is not None:
            self.bar.update(round(min(t, total), 3) - self.bar.n)
        elif self.plain:
            sys.stderr.write(f"\rt = {t:.1f} / {total:.1f} s")
            sys.stderr.flush()

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
        elif self.plain:
            sys.stderr.write("\r\x1b[K")
            sys.stderr.flush()


def run(
    config: Config | None = None,
    mode: str = "in-process",
    out: PathLike | None = None,
    agent_cmd: str | Sequence[str] | None = None,
    quiet: bool = False,
    program: PathLike | None = None,
    *,
    restart: bool = True,
    world_restart: bool = False,
    namespace: str | None = None,
    progress: Callable[[float, float], None] | None = None,
) -> Result:
    """Runs one experiment, as ``swarm run`` does, and returns its :class:`Result`.

    Args:
        config: the configuration (default: :class:`Config` ``()``, the paper's).
        mode: ``"in-process"`` (the reference engine, ``swarm run --in-process``), or a
            process run: ``"lockstep"`` (byte-identical to in-process), ``"realtime"``
            or ``"free"`` (``swarm run --mode ...``; it sets ``clock.mode``).
        out: the run directory, which must not hold a run; default a fresh
            ``runs/<timestamp>-<scenario>`` under the working directory, as ``swarm run``.
        agent_cmd: ``--agent-cmd`` values (``"CMD"`` or ``"IDS=CMD"``, one or a list):
            agents that run an external program (process runs only).
        quiet: print nothing (no progress bar, no summary, no warning).
        program: a ``swarm`` executable to re-execute in the roles of a process run;
            default this Python interpreter (``python -m swarm._role``), so no ``swarm``
            executable is needed.
        restart: restart agent processes that die (``--restart on``).
        world_restart: restart a dead world from its resume point (``--world-restart``).
        namespace: the iceoryx2 namespace (default ``SWARM_NAMESPACE``, else ``sw``).
        progress: called as ``progress(t, duration)`` about five times a second instead
            of the progress bar.

    The GIL is released while the run goes, so other Python threads keep running. Unless
    ``quiet``, a progress bar is drawn on a terminal or in a notebook (tqdm's when tqdm
    is installed, else a plain line on stderr) and the summary ``swarm run`` prints is
    printed at the end.

    Ctrl-C (``KeyboardInterrupt``) stops the run as Ctrl-C stops ``swarm run``: its
    processes end, its shared memory is removed, what it recorded so far is kept; then
    the ``KeyboardInterrupt`` is raised again, its ``run_dir`` attribute naming the run
    directory (read it with :func:`load`).

    Raises:
        RunError: the run cannot start (``bad_input`` True: what ``swarm run`` refuses
            with exit 2) or failed (``bad_input`` False).
    """
    cfg = Config() if config is None else config
    if isinstance(agent_cmd, str):
        agent_cmd = [agent_cmd]
    if not quiet:
        w = _swarm.steady_after_warning(cfg)
        if w:
            print(f"swarm: {w}", file=sys.stderr)
    bar = None
    if progress is None and not quiet:
        bar = _Bar(float(cfg.get("duration")))
        progress = bar if (bar.bar is not None or bar.plain) else None
    try:
        done = _swarm.run(
            cfg,
            mode,
            out=None if out is None else os.fspath(out),
            agent_cmd=list(agent_cmd or []),
            program=None if program is None else os.fspath(program),
            restart=restart,
            world_restart=world_restart,
            namespace=namespace,
            progress=progress,
        )
    except KeyboardInterrupt as e:
        if bar is not None:
            bar.close()
        if not quiet and getattr(e, "run_dir", None) is not None:
            print(f"swarm: interrupted; what was recorded is in {e.run_dir}", file=sys.stderr)
        raise
    finally:
        if bar is not None:
            bar.close()
    if not quiet:
        print(done["summary_text"], end="")
    return Result(done["run_dir"], done["interrupted"])


class SweepTable:
    """A table of a sweep directory: ``sweep.csv`` (one row per run) or, as
    :attr:`summary`, ``sweep-summary.csv`` (one row per grid point).

    Attributes:
        dir: the sweep directory (``pathlib.Path``).
        path: the table's file.
        columns: dict of the columns in the file's order: a float64 numpy array where every
            field is a number or empty (NaN), a list of str otherwise (``status``,
            ``error``, array-valued keys such as ``[100,0,0]``).
    """

    def __init__(self, dir: PathLike, name: str = "sweep.csv") -> None:
        self.dir = pathlib.Path(dir)
        self.path = self.dir / name
        header, cols = _swarm.read_sweep_table(self.path)
        self.columns: dict = dict(zip(header, cols))

    @property
    def summary(self) -> "SweepTable":
        """``sweep-summary.csv``: per grid point, ``runs``, ``failed`` and every metric's
        ``_mean`` and ``_std`` over the seeds."""
        return SweepTable(self.dir, "sweep-summary.csv")

    def __getitem__(self, column: str) -> Any:
        return self.columns[column]

    def __len__(self) -> int:
        return len(next(iter(self.columns.values()), []))

    def to_pandas(self) -> Any:
        """The table as a ``pandas.DataFrame`` (pandas must be installed)."""
        import pandas  # type: ignore[import-untyped]

        return pandas.DataFrame(self.columns)

    def to_polars(self) -> Any:
        """The table as a ``polars.DataFrame`` (polars must be installed)."""
        import polars  # type: ignore[import-untyped]

        return polars.DataFrame(self.columns)

    def __repr__(self) -> str:
        return f"swarm.SweepTable({str(self.path)!r}, {len(self)} rows, {len(self.columns)} columns)"


def sweep(
    config: Config | None = None,
    grid: Mapping[Union[str, Sequence[str]], Iterable[Any]] | None = None,
    seeds: int = 1,
    out: PathLike | None = None,
    jobs: int | None = None,
    quiet: bool = False,
) -> SweepTable:
    """Runs a sweep, as ``swarm sweep`` does, and returns its runs table.

    Args:
        config: the base configuration (default the paper's).
        grid: ``{key: [values]}``, one axis per key in the dict's order (the first varies
            slowest: ``--vary key=v1,v2``); a tuple of keys is a linked axis whose values
            are tuples (``--vary k1,k2=a1:a2,b1:b2``). Empty: the base configuration only.
        seeds: runs per grid point; run ``s`` uses seed ``config seed + s``.
        out: the sweep directory (default a fresh ``runs/<timestamp>-sweep``); a sweep
            into the same directory again resumes it (completed runs are not run again).
        jobs: runs at a time (default the number of cores).
        quiet: print nothing (``swarm sweep -q``); otherwise ``swarm sweep``'s progress bar
            (on a terminal) and its closing line.

    The runs are in-process. The sweep directory is ``swarm sweep``'s (``sweep.toml``,
    one run directory per run, ``sweep.csv``, ``sweep-summary.csv``): ``swarm sweep``,
    ``swarm plot`` and ``swarm export`` read it as theirs. Runs that fail are rows with
    status ``failed`` and their error (a ``RuntimeWarning`` says how many). Ctrl-C stops
    the sweep as it stops ``swarm sweep`` (the finished runs are tabulated) and raises
    ``KeyboardInterrupt``.

    Raises:
        ConfigError: a value of the grid is wrong for its key.
        RunError: the sweep cannot run (e.g. ``out`` holds another sweep).
    """
    cfg = Config() if config is None else config
    axes = []
    for key, values in (grid or {}).items():
        if isinstance(key, str):
            axes.append(([key], [[v] for v in values]))
        else:
            keys = list(key)
            axes.append((keys, [list(v) for v in values]))
    done = _swarm.sweep(
        cfg,
        axes,
        seeds,
        out=None if out is None else os.fspath(out),
        jobs=jobs,
        quiet=quiet,
    )
    if done["failed"] is not None:
        import warnings

        warnings.warn(done["failed"], RuntimeWarning, stacklevel=2)
    return SweepTable(done["dir"])
