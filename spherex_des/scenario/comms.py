"""``comms``: the radio mesh that carries data products to Base 0."""

from __future__ import annotations

from typing import Literal

from spherex_des.scenario.base import StrictModel, field


class Comms(StrictModel):
    """Links, routing and the data products robots send home."""

    link_model: Literal["disk"] = field(
        "disk", "disk: a link exists when two nodes are closer than range_m")
    range_m: float = field(5.0, "Link range of the disk model (the paper's planner uses 5 m)", "m", gt=0.0)
    skylight_link: bool = field(
        True, "Base 0 (pit rim) and Base 1 (pit floor) always see each other up the skylight")
    bandwidth_hz: float = field(20_000.0, "Channel bandwidth (Table II)", "Hz", gt=0.0)
    rate_bps: float = field(20_000.0, "Data rate of every link", "bit/s", gt=0.0)
    data_product_bytes: int = field(1_048_576, "Size of the data product made by each scan (1 MiB)", "B",
                                    ge=1)
    packet_bits: int = field(1024, "Packet size (Table II)", "bit", ge=8)
    routing_weight: Literal["distance", "hops"] = field(
        "distance", "Edge cost for Dijkstra: link length or one per hop")
    unreachable_policy: Literal["hold", "drop"] = field(
        "hold", "A message whose next hop is unreachable is held (store-carry-forward) or dropped")
