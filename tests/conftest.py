"""Shared fixtures: small scenarios that run in well under a second."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest
from hypothesis import settings

from spherex_des import load_scenario
from spherex_des.scenario import Scenario

REPO = Path(__file__).resolve().parent.parent

# Property and fuzz tests draw new examples on every local run (and keep the failures they find in
# .hypothesis/); on CI (CI=true) they draw the same ones every time, so that a submission's result does not
# depend on the luck of the draw.
# No example has a deadline: a test checks values, never time (speed lives in benchmarks/), and on a loaded
# machine Hypothesis's 200 ms default fails examples that are merely slow.
settings.register_profile("local", deadline=None)
settings.register_profile("ci", derandomize=True, database=None, deadline=None)
settings.load_profile("ci" if os.environ.get("CI") else "local")


@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """Keep the tests of a module that share a module-scoped fixture on one pytest-xdist worker.

    ``make test`` runs the suite on several workers with ``--dist loadgroup``: tests are handed out one by
    one, except those of one ``xdist_group``, which go to one worker together.  Without the group, each
    worker that runs a test of such a module would build the module's fixture again (a Dask cluster, a
    sweep, a mission run).  Runs before pytest-xdist reads the groups (``tryfirst``).
    """
    for item in items:
        info = getattr(item, "_fixtureinfo", None)
        if info is None or item.get_closest_marker("xdist_group") is not None:
            continue
        if any(defs[-1].scope in ("module", "package") for defs in info.name2fixturedefs.values() if defs):
            item.add_marker(pytest.mark.xdist_group(item.nodeid.split("::", 1)[0]))


#: Overrides that shrink paper_case2 to a sub-second run.
SMALL = [
    "cave.resolution_m=0.05",
    "robots.count=3",
    "mission.max_iterations=3",
]


@pytest.fixture
def small_scenario() -> Scenario:
    """paper_case2 on a coarse grid with 3 robots and 3 iterations."""
    return load_scenario("paper_case2", SMALL)


@pytest.fixture
def cli_env() -> dict[str, str]:
    """Environment for CLI subprocesses: no colour, wide terminal."""
    env = dict(os.environ)
    env["NO_COLOR"] = "1"
    env["COLUMNS"] = "160"
    env.pop("FORCE_COLOR", None)
    return env


def cli(*args: str) -> list[str]:
    """Command line that runs ``spherex-des`` with this interpreter."""
    return [sys.executable, "-m", "spherex_des", *args]


#: Puts SIGINT back to its default action, then becomes ``python -m spherex_des ARGS`` (the same process).
_SIGINT_DEFAULT = ("import os, signal, sys; signal.signal(signal.SIGINT, signal.SIG_DFL); "
                   "os.execv(sys.executable, [sys.executable, '-m', 'spherex_des', *sys.argv[1:]])")


def cli_taking_ctrl_c(*args: str) -> list[str]:
    """:func:`cli` for a test that sends the command SIGINT: it starts with SIGINT at its default action.

    A process started with SIGINT ignored (a background job of a shell without job control, ``make test &``)
    hands the ignore down to every child, and an interpreter that starts with SIGINT ignored installs no
    ``KeyboardInterrupt`` handler: the command would run on as if no Ctrl-C had come.  The command line
    resets it and then executes the command in the same process (its pid is the one the test signals).
    """
    return [sys.executable, "-c", _SIGINT_DEFAULT, *args]
