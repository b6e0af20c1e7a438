"""``Mesh.add_nodes`` (a team's radios online with one rebuild) against ``add_node`` of each in turn.

A team deployed at the start has nothing in flight, so the two must leave the same mesh: positions, ranks and
queues in the same order, the same graph (neighbour order included: Dijkstra breaks ties by it) and routes,
and, once messages are sent, the same event log record for record.
"""

from __future__ import annotations

import numpy as np
import pytest
import simpy

from spherex_des.comms.transport import Mesh
from spherex_des.events import EventLog
from spherex_des.scenario.comms import Comms


def brigade(batch: bool, fidelity: str, domain: str, seed: int) -> tuple[EventLog, Mesh]:
    """20 robots scattered along 60 m, each sending 5 kB to Base 0; ``batch``: added with one ``add_nodes``."""
    env = simpy.Environment()
    log = EventLog()
    cfg = Comms.model_validate({"link_model": "disk", "range_m": 12.0, "rate_model": "shannon",
                                "packet_error_rate": 0.02, "fidelity": fidelity, "collision_domain": domain})
    mesh = Mesh(env, log, cfg, (("base0", "base1"),), lambda n, d: 0.0, rng=np.random.default_rng(seed))
    mesh.add_node("base0", (0.0, 0.0, 0.0))
    mesh.add_node("base1", (2.0, 0.0, 0.0))
    place = np.random.default_rng(seed)
    robots = [(rid, (float(place.uniform(1.0, 60.0)), float(place.uniform(-3.0, 3.0)), 0.0))
              for rid in range(1, 21)]
    if batch:
        mesh.add_nodes(robots)
    else:
        for rid, xyz in robots:
            mesh.add_node(rid, xyz)
    return log, mesh


@pytest.mark.parametrize(("fidelity", "domain"), [("packet", "one"), ("burst", "interference"),
                                                  ("message", "interference"), ("burst", "one")])
@pytest.mark.parametrize("seed", [1])
def test_add_nodes_leaves_the_mesh_add_node_in_turn_leaves(fidelity: str, domain: str, seed: int) -> None:
    (one_log, one), (all_log, batch) = (brigade(False, fidelity, domain, seed), brigade(True, fidelity, domain, seed))
    assert list(batch.positions.items()) == list(one.positions.items())
    assert list(batch.rank.items()) == list(one.rank.items())
    assert list(batch.queues) == list(one.queues)
    assert list(batch.graph.nodes) == list(one.graph.nodes)
    for node in one.graph.nodes:
        assert list(batch.graph.adj[node].items()) == list(one.graph.adj[node].items()), node
    for mesh in (one, batch):
        for rid in range(1, 21):
            mesh.send(rid, "base0", 5_000)
        mesh.env.run()
    assert batch.next_hop == one.next_hop
    assert [r.to_json() for r in all_log] == [r.to_json() for r in one_log]
    assert len(list(one_log)) > 20     # the messages went somewhere: forwarded, delivered or held


def test_add_nodes_of_nothing_changes_nothing() -> None:
    log, mesh = brigade(True, "burst", "one", 3)
    before = (dict(mesh.positions), mesh.radio.version, len(list(log)))
    mesh.add_nodes([])
    assert (dict(mesh.positions), mesh.radio.version, len(list(log))) == before
