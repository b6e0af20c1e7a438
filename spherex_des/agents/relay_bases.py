"""Relay bases (``relays.bases``): laid at the chain's end, wired back, and the robots behind them released.

After every landing :meth:`RelayBases.after_landing` looks at the chain's end (the deepest working robot).
When it is far enough from the last base (:func:`~spherex_des.relays.base_site.base_due`) a base is laid:
by the foremost robot still carrying a kit (``delivery: carried``; the kit's mass leaves its payload bay) or,
with ``delivery: delivered``, by the robot at the chain's end with a kit brought by other means.  The base
is a new mesh node merged into the destination for routing
(:mod:`~spherex_des.comms.transport.delivery_points`), and a cable segment to the last base joins the
backbone (:class:`~spherex_des.comms.transport.cable.Backbone`).  The cable follows the chain: its length is
the shortest path from the last base to the new one over the chain's radio links, plus the slack.

The robots behind the new base are *released*: they no longer relay for the front (the new base does), so
each flies forward along the team's landing points (:func:`~spherex_des.planning.transit.transit_hop`)
until it has passed the new base and come within one radio range (``comms.range_m``, along the tube) of the
chain's end, or has passed the base and finds no hop farther forward (``transit_end``); then it explores
again.  Ending at the front matters in a winding tube: a robot far behind the frontier finds no straight
line to it, so one left just past the base would never move again.  A released robot in transit
carries no new data and holds no one's link, so the brigade does not count it as cut off.  The planner's
Case I anchor is the last base laid: a robot must keep its multi-hop path to it.

That is ``strategy: fly_forward``.  With ``strategy: reserve`` only a front team explores (``front_robots``);
the robots behind a new base and those beyond the front team's size are benched into the reserve
(:mod:`~spherex_des.agents.reserve`), and :class:`RelayBases` keeps the front team at strength, calls one
more (or leapfrogs a spare relay) when the front stalls, and keeps the graph of flown tracks the transit legs
and, where the chain is broken, the cable follow.
"""

from __future__ import annotations

import math
from collections.abc import Generator, Sequence
from collections.abc import Set as AbstractSet
from typing import Any, Protocol

import networkx as nx
import numpy as np
import numpy.typing as npt
import simpy

from spherex_des.agents.base_power import BasePower
from spherex_des.agents.context import RunContext
from spherex_des.agents.reserve import Reserve
from spherex_des.agents.robot import Robot
from spherex_des.comms.transport.cable import Backbone
from spherex_des.planning.connectivity import Adjacency
from spherex_des.planning.hop_planner import HopPlan, PlannerLimits, track_clear
from spherex_des.planning.transit import transit_hop
from spherex_des.planning.transit_leg import transit_route
from spherex_des.relays.base_site import base_due, chain_hops, chain_path, stall_base_due

XYZ = tuple[float, float, float]
#: Width of the depth bins the waypoints are kept in, m (a transit hop reads the bins within hop range).
WAYPOINT_BIN_M = 10.0
#: Nearest landings a new landing is joined to in the graph of flown tracks (``strategy: reserve``).
JOIN_TRIES = 3


class Released(Protocol):
    """Which robots are released to fly forward (the brigade does not count them as cut off)."""

    def __contains__(self, robot_id: object) -> bool:
        """Whether ``robot_id`` is in transit."""


class Linked(Protocol):
    """The team as the bases see it: its robots and the link check after a base comes online."""

    @property
    def robots(self) -> Sequence[Robot]:
        """Every robot, 1..N."""

    def working(self) -> list[Robot]:
        """Robots still alive."""

    def check_link(self, cause: str) -> None:
        """Recompute which working robots are cut off from the base."""


