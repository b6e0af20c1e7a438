"""The chargers of powered relay bases (``relays.bases.power: cable``) and a parked robot's charging session.

Base 1 stands on the pit floor below the skylight, fed from the surface: its charger gives every robot parked
within ``charge_reach_m`` of it ``charge_power_w`` (surface power is not the limit).  The cable's copper pair
runs on from base to base; every relay base has a charger on it.  The line delivers
:func:`~spherex_des.relays.cable_power.charger_power_w` at the newest base's cable length (every load counted
as if at the far end, where the line loses the most) and that is split evenly between every robot on any
relay base's charger, each at most ``charge_power_w``.

A session (:func:`charge_session`) is a SimPy generator a parked robot yields from while it waits for a call:
the charger carries its survival loads (up to the power it gets) and a rechargeable pack takes what is left,
``P - P_survival``, until it is full (:func:`~spherex_des.relays.cable_power.charge_time_s`); a primary pack
takes nothing (its cells only stop draining).  The session is re-rated whenever the power each robot gets
changes (a robot joins or leaves a line charger), and ends at the call, when the charger is switched off or at
the mission's end.  It is booked as one ``recharge`` record: time, power, energy into the pack and energy the
loads took from the base.
"""

from __future__ import annotations

import math
from collections.abc import Generator
from typing import Any

import simpy

from spherex_des.agents.robot import Robot
from spherex_des.events.log import EventLog
from spherex_des.relays.cable_power import charge_time_s, charger_power_w, robot_charge_power_w
from spherex_des.scenario.relay_bases import RelayBases as RelayBasesCfg

XYZ = tuple[float, float, float]
#: A pack within this of its capacity counts as full, Wh.
FULL_WH = 1e-9


class Charger:
    """A pool of charging power: Base 1's, or the line's (shared by every relay base's charger).

    Parameters
    ----------
    env : simpy.Environment
        The run's clock.
    name, xyz : str, tuple of float
        The base's name and position, m (the line's: the newest base's).
    total_w : float or None
        Power for all the robots on it, W (``None``: surface power, each robot gets ``each_max_w``).
    slots : int or None
        Most robots on it at once (``None``: no limit).
    each_max_w : float
        Most power one robot takes, W.
    """

    def __init__(self, env: simpy.Environment, name: str, xyz: XYZ, total_w: float | None, slots: int | None,
                 each_max_w: float) -> None:
        self.env = env
        self.name = name
        self.xyz = xyz
        self.total_w = total_w
        self.slots = slots
        self.each_max_w = each_max_w
        self.on: set[int] = set()
        self.powered = True
        self.changed = env.event()
        self.off = env.event()

    def power_each_w(self, robots: int | None = None) -> float:
        """Power each robot on the charger gets with ``robots`` on it (default: those on it now), W."""
        if not self.powered:
            return 0.0
        if self.total_w is None:
            return self.each_max_w
        n = max(1, len(self.on) if robots is None else robots)
        return robot_charge_power_w(self.total_w, n, self.each_max_w)

    def has_room(self) -> bool:
        """Whether one more robot fits on it."""
        return self.powered and (self.slots is None or len(self.on) < self.slots)

    def join(self, robot_id: int) -> None:
        """Put ``robot_id`` on the charger (the others are re-rated if their share changes)."""
        before = self.power_each_w()
        self.on.add(robot_id)
        self._changed(before)

    def leave(self, robot_id: int) -> None:
        """Take ``robot_id`` off the charger."""
        if robot_id not in self.on:
            return
        before = self.power_each_w()
        self.on.discard(robot_id)
        self._changed(before)

    def switch_off(self) -> None:
        """The charger is off: every session on it ends."""
        if self.powered:
            self.powered = False
            self.off.succeed()

    def set_total(self, total_w: float) -> None:
        """The pool now has ``total_w`` (a longer line), W: the sessions are re-rated if their share changes."""
        before = self.power_each_w()
        self.total_w = total_w
        self._changed(before)

    def _changed(self, before_w: float) -> None:
        if self.power_each_w() != before_w:
            ev, self.changed = self.changed, self.env.event()
            ev.succeed()


