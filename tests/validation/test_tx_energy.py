"""The radio energy the mesh books: closed forms on a star and a chain, under ``on_air`` and ``elapsed``.

Senders sit 1 m from the base (disk links of 1.5 m, one hop each) on one OFDMA band; every link carries ``RATE``,
lossless unless said.  The energy of a message is what its ``msg_forwarded`` records carry, booked through the
draws of :class:`~spherex_des.comms.radio.tx_power.RadioPower`.
"""

from __future__ import annotations

import math
from collections.abc import Generator
from typing import Any

import numpy as np
import pytest
import simpy

from spherex_des.comms.analysis.chain import chain_config
from spherex_des.comms.radio.tx_power import RadioDraw, RadioPower
from spherex_des.comms.transport import Mesh
from spherex_des.events import Event, EventLog

RATE = 100_000.0
SIZE = 12_800            # 100 packets of 1024 bits
BITS = 8.0 * SIZE
FULL_W, FIXED_W, RX_W = 1.5, 0.3, 0.5
FIDELITIES = ["packet", "burst", "message", "fluid"]


def draw_wh(node: Any, draw: RadioDraw) -> float:
    """What a robot's battery gives for a draw (bases draw nothing), Wh."""
    return draw.power_w * draw.duration_s / 3600.0 if isinstance(node, int) else 0.0


def run_star(n: int, units: int, model: str, fidelity: str, starts_s: list[float] | None = None) -> list[Event]:
    """``n`` robots around the base each send one message (at ``starts_s``, default all at 0); the event log."""
    env = simpy.Environment()
    log = EventLog()
    cfg = chain_config(RATE, fidelity=fidelity, channel="ofdma", half_duplex=True, resource_units=units,
                       scheduler="work_conserving", tx_energy_model=model)
    mesh = Mesh(env, log, cfg, (), draw_wh, draw_rx_energy=draw_wh,
                radio_power=RadioPower(cfg.tx_energy_model, FULL_W, FIXED_W, RX_W))
    mesh.add_node("base", (0.0, 0.0, 0.0))
    for i in range(1, n + 1):
        angle = 2.0 * math.pi * i / n
        mesh.add_node(i, (math.cos(angle), math.sin(angle), 0.0))

    def sender(t_s: float, src: int) -> Generator[simpy.Event, Any, None]:
        yield env.timeout(t_s)
        mesh.send(src, "base", SIZE)

    for i, t_s in enumerate(starts_s or [0.0] * n, start=1):
        env.process(sender(t_s, i))
    env.run()
    assert mesh.delivered_bytes == n * SIZE
    return list(log)


def tx_j(events: list[Event]) -> dict[int, float]:
    """Transmit energy per message, J."""
    out: dict[int, float] = {}
    for e in events:
        if e.kind == "msg_forwarded":
            out[e["msg"]] = out.get(e["msg"], 0.0) + 3600.0 * e["energy_wh"]
    return out


@pytest.mark.parametrize("fidelity", FIDELITIES)
@pytest.mark.parametrize("model", ["on_air", "elapsed"])
def test_one_message_over_one_link_costs_the_full_band_draw_for_its_airtime(model: str, fidelity: str) -> None:
    energy = tx_j(run_star(1, 64, model, fidelity))
    assert energy == {1: pytest.approx(FULL_W * BITS / RATE, rel=1e-9)}


@pytest.mark.parametrize("fidelity", FIDELITIES)
def test_on_a_time_shared_band_the_energy_per_message_does_not_grow_with_the_senders(fidelity: str) -> None:
    units = 2
    on_air = {n: tx_j(run_star(n, units, "on_air", fidelity)) for n in (2, 4, 8)}
    elapsed = {n: tx_j(run_star(n, units, "elapsed", fidelity)) for n in (2, 4, 8)}
    # each sender holds one of the 2 units for 2 / n of the n X / R the batch takes: on the air 2 X / R
    closed = BITS / RATE * (FIXED_W * units + FULL_W - FIXED_W)
    for n, energy in on_air.items():
        assert sorted(energy) == list(range(1, n + 1))
        assert list(energy.values()) == pytest.approx([closed] * n, rel=1e-9)
    # the elapsed model books every sender at the full-band draw for all n X / R
    for n, energy in elapsed.items():
        assert list(energy.values()) == pytest.approx([FULL_W * n * BITS / RATE] * n, rel=1e-9)


