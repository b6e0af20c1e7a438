"""Spatial reuse end to end: two groups of robots 500 m apart in a long straight tube share nothing of the band."""

from __future__ import annotations

import numpy as np
import pytest
import simpy

from spherex_des.cave.grid import CaveMap, GridGeometry
from spherex_des.comms.transport import Mesh
from spherex_des.comms.transport.cable import Backbone
from spherex_des.events import EventLog
from spherex_des.scenario.comms import Comms

RATE_BPS = 100_000.0
SIZE_B = 40_000


def straight_tube() -> CaveMap:
    """A 620 m x 10 m tube at 0.5 m along x (rock above y = 11 and below y = 1)."""
    geo = GridGeometry(0.5, (0.0, 0.0), (24, 1240))
    occ = np.zeros(geo.shape, dtype=bool)
    occ[:2, :] = True
    occ[22:, :] = True
    return CaveMap(geo, occ, np.full(geo.shape, 8.0, dtype=np.float32), (1.0, 5.0))


def two_groups(collision_domain: str, fidelity: str) -> tuple[EventLog, Mesh]:
    """Robots 1, 2 send to Base 0 at x = 5 m; robots 3, 4 to a relay base 500 m deeper, cabled to Base 1.

    Each group's two links share a receiver (they conflict); the groups are 500 m apart, far beyond the
    35.6 m interference range.
    """
    env = simpy.Environment()
    log = EventLog()
    cfg = Comms.model_validate({"link_model": "disk", "range_m": 20.0, "rate_model": "fixed", "rate_bps": RATE_BPS,
                                "packet_error_rate": 0.0, "rock_model": "block", "fidelity": fidelity,
                                "routing_weight": "hops", "collision_domain": collision_domain})
    backbone = Backbone(env, log, "base0", "base1")
    mesh = Mesh(env, log, cfg, (("base1", "base0"),), lambda n, d: 0.0, cave=straight_tube(), backbone=backbone)
    mesh.add_node("base0", (5.0, 6.0, 0.0))
    mesh.add_node("base1", (5.0, 4.0, 0.0))
    mesh.add_node("base2", (505.0, 6.0, 0.0))
    backbone.add_segment("base2", "base1", 500.0, 1e12, 0.0)
    for robot, xyz in {1: (15.0, 5.0, 0.0), 2: (15.0, 7.0, 0.0), 3: (515.0, 5.0, 0.0), 4: (515.0, 7.0, 0.0)}.items():
        mesh.add_node(robot, xyz)
    for robot in (1, 2, 3, 4):
        mesh.send(robot, "base0", SIZE_B)
    env.run()
    return log, mesh


@pytest.mark.parametrize("fidelity", ["packet", "burst", "message"])
def test_two_groups_500_m_apart_deliver_in_half_the_time(fidelity: str) -> None:
    """One domain: 4 links on 64 units, 16 each; interference: each group's 2 links 32 units each."""
    bits = 8.0 * SIZE_B
    reached = {}
    for domain in ("one", "interference"):
        log, mesh = two_groups(domain, fidelity)
        hops = [e for e in log if e.kind == "msg_forwarded" and e["node"] in ("1", "2", "3", "4")]
        assert sorted(e["next"] for e in hops) == ["base0", "base0", "base2", "base2"]
        reached[domain] = max(e.t for e in hops)   # the last message at its delivery point
        assert len([e for e in log if e.kind == "msg_delivered"]) == 4
        assert mesh.accounting()["delivered_bytes"] == 4 * SIZE_B
    assert reached["one"] == pytest.approx(4 * bits / RATE_BPS, rel=1e-12)
    assert reached["interference"] == pytest.approx(2 * bits / RATE_BPS, rel=1e-12)
    assert reached["interference"] == pytest.approx(reached["one"] / 2, rel=1e-12)


def test_the_groups_conflict_within_themselves_only_and_close_together_all_conflict() -> None:
    """A link to the merged destination is received at the relay base it goes ``via``."""
    _, far = two_groups("interference", "burst")
    assert far.conflicts is not None
    got = far.conflicts([(1, "base0"), (2, "base0"), (3, "base0"), (4, "base0")])
    assert [np.flatnonzero(row).tolist() for row in got] == [[1], [0], [3], [2]]
    env = simpy.Environment()
    cfg = Comms(collision_domain="interference", range_m=20.0, rate_bps=RATE_BPS, packet_error_rate=0.0)
    near = Mesh(env, EventLog(), cfg, (), lambda n, d: 0.0, cave=straight_tube())
    for node, xyz in {"base0": (5.0, 6.0, 0.0), 1: (15.0, 5.0, 0.0), 2: (15.0, 7.0, 0.0),
                      3: (25.0, 5.0, 0.0), 4: (25.0, 7.0, 0.0)}.items():
        near.add_node(node, xyz)
    assert near.conflicts is not None
    got = near.conflicts([(1, "base0"), (2, "base0"), (3, 1), (4, 2)])
    assert [np.flatnonzero(row).tolist() for row in got] == [[1, 2, 3], [0, 2, 3], [0, 1, 3], [0, 1, 2]]
    one = Mesh(simpy.Environment(), EventLog(), Comms(), (), lambda n, d: 0.0)
    assert one.conflicts is None and one.conflicts_version == 0
