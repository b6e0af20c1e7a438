"""Robot states, links and radio load over time, replayed from the event log (pure, no plotting).

Positions come from ``robot_deployed`` and ``hop`` events, losses from ``robot_lost``, propellant
from the hops' ``propellant_left_kg``, and battery from every robot event's ``energy_wh`` taken
off the scenario's ``robots.battery_wh``.
"""

from __future__ import annotations

import bisect
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy.spatial import cKDTree

from spherex_des.events import Event
from spherex_des.fault_kinds import FAULT_EVENTS
from spherex_des.scenario import Scenario

Point = tuple[float, float, float]


@dataclass
class RobotTrack:
    """One robot's history.

    Attributes
    ----------
    robot : int
        Robot id.
    moves : list of (float, Point)
        ``(t, position)`` after deployment and after each hop, s and m.
    lost_s : float or None
        When the robot was lost, s.
    lost_cause : str
        Why.
    propellant : list of (float, float)
        ``(t, propellant left)``, s and kg, starting at deployment.
    battery : list of (float, float)
        ``(t, energy left)``, s and Wh, starting at deployment.
    """

    robot: int
    moves: list[tuple[float, Point]] = field(default_factory=list)
    lost_s: float | None = None
    lost_cause: str = ""
    propellant: list[tuple[float, float]] = field(default_factory=list)
    battery: list[tuple[float, float]] = field(default_factory=list)

    def position_at(self, t_s: float) -> Point | None:
        """Where the robot stood at ``t_s`` (``None`` before deployment), m."""
        times = [m[0] for m in self.moves]
        i = bisect.bisect_right(times, t_s)
        return self.moves[i - 1][1] if i else None

    def alive_at(self, t_s: float) -> bool:
        """Whether the robot was deployed and not yet lost at ``t_s``."""
        deployed = bool(self.moves) and self.moves[0][0] <= t_s
        return deployed and (self.lost_s is None or t_s < self.lost_s)


def _point(value: Sequence[float]) -> Point:
    z = float(value[2]) if len(value) > 2 else 0.0
    return (float(value[0]), float(value[1]), z)


def robot_tracks(events: Iterable[Event], scenario: Scenario) -> dict[int, RobotTrack]:
    """Every robot's positions, loss, propellant and battery over time."""
    cfg = scenario.robots
    tracks: dict[int, RobotTrack] = {}
    energy: dict[int, float] = {}
    for ev in events:
        rid = ev.robot
        if rid is None:
            continue
        track = tracks.get(rid)
        if ev.kind == "robot_deployed":
            track = tracks.setdefault(rid, RobotTrack(rid))
            track.moves.append((ev.t, _point(ev["at"])))
            track.propellant.append((ev.t, cfg.propellant_kg))
            track.battery.append((ev.t, cfg.battery_capacity_wh))
            energy[rid] = cfg.battery_capacity_wh
        if track is None:
            continue
        if ev.kind == "hop":
            track.moves.append((ev.t, _point(ev["to"])))
            track.propellant.append((ev.t, float(ev["propellant_left_kg"])))
        elif ev.kind == "robot_lost" and track.lost_s is None:
            track.lost_s = ev.t
            track.lost_cause = str(ev["cause"])
        used = ev.get("energy_wh")
        if used is not None and float(used) != 0.0:
            energy[rid] = max(0.0, energy[rid] - float(used))
            track.battery.append((ev.t, energy[rid]))
    return dict(sorted(tracks.items()))


def base_positions(scenario: Scenario) -> dict[str, Point]:
    """Base 1 on the floor below the skylight and Base 0 on the rim above it, m."""
    ex, ey = scenario.cave.entrance_xy_m
    return {"base0": (ex, ey, scenario.cave.skylight_depth_m), "base1": (ex, ey, 0.0)}


def relay_bases_at(events: Sequence[Event], t_s: float) -> dict[str, tuple[Point, str]]:
    """Relay bases laid by ``t_s`` (``base_laid`` records), in laying order: name -> (position m, previous base)."""
    return {str(ev["base"]): (_point(ev["at"]), str(ev["previous"]))
            for ev in events if ev.kind == "base_laid" and ev.t <= t_s}


def node_positions_at(tracks: dict[int, RobotTrack], scenario: Scenario, t_s: float,
                      events: Sequence[Event] = ()) -> dict[str, Point]:
    """Positions of the mesh nodes that were working at ``t_s`` (bases, relay bases laid by then, live robots), m."""
    nodes: dict[str, Point] = dict(base_positions(scenario))
    nodes.update({name: at for name, (at, _prev) in relay_bases_at(events, t_s).items()})
    for rid, track in tracks.items():
        pos = track.position_at(t_s)
        if pos is not None and track.alive_at(t_s):
            nodes[str(rid)] = pos
    return nodes


