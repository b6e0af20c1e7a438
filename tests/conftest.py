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
