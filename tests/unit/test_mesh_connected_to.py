"""``Mesh.connected_to`` (the routes' reach for the sink, a kept search otherwise) against a fresh search.

Radios in two clusters along a line, more than ``MIN_NODES`` of them so that the routes come from the
matrix form; after every move, radio fault and repair, the answer for the sink and for other nodes must be
the breadth-first search of the current graph.
"""

from __future__ import annotations

import numpy as np
import simpy

from spherex_des.comms.analysis.chain import chain_config
from spherex_des.comms.radio.incremental_routes import MIN_NODES
from spherex_des.comms.transport import Mesh
from spherex_des.events import EventLog


def test_connected_to_is_the_search_of_the_current_graph() -> None:
    env = simpy.Environment()
    cfg = chain_config(1e6).model_copy(update={"link_model": "disk", "range_m": 20.0})
    mesh = Mesh(env, EventLog(), cfg, (), lambda n, d: 0.0, None, np.random.default_rng(0))
    rng = np.random.default_rng(5)
    n = MIN_NODES + 20
    xs = np.concatenate([rng.uniform(0, 60, n // 2), rng.uniform(90, 150, n - n // 2)])
    mesh.add_nodes([("base0", (0.0, 0.0, 0.0)), *((i, (float(x), 0.0, 0.0)) for i, x in enumerate(xs))])
    mesh.send(0, "base0", 1000)
    checked = 0
    for step in range(40):
        i = int(rng.integers(0, n))
        if step % 7 == 3:
            mesh.set_radio(i, False, True)
        elif step % 7 == 5:
            mesh.set_radio(i, True, True)
        else:
            mesh.move_node(i, (float(rng.uniform(0, 150)), 0.0, 0.0))
        for node in ("base0", i, int(rng.integers(0, n))):
            assert mesh.connected_to(node) == mesh.connected_to_reference(node)
            checked += 1
    sink_side = mesh.connected_to("base0")
    assert 1 < len(sink_side) < n + 1   # both clusters took part: a reach that is not the whole team
    assert mesh._router.full_runs > 0 and checked == 120
