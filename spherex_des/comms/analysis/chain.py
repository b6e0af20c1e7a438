"""A static chain of radios running the DES transport (for ``budget transfer --simulate`` and benchmarks)."""

from __future__ import annotations

import time
from collections.abc import Generator, Hashable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import simpy

from spherex_des.comms.radio.tx_power import RadioDraw, RadioPower
from spherex_des.comms.transport.mesh import Mesh
from spherex_des.counting_env import CountingEnvironment
from spherex_des.events import Event, EventLog
from spherex_des.scenario.comms import Comms

Node = Hashable


@dataclass
class ChainResult:
    """What a chain transfer produced.

    Attributes
    ----------
    time_s : float
        Simulated time until the last message was delivered (or dropped), s.
    delivered_s : dict
        Delivery time of each message by source robot, s.
    events : int
        SimPy events processed.
    wall_time_s : float
        Wall-clock time of the run, s.
    log : list of Event
        The transport's event records.
    mesh : Mesh
        The mesh at the end.
    tx_wh : dict
        Radio transmit energy per robot, Wh (empty when the chain ran without a ``radio_power``).
    rx_wh : dict
        Radio receive energy per robot, Wh (the base draws nothing: it is powered from the surface).
    """

    time_s: float
    delivered_s: dict[int, float]
    events: int
    wall_time_s: float
    log: list[Event] = field(default_factory=list)
    mesh: Mesh | None = None
    tx_wh: dict[int, float] = field(default_factory=dict)
    rx_wh: dict[int, float] = field(default_factory=dict)


def _no_draw(node: Node, draw: RadioDraw) -> float:
    """A radio that draws nothing, Wh."""
    return 0.0


def chain_config(rate_bps: float, packet_bits: int = 1024, fidelity: str = "burst", channel: str = "per_link",
                 half_duplex: bool = False, packet_error_rate: float = 0.0, **extra: object) -> Comms:
    """A ``comms`` section for a chain with 1 m spacing: disk links of 1.5 m, every link at ``rate_bps``."""
    return Comms.model_validate({
        "link_model": "disk", "range_m": 1.5, "rate_model": "fixed", "rate_bps": float(rate_bps),
        "packet_bits": packet_bits, "fidelity": fidelity, "channel": channel, "half_duplex": half_duplex,
        "packet_error_rate": packet_error_rate, "routing_weight": "hops", **extra}, strict=False)


def simulate_chain(hops: int, size_bytes: int, config: Comms, all_send: bool = False, seed: int = 0,
                   kill: tuple[float, int] | None = None, radio_power: RadioPower | None = None) -> ChainResult:
    """Move ``size_bytes`` from robot ``hops`` (or from every robot) to ``base`` over a chain of ``hops`` links.

    Parameters
    ----------
    hops : int
        Number of links; robots ``1..hops`` sit 1 m apart from the base.
    size_bytes : int
        Message size, B.
    config : Comms
        Transport configuration (see :func:`chain_config`).
    all_send : bool
        Every robot sends its own message (else only the farthest).
    seed : int
        Seed of the packet-error stream.
    kill : (t_s, robot), optional
        Remove a robot from the mesh at a time (a relay dying mid-transfer).
    radio_power : RadioPower, optional
        The robots' radio draws; when given, the result carries each robot's transmit and receive energy as the
        mesh charges it (``comms.tx_energy_model``); without it the radios draw nothing.
    """
    env = CountingEnvironment()
    log = EventLog()
    tx_wh: dict[int, float] = {}
    rx_wh: dict[int, float] = {}

    def booked(into: dict[int, float]) -> Any:
        def draw_energy(node: Node, draw: RadioDraw) -> float:
            if node == "base":
                return 0.0
            wh = draw.power_w * draw.duration_s / 3600.0
            into[int(node)] = into.get(int(node), 0.0) + wh  # type: ignore[call-overload]
            return wh
        return draw_energy

    mesh = Mesh(env, log, config, (), booked(tx_wh) if radio_power is not None else _no_draw, None,
                np.random.default_rng(seed),
                draw_rx_energy=booked(rx_wh) if radio_power is not None else None, radio_power=radio_power)
    mesh.add_node("base", (0.0, 0.0, 0.0))
    for i in range(1, hops + 1):
        mesh.add_node(i, (float(i), 0.0, 0.0))
    if kill is not None:
        def strike() -> Generator[simpy.Event, Any, None]:
            yield env.timeout(kill[0])
            mesh.remove_node(kill[1], "killed")
        env.process(strike())
    t0 = time.perf_counter()
    for robot in (range(1, hops + 1) if all_send else [hops]):
        mesh.send(robot, "base", size_bytes)
    env.run()
    wall = time.perf_counter() - t0
    records = log.records
    delivered = {int(e["src"]): e.t for e in records if e.kind == "msg_delivered"}
    end = max((e.t for e in records if e.kind in ("msg_delivered", "msg_dropped")), default=0.0)
    return ChainResult(end, delivered, env.events_processed, wall, records, mesh, tx_wh, rx_wh)