@dataclass(frozen=True)
class Link:
    """A radio link between two nodes.

    Attributes
    ----------
    a, b : str
        Node names (``base0``, ``base1`` or a robot id).
    distance_m : float
        Separation, m.
    quality : float
        Link quality in [0, 1]: the fraction of the range left unused (1 - d / range).
    """

    a: str
    b: str
    distance_m: float
    quality: float


def link_quality(distance_m: float, scenario: Scenario) -> float:
    """Quality of a link of ``distance_m`` under the scenario's link model (disk: range margin)."""
    return float(max(0.0, 1.0 - distance_m / scenario.comms.range_m))


def links_between(nodes: dict[str, Point], scenario: Scenario) -> list[Link]:
    """The links the scenario's link model gives between ``nodes``."""
    names = list(nodes)
    xyz = np.asarray([nodes[n] for n in names], dtype=float).reshape(-1, 3)
    pairs = sorted(cKDTree(xyz).query_pairs(scenario.comms.range_m)) if len(names) > 1 else []
    links: list[Link] = []
    if scenario.comms.skylight_link and "base0" in nodes and "base1" in nodes:
        i, j = names.index("base0"), names.index("base1")
        links.append(Link("base0", "base1", float(np.linalg.norm(xyz[i] - xyz[j])), 1.0))
    for i, j in pairs:
        if {names[i], names[j]} == {"base0", "base1"} and links and links[0].a == "base0":
            continue
        d = float(np.linalg.norm(xyz[i] - xyz[j]))
        links.append(Link(names[i], names[j], d, link_quality(d, scenario)))
    return links


def snapshot_times(events: Sequence[Event], count: int = 6) -> list[tuple[str, float]]:
    """Like the paper's Fig. 8/10: the map before the first hop and after chosen iterations.

    Returns ``count`` (label, time) pairs spread evenly over the iterations (the first and the
    last always included), labelled ``iteration K``; runs without iterations get the start and end.
    """
    first_hop = next((ev.t for ev in events if ev.kind == "hop"), None)
    end_t = events[-1].t if events else 0.0
    scans_before = [ev.t for ev in events if ev.kind == "scan" and (first_hop is None or ev.t < first_hop)]
    t0 = max(scans_before) if scans_before else 0.0
    marks = [(int(ev["k"]), ev.t) for ev in events if ev.kind == "iteration"]
    picks: list[tuple[str, float]] = [("iteration 0", t0)]
    if marks:
        want = max(1, count - 1)
        idx = sorted({round(i * (len(marks) - 1) / max(1, want - 1)) for i in range(want)}) if want > 1 \
            else [len(marks) - 1]
        picks += [(f"iteration {marks[i][0]}", marks[i][1]) for i in idx]
    if not marks or picks[-1][1] < end_t:
        picks.append(("end of mission", end_t))
    return picks


def iteration_marks(events: Iterable[Event], iterations: Sequence[int]) -> list[tuple[str, float]]:
    """(label, time) of the end of each requested iteration (0: before the first hop)."""
    evs = list(events)
    first = snapshot_times(evs, 1)[0]
    ends = {int(ev["k"]): ev.t for ev in evs if ev.kind == "iteration"}
    out = []
    for k in iterations:
        if k == 0:
            out.append(first)
        elif k in ends:
            out.append((f"iteration {k}", ends[k]))
    return out


@dataclass(frozen=True)
class RadioLoad:
    """How busy one node's radio was.

    Attributes
    ----------
    node : str
        Node name.
    busy_s : float
        Time spent transmitting, s.
    bytes_sent : int
        Bytes it transmitted (its own and relayed), B.
    relayed : int
        Transmissions of messages that other nodes created.
    utilisation : float
        ``busy_s`` over the mission time.
    """

    node: str
    busy_s: float
    bytes_sent: int
    relayed: int
    utilisation: float