@pytest.mark.parametrize("fidelity", FIDELITIES)
def test_a_share_that_changes_mid_message_is_charged_stretch_by_stretch(fidelity: str) -> None:
    # 4 units; robot 1 sends alone (4 units) for t1, then beside robot 2 (2 units each) until it is done,
    # then robot 2 alone: both are on the air throughout, for t_a = t1 + 2 (X - R t1) / R
    t1 = 25.5 * 1024 / RATE
    t_a = t1 + 2.0 * (BITS - RATE * t1) / RATE
    energy = tx_j(run_star(2, 4, "on_air", fidelity, [0.0, t1]))
    closed = FIXED_W * t_a + (FULL_W - FIXED_W) * BITS / RATE
    assert energy == {1: pytest.approx(closed, rel=1e-9), 2: pytest.approx(closed, rel=1e-9)}
    assert tx_j(run_star(2, 4, "elapsed", fidelity, [0.0, t1])) == {
        1: pytest.approx(FULL_W * t_a, rel=1e-9), 2: pytest.approx(FULL_W * t_a, rel=1e-9)}


def run_chain(model: str, fidelity: str, per: float) -> list[Event]:
    """Robots 1..4 in a line, 1 m apart, each sending a message to the base over 2 units, lossy."""
    env = simpy.Environment()
    log = EventLog()
    cfg = chain_config(RATE, fidelity=fidelity, channel="ofdma", half_duplex=True, resource_units=2,
                       scheduler="work_conserving", packet_error_rate=per, tx_energy_model=model)
    mesh = Mesh(env, log, cfg, (), draw_wh, None, np.random.default_rng(3), draw_rx_energy=draw_wh,
                radio_power=RadioPower(cfg.tx_energy_model, FULL_W, FIXED_W, RX_W))
    mesh.add_node("base", (0.0, 0.0, 0.0))
    for i in range(1, 5):
        mesh.add_node(i, (float(i), 0.0, 0.0))
    for i in range(1, 5):
        mesh.send(i, "base", SIZE)
    env.run()
    return list(log)


@pytest.mark.parametrize("fidelity", FIDELITIES)
def test_a_receiver_listens_while_its_sender_is_on_the_air(fidelity: str) -> None:
    events = run_chain("on_air", fidelity, 0.05)
    sent = [e for e in events if e.kind == "msg_forwarded"]
    heard = {(e["msg"], e["node"]): e for e in events if e.kind == "radio_rx"}
    to_robots = [e for e in sent if e["next"] != "base" and e["on_air_s"] > 0.0]
    assert to_robots
    for e in to_robots:
        rx = heard[(e["msg"], e["next"])]
        assert rx["duration_s"] == e["on_air_s"]
        assert rx["energy_wh"] == pytest.approx(RX_W * e["on_air_s"] / 3600.0, rel=1e-12)
    for e in sent:   # on the air at most the elapsed time, at a draw between the fixed part and the full band
        assert e["on_air_s"] <= e["duration_s"] * (1 + 1e-12)
        assert FIXED_W * e["on_air_s"] * (1 - 1e-12) <= 3600.0 * e["energy_wh"]
        assert 3600.0 * e["energy_wh"] <= FULL_W * e["on_air_s"] * (1 + 1e-12)


@pytest.mark.parametrize("fidelity", FIDELITIES)
def test_the_energy_model_changes_what_is_charged_never_the_transport(fidelity: str) -> None:
    def transport(events: list[Event]) -> list[tuple[Any, ...]]:
        return [(e.t, e.kind, e.robot, e.get("msg"), e.get("node"), e.get("next"), e.get("duration_s"),
                 e.get("retransmissions")) for e in events if e.kind != "radio_rx"]

    on_air, elapsed = run_chain("on_air", fidelity, 0.05), run_chain("elapsed", fidelity, 0.05)
    assert transport(on_air) == transport(elapsed)
    assert sum(tx_j(on_air).values()) < sum(tx_j(elapsed).values())
