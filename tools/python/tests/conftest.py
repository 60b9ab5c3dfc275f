"""What the tests of the package need: the ``swarm`` executable the e2e harness built
(``SWARM_BIN``; a test that needs it fails without it, never skips), the workspace, and
the tests' iceoryx2 namespace (``SWARM_NAMESPACE``, ``etoe`` by default, as the Rust
tests). Not for: the tests themselves."""

import os
import pathlib
import subprocess

import pytest

WORKSPACE = pathlib.Path(__file__).resolve().parents[3]

os.environ.setdefault("SWARM_NAMESPACE", "etoe")


@pytest.fixture(scope="session")
def swarm_bin() -> pathlib.Path:
    """The ``swarm`` executable to compare against (``$SWARM_BIN``)."""
    p = os.environ.get("SWARM_BIN")
    if not p or not os.access(p, os.X_OK):
        pytest.fail(
            "SWARM_BIN must name the swarm executable (the e2e test tools::python sets it; "
            "by hand: SWARM_BIN=target/release/swarm)"
        )
    return pathlib.Path(p)


@pytest.fixture
def cli(swarm_bin, tmp_path):
    """Runs ``swarm ARGS`` in the test's directory; fails the test on a non-zero exit."""

    def go(*args: str, check: bool = True) -> subprocess.CompletedProcess:
        r = subprocess.run(
            [str(swarm_bin), *args], cwd=tmp_path, capture_output=True, text=True, timeout=120
        )
        if check:
            assert r.returncode == 0, f"swarm {' '.join(args)}: exit {r.returncode}\n{r.stderr}"
        return r

    return go