class BasePower:
    """The powered bases of a run: Base 1's surface charger and the line charger of the newest relay base.

    Parameters
    ----------
    env : simpy.Environment
        The run's clock.
    log : EventLog
        The run's event log (``recharge`` records).
    cfg : RelayBases
        ``relays.bases`` (``power: cable``).
    base1_xyz : tuple of float
        Base 1 position, m.
    """

    def __init__(self, env: simpy.Environment, log: EventLog, cfg: RelayBasesCfg, base1_xyz: XYZ) -> None:
        self.env = env
        self.log = log
        self.cfg = cfg
        self.base1 = Charger(env, "base1", base1_xyz, None, None, cfg.charge_power_w)
        #: the line's pool, shared by the chargers of every relay base (``None`` before the first)
        self.line: Charger | None = None
        #: the relay bases with a charger on the line: (name, position, m)
        self.relay_bases: list[tuple[str, XYZ]] = []
        #: the robots in a charging session now
        self.sessions: dict[int, Session] = {}

    def base_laid(self, name: str, xyz: XYZ, cable_total_m: float, bases: int) -> float:
        """A relay base was laid ``cable_total_m`` of cable from Base 1 (the ``bases``-th): its charger joins the
        line, whose power is now what it delivers that far.  Return that power, W."""
        c = self.cfg
        total = charger_power_w(c.power_feed_v, cable_total_m, c.power_ohm_per_m, c.power_max_current_a, bases,
                                c.base_load_w)
        self.relay_bases.append((name, xyz))
        if self.line is None:
            self.line = Charger(self.env, "line", xyz, total, c.charge_slots, c.charge_power_w)
        else:
            self.line.xyz = xyz
            self.line.set_total(total)
        return total

    def charger_near(self, xyz: XYZ) -> tuple[Charger, str] | None:
        """The charger with room of a base within ``charge_reach_m`` of ``xyz`` (in the plane), and the base."""
        reach = self.cfg.charge_reach_m
        if self.line is not None and self.line.has_room():
            for name, at in reversed(self.relay_bases):
                if math.hypot(xyz[0] - at[0], xyz[1] - at[1]) <= reach:
                    return self.line, name
        b1 = self.base1
        if math.hypot(xyz[0] - b1.xyz[0], xyz[1] - b1.xyz[1]) <= reach:
            return b1, b1.name
        return None

    def charge_session(self, robot: Robot, charger: Charger, base: str, until: simpy.Event
                       ) -> Generator[simpy.Event, Any, None]:
        """``robot`` on ``charger`` (at ``base``) until ``until`` fires (see the module)."""
        battery = robot.battery
        load_w = battery.survival_power_w
        charger.join(robot.id)
        session = self.sessions[robot.id] = Session(charger, base, self.env.now)
        try:
            while robot.alive and not until.triggered and charger.powered:
                power_w = charger.power_each_w()
                battery.supply_loads(power_w)
                level = robot.energy_wh
                full = robot.capacity_wh - level <= FULL_WH
                pack_w = power_w - load_w if robot.rechargeable and not full else 0.0
                session.segment(self.env.now, power_w, max(0.0, pack_w), min(power_w, load_w))
                wait_s = math.inf if pack_w <= 0.0 else charge_time_s(level, robot.capacity_wh, power_w, load_w)
                events = [until, charger.changed, charger.off]
                if math.isfinite(wait_s):
                    events.append(self.env.timeout(wait_s))
                yield self.env.any_of(events)
                if self.sessions.get(robot.id) is not session:
                    return   # closed at the mission's end
                session.accrue(robot, self.env.now)
        finally:
            if self.sessions.get(robot.id) is session:
                self.close(robot)

    def close(self, robot: Robot) -> None:
        """End ``robot``'s session (if any): the loads back on the cells, the ``recharge`` record."""
        session = self.sessions.pop(robot.id, None)
        if session is None:
            return
        session.charger.leave(robot.id)
        if robot.alive:
            robot.battery.supply_loads(0.0)
        self.log.emit(self.env.now, "recharge", robot.id, at=list(robot.xyz),
                      duration_s=self.env.now - session.start_s, power_w=session.power_w,
                      recharged_wh=session.pack_wh, energy_left_wh=robot.energy_wh, base=session.base,
                      loads_wh=session.loads_wh, source="surface" if session.charger is self.base1 else "cable")

    def settle(self, robots: list[Robot]) -> None:
        """At the mission's end: book what every open session has put in so far, and close it."""
        for rid in sorted(self.sessions):
            robot = robots[rid - 1]
            self.sessions[rid].accrue(robot, self.env.now)
            self.close(robot)


class Session:
    """One robot's charging session: its charger, the segment under way at one rating, and the energy so far.

    Parameters
    ----------
    charger : Charger
        The charger the robot is on.
    base : str
        The base it is at.
    start_s : float
        When the session began, s.
    """

    def __init__(self, charger: Charger, base: str, start_s: float) -> None:
        self.charger = charger
        self.base = base
        self.start_s = start_s
        self.seg_s = start_s
        self.power_w = self.pack_w = self.loads_w = 0.0
        self.pack_wh = self.loads_wh = 0.0

    def segment(self, now_s: float, power_w: float, pack_w: float, loads_w: float) -> None:
        """A segment at one rating begins at ``now_s``: power to the robot, into its pack, to its loads, W."""
        self.seg_s, self.power_w, self.pack_w, self.loads_w = now_s, power_w, pack_w, loads_w

    def accrue(self, robot: Robot, now_s: float) -> None:
        """Book the segment up to ``now_s``: ``pack_w dt`` into the pack (what fits), ``loads_w dt`` to the loads."""
        dt = now_s - self.seg_s
        self.seg_s = now_s
        if dt <= 0.0 or not robot.alive:
            return
        if self.pack_w > 0.0:
            self.pack_wh += robot.charge(self.pack_w * dt / 3600.0)
        self.loads_wh += self.loads_w * dt / 3600.0
