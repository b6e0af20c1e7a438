"""The reserve of a relay-base team (``relays.bases.strategy: reserve``): parked robots called forward.

Only the front team explores and relays.  Every other robot is *benched*: it hands on the data it holds,
parks where it stands (no hops, no scans, off the mesh: its radio off but for a wake-up timer) and waits to
be called.  A called robot answers at its next wake-up, then goes to the front in one transit leg over the
mapped floor (:mod:`~spherex_des.planning.transit_leg`: rolled where the floor allows, hopped where it steps),
comes back on the mesh there and explores with the front team.

- :meth:`Reserve.sit_out` is a benched robot's life until it is back in the front team (a generator the
  robot's turn cycle yields from): :meth:`hand_on`, park, wait for the call, :meth:`transit`.
- :meth:`Reserve.call` picks the robots to call: the deepest parked robots that can afford the leg.
- The wake-up timer is a closed form: a robot parked at ``t_p`` listens for ``reserve_listen_s`` at
  ``t_p + k W`` (``W = reserve_wake_interval_s``); a call at ``t_c`` is heard at the first of them at or
  after ``t_c``.  The listening windows are booked (``reserve_listen``) when the robot wakes to a call and,
  for a robot still parked, at the mission's end (:meth:`settle`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Generator, Sequence
from typing import Any, Protocol

import numpy as np
import simpy

from spherex_des.agents.base_power import BasePower
from spherex_des.agents.context import RunContext
from spherex_des.agents.robot import Robot
from spherex_des.physics.hop import InfeasibleHopError
from spherex_des.planning.hop_planner import PlannerLimits
from spherex_des.planning.transit_leg import LegCost, clear_end, leg_cost, transit_route

XYZ = tuple[float, float, float]


class Front(Protocol):
    """What the reserve reads of the relay bases: the team, the waypoints, where the front and the last base are."""

    @property
    def robots(self) -> Sequence[Robot]:
        """Every robot, 1..N."""

    def front_x_m(self) -> float | None:
        """Depth (x) of the foremost robot of the front team, m (``None``: no front team)."""

    def goal_x_m(self) -> float | None:
        """Where a robot called forward goes (x), m (``None``: no front team)."""

    def way_forward(self, robot: Robot, goal_x_m: float) -> list[XYZ]:
        """The way along the team's flown tracks from where ``robot`` stands towards ``goal_x_m``, m (start first)."""

    def moved(self, robot: Robot, via: Sequence[XYZ] = ()) -> None:
        """Book ``robot``'s move to where it stands through ``via`` (m), as flown tracks."""

    def last_base(self) -> str:
        """Name of the last base laid."""

    def anchor_xyz(self) -> XYZ:
        """Position of the last base laid, m."""

    def check_link(self, cause: str) -> None:
        """Recompute which working robots are cut off."""

    @property
    def laid(self) -> int:
        """Relay bases laid so far."""

    def base_sites(self) -> Sequence[XYZ]:
        """Where every base stands, Base 1 first, m."""


def wake_time_s(parked_s: float, called_s: float, interval_s: float) -> tuple[float, int]:
    """When a robot parked at ``parked_s`` hears a call made at ``called_s`` (s), and its wake-ups till then.

    It wakes at ``parked_s + k interval_s`` (k = 1, 2, ...); the first of them at or after the call is heard.
    """
    k = max(1, math.ceil((called_s - parked_s) / interval_s - 1e-12))
    return parked_s + k * interval_s, k


