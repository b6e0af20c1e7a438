"""A plan made at the instant of the one before it takes over the trains whose inputs did not change.

``BurstEngine.reuse_same_trains`` against planning every train (``False``): the same event log byte for byte,
lossless and with every attempt failing at 5 % (the retries are drawn either way, so the run's stream moves the
same; a train is taken over only where they come out the same), and many trains taken over.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from spherex_des import load_scenario
from spherex_des.comms.transport.engines import burst
from spherex_des.comms.transport.engines.burst import BurstEngine
from spherex_des.simulation import Simulation

#: a brigade of 30 sending one band's worth of scans: many trains in flight at once, relays emptying and filling
OVERRIDES = ["comms.fidelity=burst", "robots.count=30", "cave.length_m=400", "mission.max_iterations=2",
             "faults=[]", "relays.enabled=false"]


def run(monkeypatch: pytest.MonkeyPatch, reuse: bool, extra: tuple[str, ...] = ()) -> tuple[str, int, int]:
    """The event log's hash, and the trains taken over and planned in all."""
    monkeypatch.setattr(BurstEngine, "reuse_same_trains", reuse)
    engines: list[BurstEngine] = []
    init = BurstEngine.__init__

    def kept(self: BurstEngine, mesh: Any) -> None:
        init(self, mesh)
        engines.append(self)

    monkeypatch.setattr(BurstEngine, "__init__", kept)
    scenario = load_scenario("benchmarks/scenarios/deep_tube.yaml", [*OVERRIDES, *extra])
    sha = str(Simulation(scenario).run().metrics["event_log_sha256"])
    return sha, sum(e.trains_reused for e in engines), sum(e.trains_planned for e in engines)


def test_taking_trains_over_gives_the_same_log(monkeypatch: pytest.MonkeyPatch) -> None:
    fast, reused, planned = run(monkeypatch, True)
    assert reused > 50 and reused < planned   # trains were taken over, not all of them
    reference, none, planned_ref = run(monkeypatch, False)
    assert none == 0 and planned_ref == planned
    assert fast == reference


def test_taking_trains_over_gives_the_same_log_with_retries(monkeypatch: pytest.MonkeyPatch) -> None:
    """Every attempt fails with probability 0.05: most trains draw retries, and heads carry them across plans."""
    draws = burst.retried_packets
    retried = []

    def lossy(rng: np.random.Generator, _per: float, n: int) -> Any:
        out = draws(rng, 0.05, n)
        retried.append(out[0].size)
        return out

    monkeypatch.setattr(burst, "retried_packets", lossy)
    fast, reused, _ = run(monkeypatch, True)
    assert sum(retried) > 100
    reference, _, _ = run(monkeypatch, False)
    assert fast == reference


def test_taking_trains_over_gives_the_same_log_without_the_short_forms(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(BurstEngine, "held_short_forms", False)
    fast, reused, _ = run(monkeypatch, True)
    assert reused > 50
    assert fast == run(monkeypatch, False)[0]