def radio_loads(events: Sequence[Event]) -> list[RadioLoad]:
    """Per-node transmit time from ``msg_forwarded`` events, busiest first."""
    sizes: dict[int, int] = {}
    src: dict[int, str] = {}
    busy: dict[str, float] = {}
    sent: dict[str, int] = {}
    relayed: dict[str, int] = {}
    for ev in events:
        if ev.kind == "msg_created":
            sizes[int(ev["msg"])] = int(ev["size_bytes"])
            src[int(ev["msg"])] = str(ev["src"])
        elif ev.kind == "msg_forwarded":
            node = str(ev["node"])
            msg = int(ev["msg"])
            busy[node] = busy.get(node, 0.0) + float(ev["duration_s"])
            sent[node] = sent.get(node, 0) + sizes.get(msg, 0)
            relayed[node] = relayed.get(node, 0) + (src.get(msg) != node)
    span = events[-1].t if events else 0.0
    loads = [RadioLoad(n, b, sent[n], relayed[n], b / span if span > 0 else 0.0) for n, b in busy.items()]
    return sorted(loads, key=lambda r: (-r.busy_s, r.node))


def deliveries(events: Iterable[Event]) -> tuple[list[float], list[int]]:
    """Latencies (s) and hop counts of every delivered message."""
    lat: list[float] = []
    hops: list[int] = []
    for ev in events:
        if ev.kind == "msg_delivered":
            lat.append(float(ev["latency_s"]))
            hops.append(int(ev["hops"]))
    return lat, hops


def node_label(node: str) -> str:
    """``R03`` for robot ``3``; ``Base 0``/``Base 1`` for the bases."""
    if node.startswith("base"):
        return f"Base {node[4:]}"
    return f"R{int(node):02d}" if node.isdigit() else node


#: Fault kind (``spherex_des.fault_kinds``) by the event it logs, for the events other than ``robot_lost``.
_FAULT_OF_EVENT: dict[str, str] = {event: kind for kind, event in FAULT_EVENTS.items() if event != "robot_lost"}

#: Team events around a fault, listed with the faults.
_TEAM_FAULT_EVENTS: frozenset[str] = frozenset({"team_cut_off", "team_reconnected", "brigade_reform",
                                                "radio_restored"})


def _fields_text(ev: Event) -> str:
    text = ", ".join(f"{k}={v}" for k, v in ev.fields.items())
    return text if len(text) <= 80 else text[:77] + "..."


def faults_and_stops(events: Iterable[Event]) -> list[tuple[float, str, str]]:
    """``(t, who, what)`` for every fault (of every kind of ``spherex_des.fault_kinds``), loss, cut-off and
    reconnection, drop and stop reason of the run."""
    out: list[tuple[float, str, str]] = []
    for ev in events:
        who = f"R{ev.robot:02d}" if ev.robot is not None else "team"
        if ev.kind == "robot_lost":
            out.append((ev.t, who, f"robot lost: {ev['cause']}"))
        elif ev.kind in _FAULT_OF_EVENT:
            out.append((ev.t, who, f"fault {_FAULT_OF_EVENT[ev.kind]}: {_fields_text(ev)}"))
        elif ev.kind in _TEAM_FAULT_EVENTS:
            out.append((ev.t, who, f"{ev.kind.replace('_', ' ')}: {_fields_text(ev)}"))
        elif ev.kind == "battery_exhausted":
            out.append((ev.t, who, "battery exhausted"))
        elif ev.kind == "propellant_exhausted":
            out.append((ev.t, who, f"propellant exhausted ({float(ev['propellant_left_kg']):.3f} kg left)"))
        elif ev.kind == "msg_dropped":
            out.append((ev.t, who, f"message #{ev['msg']} dropped at {node_label(str(ev['node']))}: {ev['reason']}"))
        elif ev.kind == "exploration_end":
            out.append((ev.t, who, f"exploration ended: {ev['reason']}"))
        elif ev.kind == "mission_end":
            out.append((ev.t, who, f"mission ended: {ev['reason']}"))
    return out


def mission_marks(events: Iterable[Event]) -> list[tuple[float, str]]:
    """``(t, label)`` to mark on the time axes, s: the end of exploration and every fault as it strikes.

    A robot lost to a flat battery is a consequence, not an injected fault, and is marked too (its cause names
    it).
    """
    out: list[tuple[float, str]] = []
    for ev in events:
        who = f"R{ev.robot:02d} " if ev.robot is not None else ""
        if ev.kind == "exploration_end":
            out.append((ev.t, "exploration end"))
        elif ev.kind == "robot_lost":
            out.append((ev.t, f"{who}lost ({ev['cause']})"))
        elif ev.kind in _FAULT_OF_EVENT:
            out.append((ev.t, f"{who}{_FAULT_OF_EVENT[ev.kind]}"))
    return out
