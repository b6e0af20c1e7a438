"""The transport's ports: the views agents read instead of the mesh's attributes, and the engines' own queues."""

from __future__ import annotations

import pytest
import simpy

from spherex_des.comms.analysis.chain import chain_config
from spherex_des.comms.fidelity import FIDELITIES
from spherex_des.comms.transport import Mesh
from spherex_des.events import EventLog


def chain_mesh(fidelity: str) -> tuple[simpy.Environment, Mesh]:
    env = simpy.Environment()
    mesh = Mesh(env, EventLog(), chain_config(1e5, fidelity=fidelity), (), lambda n, d: 0.0)
    mesh.add_node("base", (0.0, 0.0, 0.0))
    mesh.add_node(1, (1.0, 0.0, 0.0))
    mesh.add_node(2, (2.0, 0.0, 0.0))
    return env, mesh


@pytest.mark.parametrize("fidelity", FIDELITIES)
def test_views_show_what_the_attributes_hold(fidelity: str) -> None:
    env, mesh = chain_mesh(fidelity)
    a = mesh.send(2, "base", 4_000)
    b = mesh.send(1, "base", 1_000)
    assert dict(mesh.in_flight_messages()) == mesh.in_flight == {a.msg_id: a, b.msg_id: b}
    with pytest.raises(TypeError):
        mesh.in_flight_messages()[99] = a  # type: ignore[index]
    assert mesh.bytes_in_flight() == 5_000
    assert mesh.bytes_in_flight(2) == 4_000 and mesh.bytes_in_flight(1) == 1_000
    assert dict(mesh.node_positions()) == mesh.positions
    assert sorted(map(str, mesh.silent_nodes())) == []
    mesh.set_radio(1, tx_ok=False, rx_ok=True)
    assert set(mesh.silent_nodes()) == mesh.silent == {1}
    assert all(1 not in link for link in mesh.links())
    mesh.set_radio(1, tx_ok=True, rx_ok=True)
    assert sorted(tuple(sorted(map(str, link))) for link in mesh.links()) == [("1", "2"), ("1", "base")]
    env.run(mesh.drained())
    assert mesh.bytes_in_flight() == 0 and not mesh.in_flight_messages()


@pytest.mark.parametrize("fidelity", FIDELITIES)
def test_the_engine_owns_the_queues_the_mesh_reads(fidelity: str) -> None:
    _, mesh = chain_mesh(fidelity)
    assert mesh.queues is mesh.engine.queues
    assert list(mesh.queues) == ["base", 1, 2]


def test_booking_several_pieces_at_once_gives_the_sums_of_one_at_a_time() -> None:
    """``Mesh.book_on_air_each`` books what ``book_on_air`` books piece by piece, to the last bit, on either medium."""
    import copy

    import numpy as np

    from spherex_des.comms.radio.routing import OpticalHop
    from spherex_des.comms.transport.messages import Message

    _, mesh = chain_mesh("burst")
    rng = np.random.default_rng(4)
    msgs = [Message(i, 2, "base", 1000, 0.0, 8, 1000, 2) for i in range(3)]
    radio_hop = mesh.next_hop.get(2, "base")
    for optical in (False, True):   # on the radio, then on the trail (its stretches booked apart)
        mesh.next_hop[2] = OpticalHop("base") if optical else radio_hop
        for share in (0.0, 0.37, 1.0):
            pieces = [(msgs[int(rng.integers(3))], float(x)) for x in rng.uniform(-0.1, 2.0, 12)]
            pieces.append((msgs[0], 0.0))
            one = copy.deepcopy(msgs)
            for msg, elapsed_s in pieces:
                mesh.book_on_air(one[msg.msg_id], 2, elapsed_s, share)
            mesh.book_on_air_each(2, pieces, share)
            for a, b in zip(one, msgs, strict=True):
                assert a.on_air_s == b.on_air_s and a.band_s == b.band_s and a.optical_s == b.optical_s
    assert msgs[0].on_air_s and msgs[0].band_s and msgs[0].optical_s   # booked on each medium