class Reserve:
    """The benched robots of a run and their calls (see the module docstring).

    Parameters
    ----------
    ctx : RunContext
        The run's clock, log, scenario, maps and mesh.
    front : Front
        The relay bases (the front team, the waypoints, the last base).
    limits : PlannerLimits
        The planner's limits a leg keeps to (hop range, footprint, separation).
    benched : set of int
        The benched robots (parked, handing on, or in transit), kept here; the team and the brigade read it.
    released : set of int
        The robots outside the front team (the brigade does not count them as cut off); a benched robot is in it.
    """

    def __init__(self, ctx: RunContext, front: Front, limits: PlannerLimits, benched: set[int],
                 released: set[int], power: BasePower | None = None) -> None:
        self.env = ctx.env
        self.log = ctx.log
        self.mesh = ctx.mesh
        self.cave = ctx.cave
        self.known = ctx.known
        self.scenario = ctx.scenario
        self.cfg = ctx.scenario.relays.bases
        self.front = front
        self.limits = limits
        self.benched = benched
        self.released = released
        self.join_m = ctx.scenario.comms.range_m
        #: when each parked robot parked (its wake-up timer's phase), s
        self.parked_at: dict[int, float] = {}
        #: wake-ups already booked of each parked robot
        self.booked_wakes: dict[int, int] = {}
        self.calls: dict[int, simpy.Event] = {}
        self.called: set[int] = set()
        self.arrived = ctx.env.event()
        self.batch_of: dict[int, simpy.Event] = {}
        #: where each robot in transit will stand, m (the next legs end clear of them)
        self.claimed: dict[int, XYZ] = {}
        #: robots a call found unable to reach the front (never called again)
        self.stranded: set[int] = set()
        #: the chargers of the powered bases (``power: cable``), else ``None``
        self.power = power
        #: ``reserve_follow``: robots bound for the newest base (moving up to it or parked next to it)
        self.depot: set[int] = set()
        #: robots woken to move up to the newest base, and robots to go there when they next park
        self.following: set[int] = set()
        self.to_depot: set[int] = set()
        #: parked robots told at the end of exploration to hand in what they hold, and when all have
        self.handing_in: set[int] = set()
        self.handed_in: simpy.Event | None = None

    # -- the bench --------------------------------------------------------------------------------
    def bench(self, robots: Sequence[Robot]) -> None:
        """Take ``robots`` out of the front team (their turn cycles then :meth:`sit_out`)."""
        for rb in robots:
            self.benched.add(rb.id)
            self.released.add(rb.id)

    def front_team(self) -> list[Robot]:
        """The working robots of the front team."""
        return [rb for rb in self.front.robots if rb.alive and rb.id not in self.benched]

    def in_transit(self) -> bool:
        """Whether a called robot is still on its way."""
        return bool(self.called)

    def callable(self) -> list[Robot]:
        """Benched robots that may be called: alive, not called yet, able to hop; deepest first (ties: lower id)."""
        out = [self.front.robots[i - 1] for i in sorted(self.benched - self.called - self.stranded
                                                                 - self.following)]
        low = self.cfg.retire_energy_wh if self.cfg.reserve_follow else -math.inf   # those charge first
        out = [rb for rb in out if rb.alive and rb.can_hop and not rb.stuck and rb.energy_wh > low]
        return sorted(out, key=lambda rb: (-rb.xyz[0], rb.id))

    def call(self, count: int, why: str) -> int:
        """Call up to ``count`` robots forward, nearest to the front first; return how many were called."""
        front_x = self.front.front_x_m()
        n = 0
        for rb in self.callable():
            if n >= count:
                break
            if front_x is not None and not self._affords(rb, front_x):
                continue
            self.called.add(rb.id)
            self.depot.discard(rb.id)
            self.log.emit(self.env.now, "reserve_called", rb.id, at=list(rb.xyz), reason=why,
                          front_x_m=front_x, energy_left_wh=rb.energy_wh, propellant_left_kg=rb.propellant_kg)
            ev = self.calls.get(rb.id)
            if ev is not None and not ev.triggered:
                ev.succeed()
            n += 1
        if n:
            self.refill()
        return n

    def _affords(self, rb: Robot, front_x_m: float) -> bool:
        """Whether ``rb``'s battery covers rolling to the front with a third to spare (winding, the survival draw)."""
        return self._affords_roll(rb, max(0.0, front_x_m - rb.xyz[0]))

    def _affords_roll(self, rb: Robot, dist_m: float) -> bool:
        """Whether ``rb``'s battery covers rolling ``dist_m`` with a third to spare (winding, the survival draw)."""
        r = self.scenario.robots
        roll_s = dist_m / r.roll_speed_mps
        need = (r.roll_power_w + r.survival_power_w) * roll_s / 3600.0
        return rb.energy_wh > 4.0 / 3.0 * need

    # -- a benched robot's life -----------------------------------------------------------------------
    def release(self, robots: Sequence[Robot]) -> None:
        """Bench the robots a new base frees: they stand as a chain until none of them holds data, then park."""
        if not robots:
            return
        self.bench(robots)
        if self.cfg.reserve_follow:
            self.to_depot.update(rb.id for rb in robots)
        batch = self.env.event()
        for rb in robots:
            self.batch_of[rb.id] = batch
        self.env.process(self.hand_on([rb.id for rb in robots], batch))

    def leapfrog(self, robot: Robot) -> None:
        """Send a robot of the front team the chain can do without to the front (it hands its data on first)."""
        self.called.add(robot.id)
        self.log.emit(self.env.now, "reserve_called", robot.id, at=list(robot.xyz), reason="leapfrog",
                      front_x_m=self.front.front_x_m(), energy_left_wh=robot.energy_wh,
                      propellant_left_kg=robot.propellant_kg)
        self.release([robot])

    def retire(self, robot: Robot) -> None:
        """Send a front-team robot low on energy back to the newest base to charge (it hands its data on first)."""
        self.log.emit(self.env.now, "reserve_called", robot.id, at=list(robot.xyz), reason="retire to charge",
                      front_x_m=self.front.front_x_m(), energy_left_wh=robot.energy_wh,
                      propellant_left_kg=robot.propellant_kg)
        self.release([robot])

    # -- the reserve that follows the bases (``reserve_follow``) ----------------------------------------
    def base_laid(self) -> None:
        """A base was laid: the depot is now next to it; parked robots are woken to move up to it."""
        self.depot = set()
        self.refill()

    def refill(self) -> None:
        """Wake parked robots, deepest first, to move up to the newest base until its depot is full."""
        if not self.cfg.reserve_follow or self.front.laid == 0:
            return
        base = self.front.anchor_xyz()
        self.depot = {rid for rid in self.depot if self.front.robots[rid - 1].alive}
        for rb in self.callable():
            if len(self.depot) >= self.cfg.depot_robots:
                return
            rid = rb.id
            if rid not in self.parked_at or rid in self.depot or rid in self.following or self._near(rb, base):
                continue
            if not self._affords(rb, base[0]):
                continue
            self.depot.add(rid)
            self.following.add(rid)
            ev = self.calls.get(rid)
            if ev is not None and not ev.triggered:
                ev.succeed()

    def _near(self, robot: Robot, xyz: XYZ) -> bool:
        return math.hypot(robot.xyz[0] - xyz[0], robot.xyz[1] - xyz[1]) <= self.cfg.charge_reach_m

    def _goes_to_depot(self, robot: Robot) -> bool:
        """Whether ``robot``, about to park, first moves up to the newest base (``reserve_follow``)."""
        rid = robot.id
        if rid in self.following:
            return True
        if rid not in self.to_depot:
            return False
        self.to_depot.discard(rid)
        base = self.front.anchor_xyz()
        if self.front.laid == 0 or self._near(robot, base):
            return False
        if not (robot.alive and robot.can_hop and not robot.stuck and self._affords(robot, base[0])):
            return False
        self.following.add(rid)
        return True

    def move_up(self, robot: Robot, reason: str = "depot",
                base: XYZ | None = None) -> Generator[simpy.Event, Any, None]:
        """One transit leg to ``base`` (the newest base by default), ending clear of the others (``transit`` with
        ``reason``)."""
        base = base if base is not None else self.front.anchor_xyz()
        start = robot.xyz
        route = transit_route(self.known, self.front.way_forward(robot, base[0]), self.limits)
        bodies = np.asarray([*(rb.xyz for rb in self.front.robots if rb is not robot),
                             *(xyz for rid, xyz in self.claimed.items() if rid != robot.id)], dtype=float)
        route = clear_end(self.known, route, start, bodies, self.limits)
        try:
            yield from self._go(robot, start, route, reason)
        finally:
            self.following.discard(robot.id)

    def wait_parked(self, robot: Robot, call: simpy.Event) -> Generator[simpy.Event, Any, None]:
        """Wait for ``call``; on a powered base's charger (``power: cable``) while it lasts."""
        while not call.triggered and robot.alive:
            near = self.power.charger_near(robot.xyz) if self.power is not None else None
            if near is None or self.power is None:
                yield call
                return
            yield from self.power.charge_session(robot, near[0], near[1], call)

    def hand_on(self, ids: list[int], batch: simpy.Event) -> Generator[simpy.Event, Any, None]:
        """Wait until no robot of ``ids`` holds data (at most ``handoff_timeout_s``), then fire ``batch``."""
        waited = 0.0
        while waited < self.cfg.handoff_timeout_s and any(self._holds_data(i) for i in ids):
            step = min(self.cfg.handoff_poll_s, self.cfg.handoff_timeout_s - waited)
            yield self.env.timeout(step)
            waited += step
        batch.succeed()

    def sit_out(self, robot: Robot) -> Generator[simpy.Event, Any, None]:
        """A benched robot's life until it is back in the front team: hand on, park, wait for a call, transit.

        A robot the call finds unable to reach the front (no route over the mapped floor, or not propellant
        enough for the steps it must hop) parks again and is not called again.
        """
        try:
            yield from self._sit_out(robot)
        finally:
            if robot.id in self.handing_in:   # lost before it could hand in: the drain waits no more for it
                self._back_on_air(robot)
            if not robot.alive and robot.id in self.called:   # lost on its way: the front waits no more for it
                self.called.discard(robot.id)
                self._fire_arrival()

    def _sit_out(self, robot: Robot) -> Generator[simpy.Event, Any, None]:
        rid = robot.id
        batch = self.batch_of.pop(rid, None)
        if batch is not None:
            yield batch   # the released robots stand as a chain until their data has left them
        while True:
            on_mesh = rid in self.mesh.node_positions()
            held = self._held_bytes(rid) if on_mesh else 0
            if on_mesh and not held:
                self.mesh.remove_node(rid, "parked")
                on_mesh = False
                self.log.emit(self.env.now, "radio_off", rid, held_bytes=0, on_mesh=False)
            elif on_mesh and rid not in self.mesh.silent_nodes():
                self.mesh.set_radio(rid, False, False)   # what it still holds waits with it
                self.log.emit(self.env.now, "radio_off", rid, held_bytes=held, on_mesh=True)
            if rid not in self.called:
                if self.handed_in is not None:   # parking after exploration ended
                    if self._holds_data(rid):   # hand in what it holds, park no more
                        self.handing_in.add(rid)
                        yield from self._hand_in(robot)
                        return
                    if rid in self.handing_in:   # its data left it on the way
                        self._done_handing_in(rid)
                if self.cfg.reserve_follow and self._goes_to_depot(robot):
                    yield from self.move_up(robot)
                    if not robot.alive:
                        return
                    if self.handed_in is not None and (rid in self.handing_in or self._holds_data(rid)):
                        self.handing_in.add(rid)   # exploration ended on its way up: hand in at the newest base
                        self._back_on_air(robot)
                        return
                self.parked_at[rid] = self.env.now
                self.booked_wakes[rid] = 0
                self.log.emit(self.env.now, "parked", rid, at=list(robot.xyz), held_bytes=held,
                              base=self.front.last_base())
                ev = self.calls[rid] = self.env.event()
                yield from self.wait_parked(robot, ev)
                wake_s, wakes = wake_time_s(self.parked_at[rid], self.env.now, self.cfg.reserve_wake_interval_s)
                if wake_s > self.env.now:
                    yield self.env.timeout(wake_s - self.env.now)
                self._book_listening(robot, wakes)
                del self.parked_at[rid]
                self.calls.pop(rid, None)
                if rid in self.handing_in:   # exploration is over: hand in what it holds
                    yield from self._hand_in(robot)
                    return
                if not robot.alive:
                    return
                if rid in self.following:   # woken to move up to the newest base, not called forward
                    continue
            try:
                joined = yield from self.transit(robot, on_mesh)
            finally:
                self.called.discard(rid)
                self._fire_arrival()
            if joined == "joined" or not robot.alive:
                if rid in self.handing_in:   # back on the air in the front team (or lost)
                    self._done_handing_in(rid)
                return
            if joined == "no leg":
                self.stranded.add(rid)

    def hand_in(self) -> simpy.Event | None:
        """Exploration is over: tell every parked robot that holds data to hand it in.

        Each hears it at its next wake-up (:func:`wake_time_s`) and books its listening windows; one farther
        than half a radio range from the nearest base rolls to it if it can afford it (one transit leg,
        ``reason: hand_in``); then it switches its radio on where it stands (``radio_on``), so the drain
        carries on what it holds (every base is a delivery point). Returns an event that fires once every
        robot told is back on the air (or lost), or ``None`` when none holds data.
        """
        told = [rid for rid in sorted(self.calls) if self._holds_data(rid)]
        moving = self.called | self.following   # on their way to the front, or up to the newest base
        on_way = [rid for rid in sorted(moving) if rid not in self.calls and self._holds_data(rid)]
        if not told and not on_way:
            return None
        self.handing_in = set(told) | set(on_way)   # a robot on its way joins the front or hands in where it parks
        self.handed_in = self.env.event()
        for rid in told:
            call = self.calls[rid]
            if not call.triggered:
                call.succeed()
        return self.handed_in

    def _hand_in(self, robot: Robot) -> Generator[simpy.Event, Any, None]:
        """``robot``, told by :meth:`hand_in`: to the nearest base if it is not next to it, then back on the air."""
        x, y = robot.xyz[0], robot.xyz[1]
        base = min(self.front.base_sites(), key=lambda b: (math.hypot(b[0] - x, b[1] - y), b[0]))
        far_m = math.hypot(base[0] - x, base[1] - y)
        if robot.alive and not robot.stuck and far_m > self.join_m / 2 and self._affords_roll(robot, far_m):
            yield from self.move_up(robot, "hand_in", base)
        self._back_on_air(robot)

    def _back_on_air(self, robot: Robot) -> None:
        """``robot`` switches its radio on where it stands, if alive; the last one told fires the event."""
        rid = robot.id
        if robot.alive:
            if rid in self.mesh.node_positions():
                self.mesh.move_node(rid, robot.xyz)
                self.mesh.set_radio(rid, True, True)
            else:
                self.mesh.add_node(rid, robot.xyz)
            self.log.emit(self.env.now, "radio_on", rid, held_bytes=self._held_bytes(rid))
        self._done_handing_in(rid)

    def _done_handing_in(self, rid: int) -> None:
        """``rid`` has handed in (or is lost); the last robot told fires :attr:`handed_in`."""
        self.handing_in.discard(rid)
        if not self.handing_in and self.handed_in is not None and not self.handed_in.triggered:
            self.handed_in.succeed()

    def _holds_data(self, rid: int) -> bool:
        return any(rid in msg.present for msg in self.mesh.in_flight_messages().values())

    def _held_bytes(self, rid: int) -> int:
        """Bytes of the messages some of whose packets ``rid`` holds, B."""
        return sum(msg.size_bytes for msg in self.mesh.in_flight_messages().values() if rid in msg.present)

    def _book_listening(self, robot: Robot, wakes: int) -> None:
        new = wakes - self.booked_wakes.get(robot.id, 0)
        if new <= 0 or not robot.alive:
            return
        self.booked_wakes[robot.id] = wakes
        duration = new * self.cfg.reserve_listen_s
        energy = robot.draw_state("radio_rx", duration)
        self.log.emit(self.env.now, "reserve_listen", robot.id, wakeups=new, duration_s=duration, energy_wh=energy)

    def settle(self) -> None:
        """Book the listening windows of every robot still parked (call at the mission's end)."""
        for rid in sorted(self.parked_at):
            robot = self.front.robots[rid - 1]
            if not robot.alive:
                continue
            wakes = int((self.env.now - self.parked_at[rid]) // self.cfg.reserve_wake_interval_s)
            self._book_listening(robot, wakes)
        if self.power is not None:
            self.power.settle(list(self.front.robots))

    def _fire_arrival(self) -> None:
        ev, self.arrived = self.arrived, self.env.event()
        ev.succeed()

    def _price(self, robot: Robot, start: XYZ, route: list[XYZ]) -> tuple[list[XYZ], LegCost | None]:
        """``route`` and its cost (:func:`leg_cost`), or ``([], None)`` when a hop is infeasible or the propellant
        would fall below the reserve."""
        r = self.scenario.robots
        hop_of: Callable[[XYZ, XYZ], Any] = robot.hop_trajectory
        try:
            cost = leg_cost(start, route, robot.mass_kg, roll_speed_mps=r.roll_speed_mps, roll_power_w=r.roll_power_w,
                            roll_max_step_m=r.roll_max_step_m, attitude_time_s=r.attitude_time_s,
                            reaction_wheel_power_w=r.reaction_wheel_power_w, avionics_power_w=r.avionics_power_w,
                            isp_s=r.isp_s, hop_of=hop_of)
        except InfeasibleHopError as exc:
            self.log.emit(self.env.now, "hop_refused", robot.id, reason=exc.reason, target=list(start),
                          **{"from": list(start)})
            return [], None
        if robot.propellant_kg - cost.propellant_kg < r.propellant_reserve_kg:
            return [], None
        return route, cost

    def _leg(self, robot: Robot, start: XYZ, route: list[XYZ], cost: LegCost,
             **extra: Any) -> Generator[simpy.Event, Any, bool]:
        """Go along ``route`` in one SimPy timeout of ``cost.duration_s``; draw and burn what it costs; book the
        ``transit`` record.  Return whether the robot is still alive."""
        r = self.scenario.robots
        robot.moving = True
        self.claimed[robot.id] = route[-1]
        try:
            yield self.env.timeout(cost.duration_s)
        finally:
            robot.moving = False
            self.claimed.pop(robot.id, None)
        split = {"roll": robot.draw_energy(r.roll_power_w, cost.roll_s, "roll"),
                 "reaction_wheels": robot.draw_energy(r.reaction_wheel_power_w, cost.attitude_s,
                                                      "reaction_wheels"),
                 "avionics": robot.draw_energy(r.avionics_power_w, cost.flight_s, "avionics")}
        if not robot.alive:
            return False
        robot.propellant_kg -= cost.propellant_kg
        robot.mass_kg -= cost.propellant_kg
        robot.xyz = route[-1]
        self.front.moved(robot, route[:-1])
        self.log.emit(self.env.now, "transit", robot.id, **{"from": list(start), "to": list(robot.xyz)},
                      steps=len(route), roll_m=cost.roll_m, hops=cost.hops, hop_m=cost.hop_m,
                      duration_s=cost.duration_s, propellant_kg=cost.propellant_kg,
                      propellant_left_kg=robot.propellant_kg, energy_wh=sum(split.values()),
                      energy_split_wh=split, depth_m=self.cave.depth_m(robot.xyz[0], robot.xyz[1]), **extra)
        return True

    def _go(self, robot: Robot, start: XYZ, route: list[XYZ], reason: str) -> Generator[simpy.Event, Any, None]:
        """A leg that ends parked (a move up to the newest base): priced, then gone (nothing if infeasible)."""
        route, cost = self._price(robot, start, route)
        if route and cost is not None:
            moved = yield from self._leg(robot, start, route, cost, reason=reason)
            if moved:
                robot.arrive()

    def transit(self, robot: Robot, on_mesh: bool) -> Generator[simpy.Event, Any, str]:
        """Go to the front in one leg over the mapped floor, come back on the mesh and rejoin the front team.

        Return ``"joined"``; ``"no leg"`` for a robot whose leg would end farther than two radio ranges behind
        the front (it stays benched and is not called again); ``"behind"`` for one whose leg ended behind the
        last base, laid while it was on its way (it parks there, back in the reserve).
        """
        goal = self.front.goal_x_m()
        start = robot.xyz
        route: list[XYZ] = []
        if goal is not None:
            route = transit_route(self.known, self.front.way_forward(robot, goal), self.limits)
            bodies = np.asarray([*(rb.xyz for rb in self.front.robots if rb is not robot),
                                 *(xyz for rid, xyz in self.claimed.items() if rid != robot.id)], dtype=float)
            route = clear_end(self.known, route, start, bodies, self.limits)
        route, cost = self._price(robot, start, route)
        end_x = route[-1][0] if route else start[0]
        if goal is not None and end_x < goal - 1.5 * self.join_m:
            self.log.emit(self.env.now, "no_hop", robot.id, reason="no transit leg to the front")
            return "no leg"
        if route and cost is not None:
            moved = yield from self._leg(robot, start, route, cost)
            if not moved:
                return "lost"
            robot.arrive()
            if robot.xyz[0] < self.front.anchor_xyz()[0]:
                return "behind"
        if on_mesh:
            self.mesh.move_node(robot.id, robot.xyz)
            self.mesh.set_radio(robot.id, True, True)
        else:
            self.mesh.add_node(robot.id, robot.xyz)
        self.benched.discard(robot.id)
        self.released.discard(robot.id)
        self.log.emit(self.env.now, "transit_end", robot.id, at=list(robot.xyz),
                      depth_m=self.cave.depth_m(robot.xyz[0], robot.xyz[1]), base=self.front.last_base())
        self.front.check_link("transit_end")
        return "joined"