class NoBases:
    """The null object: no relay bases (the default)."""

    def __contains__(self, robot_id: object) -> bool:
        return False

    def anchor_xyz(self) -> XYZ | None:
        """No anchor of its own: the navigator keeps Base 1."""
        return None

    def plan_transit(self, robot: Robot) -> HopPlan | str | None:
        """No robot is ever in transit."""
        return None

    def after_landing(self, robot: Robot, explored: bool) -> Generator[simpy.Event, Any, None]:
        """Nothing to lay."""
        yield from ()

    def benched_ids(self) -> AbstractSet[int]:
        """No robot is ever benched."""
        return frozenset()

    def sit_out(self, robot: Robot) -> Generator[simpy.Event, Any, None]:
        """No reserve."""
        yield from ()

    def reinforce(self) -> simpy.Event | None:
        """No reserve to call on."""
        return None

    def settle(self) -> None:
        """Nothing to book."""

    def hand_in(self) -> simpy.Event | None:
        """No reserve holding data."""
        return None


NO_BASES = NoBases()


class RelayBases:
    """The relay bases of a run, the kits the robots carry and the robots in transit.

    Parameters
    ----------
    ctx : RunContext
        The run's clock, log, scenario (``relays.bases``), maps and mesh.
    team : Linked
        The team (its robots; the link check after a base is laid).
    backbone : Backbone
        The cables (the mesh's backbone).
    radio : Adjacency
        The radio link model the chain's links (cable path, hop count) are measured with.
    base1_xyz : tuple of float
        Base 1 position, m (the first cable runs to it).
    limits : PlannerLimits
        The hop planner's limits the transit hops keep to.
    released : set of int
        The robots in transit, kept here (the team's brigade reads the same set).
    benched : set of int, optional
        ``strategy: reserve``: the robots out of the front team (parked, handing on or called forward), kept here
        (the team reads the same set); robots beyond the front team's size are benched at deployment.
    """

    def __init__(self, ctx: RunContext, team: Linked, backbone: Backbone, radio: Adjacency, base1_xyz: XYZ,
                 limits: PlannerLimits, released: set[int], benched: set[int] | None = None) -> None:
        self.env = ctx.env
        self.log = ctx.log
        self.cave = ctx.cave
        self.known = ctx.known
        self.mesh = ctx.mesh
        self.cfg = ctx.scenario.relays.bases
        self.team = team
        self.backbone = backbone
        self.radio = radio
        self.join_m = ctx.scenario.comms.range_m
        self.limits = limits
        #: the bases in the order they were laid, Base 1 first: (name, position in m)
        self.bases: list[tuple[str, XYZ]] = [("base1", base1_xyz)]
        self.released = released
        self.refused_after: str | None = None
        #: the last base after which a base was tried at a stall (``lay_when_stalled``; once per last base)
        self._stall_tried_after: str | None = None
        self.kit_kg = self.cfg.kit_kg
        self.kits: set[int] = set()
        if self.cfg.delivery == "carried":
            for robot in team.robots:
                robot.mass_kg += self.kit_kg
                self.kits.add(robot.id)
        self._bins: dict[int, list[XYZ]] = {}
        for robot in team.robots:
            self._add_waypoint(robot.xyz)
        #: the tracks the team has flown or rolled (nodes: landing points, m; the start grid joined up)
        self.tracks: nx.Graph = nx.Graph()
        #: where each robot last landed (a node of :attr:`tracks`), m
        self.at: dict[int, XYZ] = {rb.id: rb.xyz for rb in team.robots}
        starts = [rb.xyz for rb in team.robots]
        self.team_starts = starts
        self._track_bins: dict[int, list[XYZ]] = {}
        for p in starts:
            self._track_bins.setdefault(math.floor(p[0] / WAYPOINT_BIN_M), []).append(p)
        self.tracks.add_nodes_from(starts)
        for i, a in enumerate(starts):
            for b in starts[i + 1:]:
                d = math.hypot(a[0] - b[0], a[1] - b[1])
                if d <= limits.hop_range_m:
                    self.tracks.add_edge(a, b, weight=d)
        self.benched: set[int] = benched if benched is not None else set()
        self.reserve: Reserve | None = None
        self.front_size = self.front_max = 0
        #: the chargers of the powered bases (``power: cable``)
        self.power = BasePower(ctx.env, ctx.log, self.cfg, base1_xyz) if self.cfg.power == "cable" else None
        #: cable laid from Base 1 to the newest base, m
        self.cable_total_m = 0.0
        if self.cfg.strategy == "reserve":
            self.reserve = Reserve(ctx, self, limits, self.benched, released, self.power)
            self.front_size = front_team_size(self.cfg.front_robots, self.cfg.trigger, self.cfg.spacing_m,
                                              self.cfg.spacing_hops, self.join_m)
            self.front_max = self.cfg.front_robots_max or 2 * self.front_size
            self.reserve.bench([rb for rb in team.robots if rb.id > self.front_size])

    # -- what the others ask ------------------------------------------------------------------------
    def __contains__(self, robot_id: object) -> bool:
        return robot_id in self.released

    def anchor_xyz(self) -> XYZ:
        """The last base laid (Base 1 before the first), m: the planner's Case I anchor."""
        return self.bases[-1][1]

    @property
    def robots(self) -> Sequence[Robot]:
        """Every robot, 1..N."""
        return self.team.robots

    def check_link(self, cause: str) -> None:
        """Recompute which working robots are cut off (the team's link check)."""
        self.team.check_link(cause)

    def base_sites(self) -> list[XYZ]:
        """Where every base stands, Base 1 first, m."""
        return [xyz for _, xyz in self.bases]

    def last_base(self) -> str:
        """Name of the last base laid."""
        return self.bases[-1][0]

    def front_x_m(self) -> float | None:
        """Depth (x) of the foremost working robot of the front team, m (``None``: no front team)."""
        xs = [rb.xyz[0] for rb in self.team.working() if rb.id not in self.released]
        return max(xs) if xs else None

    def goal_x_m(self) -> float | None:
        """Where a robot called forward goes (x, m): half a radio range short of the chain's end, or, where the
        chain is broken (a relay lost), into the gap: 0.9 radio range beyond the foremost robot of the front team
        with a radio path to Base 0.  ``None`` without a front team."""
        front = [rb for rb in self.team.working() if rb.id not in self.released]
        if not front:
            return None
        end = max(rb.xyz[0] for rb in front)
        linked = self.mesh.connected_to("base0")
        xs = [rb.xyz[0] for rb in front if rb.id in linked]
        if xs and end > max(xs) + self.join_m:
            return max(xs) + 0.9 * self.join_m
        return end - 0.5 * self.join_m

    def way_forward(self, robot: Robot, goal_x_m: float) -> list[XYZ]:
        """The way from where ``robot`` last landed to the deepest point no deeper than ``goal_x_m`` that the
        team's flown tracks reach, m (the start first; fewest metres along the tracks; ``[start]`` if none)."""
        src = self.at[robot.id]
        pred, dist = nx.dijkstra_predecessor_and_distance(self.tracks, src, weight="weight")
        best = max((n for n in dist if n[0] <= goal_x_m), key=lambda n: (n[0], -dist[n]), default=src)
        path = [best]
        while path[-1] != src:
            path.append(pred[path[-1]][0])
        path.reverse()
        return path

    def track_way(self, base_xyz: XYZ, layer: Robot) -> tuple[float, list[int]] | None:
        """The cable's way along the team's flown tracks from a base to where ``layer`` stands: (m, ``[0, 1]``).

        The shortest way along the tracks, straightened where a straight track is explored free floor within one
        hop range (:func:`~spherex_des.planning.transit_leg.transit_route`).  A relay base stands on its layer's
        landing point (a node of the tracks); Base 1 is joined to the nearest start point by a straight line.
        ``None`` when the tracks do not join them.
        """
        if base_xyz in self.tracks:
            src, lead = base_xyz, 0.0
        else:
            src = min(self.team_starts, key=lambda p: (math.hypot(p[0] - base_xyz[0], p[1] - base_xyz[1]), p))
            lead = math.hypot(src[0] - base_xyz[0], src[1] - base_xyz[1])
        try:
            way = nx.dijkstra_path(self.tracks, src, self.at[layer.id], weight="weight")
        except nx.NetworkXNoPath:
            return None
        length, here = lead, way[0]
        for nxt in transit_route(self.known, way, self.limits):   # straight where the floor allows
            length += math.hypot(nxt[0] - here[0], nxt[1] - here[1])
            here = nxt
        return length, [0, 1]

    def moved(self, robot: Robot, via: Sequence[XYZ] = ()) -> None:
        """Book ``robot``'s move from where it last landed to where it stands, through ``via`` (m; a transit leg's
        steps), as flown tracks; join the new landing to the nearest landings of the others (:meth:`_join`)."""
        a = self.at[robot.id]
        for b in (*via, robot.xyz):
            if a != b:
                self.tracks.add_edge(a, b, weight=math.hypot(a[0] - b[0], a[1] - b[1]))
            a = b
        self._join(robot.xyz)
        self.at[robot.id] = robot.xyz

    def _join(self, xyz: XYZ) -> None:
        """Join a landing to up to :data:`JOIN_TRIES` of the nearest landings within one hop range whose straight
        track is explored free floor (so the tracks of different robots cross where they come close)."""
        x = xyz[0]
        reach = self.limits.hop_range_m
        lo, hi = math.floor((x - reach) / WAYPOINT_BIN_M), math.floor((x + reach) / WAYPOINT_BIN_M)
        near = [p for k in range(lo, hi + 1) for p in self._track_bins.get(k, ()) if p != xyz]
        near.sort(key=lambda p: (math.hypot(p[0] - x, p[1] - xyz[1]), p))
        here = np.asarray(xyz[:2], dtype=float)
        joined = 0
        for p in near:
            d = math.hypot(p[0] - x, p[1] - xyz[1])
            if d > reach or joined >= JOIN_TRIES:
                break
            if self.tracks.has_edge(xyz, p) or track_clear(self.known, here, np.asarray(p[:2], dtype=float),
                                                            self.limits):
                self.tracks.add_edge(xyz, p, weight=d)
                joined += 1
        self._track_bins.setdefault(math.floor(x / WAYPOINT_BIN_M), []).append(xyz)

    def benched_ids(self) -> AbstractSet[int]:
        """The robots out of the front team (``strategy: reserve``; a live view)."""
        return self.benched

    def sit_out(self, robot: Robot) -> Generator[simpy.Event, Any, None]:
        """A benched robot's life until it is back in the front team (:meth:`Reserve.sit_out`)."""
        if self.reserve is not None:
            yield from self.reserve.sit_out(robot)

    def reinforce(self) -> simpy.Event | None:
        """The front stalled: an event that fires when a called robot arrives, or ``None`` (nothing to wait for).

        With ``lay_when_stalled``, a front ``min_spacing_m`` or more beyond the last base lays the next base at
        its end first (the event fires when it is laid or refused).  Else (``strategy: reserve``) a robot already
        on its way is waited for; else, below ``front_robots_max``, one more is called.
        """
        if self.stall_lay_due():   # the chain cannot stretch farther: a base here frees it
            return self.env.process(self.lay_at_stall())
        res = self.reserve
        if res is None:
            return None
        self._retire_low()
        if res.in_transit():
            return res.arrived
        spare = self.spare_relay()
        if spare is not None:   # a robot the chain can do without goes ahead instead
            res.leapfrog(spare)
            return res.arrived
        if len(res.front_team()) < self.front_max and res.call(1, "front stalled"):
            return res.arrived
        return None

    def spare_relay(self) -> Robot | None:
        """The rearmost robot of the front team the chain can do without, more than a radio range behind its end.

        Without it every other robot of the front team still has a path to the last base (it is no
        articulation point of the front team's link graph, the last base included); robots that cannot move
        (stuck, no propellant) are not taken.
        """
        front = [rb for rb in self.team.working() if rb.id not in self.released]
        if len(front) < 3:
            return None
        pts = np.asarray([self.bases[-1][1], *(rb.xyz for rb in front)], dtype=float)
        graph = nx.from_numpy_array(np.asarray(self.radio(pts), dtype=bool) & ~np.eye(len(pts), dtype=bool))
        if not nx.is_connected(graph):
            return None
        needed = set(nx.articulation_points(graph))
        end_x = max(rb.xyz[0] for rb in front)
        spare = [rb for i, rb in enumerate(front, start=1)
                 if i not in needed and rb.xyz[0] < end_x - self.join_m and rb.can_hop and not rb.stuck]
        return min(spare, key=lambda rb: (rb.xyz[0], rb.id)) if spare else None

    def settle(self) -> None:
        """Book what the reserve has not booked yet (its listening windows; call at the mission's end)."""
        if self.reserve is not None:
            self.reserve.settle()

    def hand_in(self) -> simpy.Event | None:
        """Exploration is over: the parked robots holding data hand it in (:meth:`Reserve.hand_in`)."""
        return self.reserve.hand_in() if self.reserve is not None else None

    def _top_up(self, why: str) -> None:
        """Call robots forward until the front team (with those on their way) is ``front_robots`` strong."""
        res = self.reserve
        if res is None:
            return
        fresh = [rb for rb in res.front_team() if rb.energy_wh > self.cfg.retire_energy_wh]
        short = self.front_size - len(fresh) - len(res.called)
        if short > 0:
            res.call(short, why)

    def _retire_low(self) -> None:
        """``reserve_follow``: front-team robots below ``retire_energy_wh`` go back to the newest base to charge
        once ``front_robots`` fresh ones are in the front team (their places are taken); with
        ``retire_keeps_chain`` only those the chain can do without (:meth:`_free_to_retire`)."""
        res = self.reserve
        if res is None or not self.cfg.reserve_follow or self.cfg.retire_energy_wh <= 0.0 or self.laid == 0:
            return
        team = res.front_team()
        low = [rb for rb in team if rb.energy_wh <= self.cfg.retire_energy_wh and not rb.moving]
        if not low or len(team) - len(low) < self.front_size:
            return
        if self.cfg.retire_keeps_chain:
            low = self._free_to_retire(team, low)
        for rb in sorted(low, key=lambda rb: (rb.energy_wh, rb.id)):
            res.retire(rb)

    def _free_to_retire(self, team: Sequence[Robot], low: Sequence[Robot]) -> list[Robot]:
        """The robots of ``low`` whose leaving keeps the chain whole and its end where it is.

        A robot the chain needs (an articulation point of the link graph of the front team and the last base)
        would leave robots beyond it cut off, and the brigade would walk them back; the foremost robot, deeper
        than every fresh one, would take the chain's end back with it.  Each is checked on the team as it
        would be once the robots before it (deepest first) have gone.
        """
        fresh_x = max((rb.xyz[0] for rb in team if rb.energy_wh > self.cfg.retire_energy_wh), default=-math.inf)
        staying = list(team)
        free: list[Robot] = []
        for rb in sorted(low, key=lambda r: (-r.xyz[0], r.id)):
            if rb.xyz[0] > fresh_x:
                continue
            rest = [r for r in staying if r is not rb]
            if self._linked_ids(rest) == self._linked_ids(staying) - {rb.id}:
                free.append(rb)
                staying = rest
        return free

    def _linked_ids(self, robots: Sequence[Robot]) -> set[int]:
        """The ids of ``robots`` with a path over their radio links to the last base."""
        pts = np.asarray([self.bases[-1][1], *(r.xyz for r in robots)], dtype=float).reshape(-1, 3)
        graph = nx.from_numpy_array(np.asarray(self.radio(pts), dtype=bool) & ~np.eye(len(pts), dtype=bool))
        return {robots[i - 1].id for i in nx.node_connected_component(graph, 0) if i > 0}

    def frontier_min_x_m(self) -> float | None:
        """With ``explore_behind: false``, the last relay base's x, m: the segment behind it is closed."""
        if self.cfg.explore_behind or self.laid == 0:
            return None
        return self.bases[-1][1][0]

    @property
    def laid(self) -> int:
        """Relay bases laid so far."""
        return len(self.bases) - 1

    def plan_transit(self, robot: Robot) -> HopPlan | str | None:
        """A released robot's next hop forward (:func:`~spherex_des.planning.transit.transit_hop`); else ``None``."""
        if robot.id not in self.released:
            return None
        x = robot.xyz[0]
        reach = 2.0 * self.limits.hop_range_m   # the waypoints a hop may head for (planning/transit.py)
        lo, hi = math.floor((x - reach) / WAYPOINT_BIN_M), math.floor((x + reach) / WAYPOINT_BIN_M)
        near = [p for k in range(lo, hi + 1) for p in self._bins.get(k, ())]
        bodies = np.asarray([rb.xyz for rb in self.team.robots if rb is not robot], dtype=float).reshape(-1, 3)
        plan = transit_hop(self.known, robot.xyz, np.asarray(near, dtype=float).reshape(-1, 3), bodies, self.limits)
        if isinstance(plan, str) and x >= self.anchor_xyz()[0]:
            self._end_transit(robot)   # past the base and nothing farther forward: it is at the front
            return None
        return plan

    # -- the process step after a landing ------------------------------------------------------------
    def after_landing(self, robot: Robot, explored: bool) -> Generator[simpy.Event, Any, None]:
        """After ``robot`` landed (``explored``: an exploration hop): waypoints, the end of transit, a base due."""
        if explored:
            self._add_waypoint(robot.xyz)
        if self.reserve is not None:
            self.moved(robot)
            self._retire_low()
        elif robot.id in self.released and robot.xyz[0] >= self.anchor_xyz()[0]:
            chain = [rb.xyz[0] for rb in self.team.working() if rb.id not in self.released]
            if not chain or robot.xyz[0] >= max(chain) - self.join_m:
                self._end_transit(robot)
        self._top_up("front team short")
        if self.laid >= self.cfg.max_bases:
            return
        yield from self.lay_if_due(robot)

    def lay_if_due(self, lander: Robot) -> Generator[simpy.Event, Any, None]:
        """Lay a base at the chain's end when the trigger says so (in ``lander``'s turn)."""
        cfg = self.cfg
        working = [rb for rb in self.team.working() if rb.id not in self.released]
        if not working:
            return
        front = max(working, key=lambda rb: (rb.xyz[0], -rb.id))
        last_xyz = self.bases[-1][1]
        pts = np.asarray([last_xyz, *(rb.xyz for rb in working)], dtype=float)
        hops: int | None = None
        adj = None
        if cfg.trigger == "hops":
            adj = self.radio(pts)
            hops = chain_hops(adj, 0, 1 + working.index(front))
        if not base_due(cfg.trigger, front.xyz[0], last_xyz[0], hops, cfg.spacing_m, cfg.spacing_hops):
            return
        yield from self._lay(working, front, pts, adj, lander, "due")

    def stall_lay_due(self) -> bool:
        """``lay_when_stalled``: whether the stalled front stands far enough beyond the last base for a base there.

        Once per last base (a base refused at a stall is not tried again until the next one is laid).
        """
        cfg = self.cfg
        if not cfg.lay_when_stalled or self.laid >= cfg.max_bases or self._stall_tried_after == self.last_base():
            return False
        front_x = self.front_x_m()
        return front_x is not None and stall_base_due(front_x, self.bases[-1][1][0], cfg.min_spacing_m)

    def lay_at_stall(self) -> Generator[simpy.Event, Any, None]:
        """The front stalled ``min_spacing_m`` or more beyond the last base: lay the next base at its end."""
        self._stall_tried_after = self.last_base()
        working = [rb for rb in self.team.working() if rb.id not in self.released]
        if not working:
            return
        front = max(working, key=lambda rb: (rb.xyz[0], -rb.id))
        pts = np.asarray([self.bases[-1][1], *(rb.xyz for rb in working)], dtype=float)
        yield from self._lay(working, front, pts, None, front, "stalled")

    def _lay(self, working: list[Robot], front: Robot, pts: npt.NDArray[np.float64],
             adj: npt.NDArray[np.bool_] | None, lander: Robot, why: str) -> Generator[simpy.Event, Any, None]:
        """Lay the next base at the chain's end (``why``: ``due`` by the trigger or the front ``stalled``)."""
        cfg = self.cfg
        last_name, last_xyz = self.bases[-1]
        layer = front
        if cfg.delivery == "carried":
            carriers = [rb for rb in working if rb.id in self.kits]
            if not carriers:
                self._refuse(last_name, "no robot carries a base kit", lander)
                return
            layer = max(carriers, key=lambda rb: (rb.xyz[0], -rb.id))
        site = layer.xyz
        path = chain_path(pts, adj if adj is not None else self.radio(pts), 0, 1 + working.index(layer))
        along = "chain"
        if path is None and self.reserve is not None:
            # the chain is broken (a relay lost): the cable is strung along the floor the team flew over
            path = self.track_way(last_xyz, layer)
            along = "tracks"
        if path is None:
            self._refuse(last_name, "the chain does not reach the last base", lander)
            return
        cable_m = path[0] * (1.0 + cfg.cable_slack_fraction)
        if cfg.delivery == "carried" and cable_m > cfg.cable_reel_m:
            self._refuse(last_name, f"{cable_m:.1f} m of cable needed, the reel holds {cfg.cable_reel_m} m", lander)
            return
        if cfg.lay_duration_s > 0.0:
            yield self.env.timeout(cfg.lay_duration_s)
        energy_wh = layer.draw_energy(cfg.lay_power_w, cfg.lay_duration_s) if layer.alive else 0.0
        if not layer.alive:
            return  # lost while it set the base up: nothing is laid
        if cfg.delivery == "carried":
            layer.mass_kg -= self.kit_kg
            self.kits.discard(layer.id)
        name = f"base{len(self.bases) + 1}"
        self.backbone.add_segment(name, last_name, cable_m, cfg.cable_rate_bps,
                                  cable_m * cfg.cable_latency_s_per_m + cfg.cable_base_latency_s)
        self.mesh.add_node(name, site)
        self.bases.append((name, site))
        self.cable_total_m += cable_m
        powered = {}
        if self.power is not None:
            powered = {"charger_power_w": self.power.base_laid(name, site, self.cable_total_m, self.laid),
                       "cable_total_m": self.cable_total_m}
        freed = [rb for rb in self.team.working()
                 if rb.xyz[0] < site[0] and rb is not layer and rb.id not in self.benched]
        released = sorted(rb.id for rb in freed)
        if self.reserve is not None:
            self.reserve.release(freed)
        else:
            self.released.update(released)
        route = ([last_name if i == 0 else str(working[i - 1].id) for i in path[1][:-1]] + [name]
                 if along == "chain" else [last_name, "tracks", name])
        self.log.emit(self.env.now, "base_laid", layer.id, base=name, at=list(site),
                      depth_m=self.cave.depth_m(site[0], site[1]), previous=last_name, cable_length_m=cable_m,
                      cable_route=route, delivery=cfg.delivery, released=released, duration_s=cfg.lay_duration_s,
                      energy_wh=energy_wh, kit_kg=self.kit_kg if cfg.delivery == "carried" else 0.0,
                      robot_mass_kg=layer.mass_kg, **({"cable_along": along} if self.reserve is not None else {}),
                      **powered, **({"trigger": "stalled"} if why == "stalled" else {}))
        self.refused_after = None
        self.team.check_link("base_laid")
        if self.reserve is not None:
            self.reserve.base_laid()
        self._top_up("base laid")

    def _end_transit(self, robot: Robot) -> None:
        self.released.discard(robot.id)
        self.log.emit(self.env.now, "transit_end", robot.id, at=list(robot.xyz),
                      depth_m=self.cave.depth_m(robot.xyz[0], robot.xyz[1]), base=self.bases[-1][0])

    def _refuse(self, last_name: str, reason: str, lander: Robot) -> None:
        """Log once per last base that a base is due but cannot be laid."""
        if self.refused_after == last_name:
            return
        self.refused_after = last_name
        self.log.emit(self.env.now, "base_refused", lander.id, reason=reason, previous=last_name)

    def _add_waypoint(self, xyz: XYZ) -> None:
        self._bins.setdefault(math.floor(xyz[0] / WAYPOINT_BIN_M), []).append(xyz)


def front_team_size(front_robots: int, trigger: str, spacing_m: float, spacing_hops: int, range_m: float) -> int:
    """The front team's size: ``front_robots``, or (0) the chain across one spacing plus an explorer and a spare.

    ``distance``: ``ceil(spacing_m / range_m) + 2``; ``hops``: ``spacing_hops + 2``.
    """
    if front_robots > 0:
        return front_robots
    if trigger == "hops":
        return spacing_hops + 2
    return math.ceil(spacing_m / range_m) + 2
