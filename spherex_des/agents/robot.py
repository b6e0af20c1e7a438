"""A SphereX robot: the hop -> scan -> plan -> transmit cycle as a SimPy process."""

from __future__ import annotations

from collections.abc import Generator
from typing import TYPE_CHECKING, Any

import numpy as np
import simpy

from spherex_des.cave.sensing import scan as sense
from spherex_des.physics.hop import optimal_level_hop
from spherex_des.physics.propulsion import propellant_for_impulses
from spherex_des.planning.hop_planner import HopPlan
from spherex_des.units import j_to_wh

if TYPE_CHECKING:
    from spherex_des.agents.team import Team


class Robot:
    """One exploring robot.

    The robot owns its consumables (propellant, battery energy) and its position; the team
    decides when it may hop (one robot at a time) and the planner where.

    Parameters
    ----------
    team : Team
        The team it belongs to (map, mesh, log, turn-taking).
    robot_id : int
        Id, 1..N.
    xyz : tuple of float
        Start position, m.
    """

    def __init__(self, team: Team, robot_id: int, xyz: tuple[float, float, float]) -> None:
        cfg = team.scenario.robots
        self.team = team
        self.env = team.env
        self.id = robot_id
        self.xyz = xyz
        self.mass_kg = cfg.wet_mass_kg
        self.propellant_kg = cfg.propellant_kg
        self.energy_wh = cfg.battery_wh
        self.alive = True
        self.can_hop = True
        self.proc: simpy.Process | None = None

    # -- consumables --------------------------------------------------------------------------
    def draw_energy(self, power_w: float, duration_s: float) -> float:
        """Draw ``power_w`` for ``duration_s`` from the battery; return the energy used, Wh."""
        energy_wh = j_to_wh(power_w * duration_s)
        if energy_wh >= self.energy_wh and self.alive:
            used = self.energy_wh
            self.energy_wh = 0.0
            self.team.log.emit(self.env.now, "battery_exhausted", self.id, energy_left_wh=0.0)
            self.fail("battery exhausted", emit=True)
            return used
        self.energy_wh -= energy_wh
        return energy_wh

    def fail(self, cause: str, emit: bool = True) -> None:
        """Stop working: no more hops, scans or relaying. The robot stays where it is."""
        if not self.alive:
            return
        self.alive = False
        if emit:
            self.team.log.emit(self.env.now, "robot_lost", self.id, cause=cause)
        self.team.mesh.remove_node(self.id, cause)
        self.team.robot_stopped(self)
        if self.proc is not None and self.proc.is_alive and self.env.active_process is not self.proc:
            self.proc.interrupt(cause)

    # -- activities ---------------------------------------------------------------------------
    def explore(self) -> Generator[simpy.Event, Any, None]:
        """The robot's life: scan where it landed, then take hop turns until exploration ends."""
        try:
            yield from self.scan()
            while self.alive and not self.team.exploration_over:
                with self.team.turn.request() as turn:
                    yield turn
                    if self.team.exploration_over or not self.alive:
                        break
                    moved = yield from self.take_turn()
                self.team.turn_done(self, moved)
        except simpy.Interrupt:
            return

    def take_turn(self) -> Generator[simpy.Event, Any, bool]:
        """Plan one hop and, if one is found, fly it and scan; return whether the robot moved."""
        cfg = self.team.scenario.robots
        yield self.env.timeout(cfg.plan_duration_s)
        if not self.can_hop:
            return False
        returning = self.team.returning
        if returning:
            back = self.team.plan_return(self)
            if back is None:  # linked to the base already: wait for the group's upload
                if self.team.all_linked_to_base():
                    yield self.team.mesh.drained()
                    self.team.check_upload_done()
                return False
            plan: HopPlan | str = back
        else:
            plan = self.team.plan_for(self)
        if isinstance(plan, str):
            self.team.log.emit(self.env.now, "no_hop", self.id, reason=plan)
            return False
        start = self.xyz
        flown = yield from self.hop(plan)
        if not flown:
            return False
        self.team.localize(self, start)
        self.team.landed(self, returning)
        if not returning:  # the trail back is known ground: no new scan
            yield from self.scan()
        return True

    def hop(self, plan: HopPlan) -> Generator[simpy.Event, Any, bool]:
        """Fly a planned ballistic hop (two impulses); return whether it was flown."""
        cfg = self.team.scenario.robots
        g = self.team.scenario.body.g_mps2
        traj = optimal_level_hop(plan.distance_m, g)
        burn = propellant_for_impulses(self.mass_kg, (traj.launch_speed_mps, traj.landing_speed_mps), cfg.isp_s)
        if self.propellant_kg - burn < cfg.propellant_reserve_kg:
            self.can_hop = False
            self.team.log.emit(self.env.now, "propellant_exhausted", self.id, propellant_left_kg=self.propellant_kg)
            return False
        start = self.xyz
        target = (plan.target_xy_m[0], plan.target_xy_m[1], start[2])
        yield self.env.timeout(traj.flight_time_s)
        energy_wh = self.draw_energy(cfg.avionics_power_w, traj.flight_time_s)
        self.propellant_kg -= burn
        self.mass_kg -= burn
        self.xyz = target
        self.team.mesh.move_node(self.id, target)
        self.team.log.emit(
            self.env.now, "hop", self.id,
            **{"from": list(start), "to": list(target)},
            distance_m=traj.distance_m, flight_time_s=traj.flight_time_s, delta_v_mps=traj.delta_v_mps,
            propellant_kg=burn, propellant_left_kg=self.propellant_kg,
            depth_m=self.team.cave.depth_m(target[0], target[1]), apex_m=traj.apex_m, energy_wh=energy_wh,
        )
        return self.alive

    def scan(self) -> Generator[simpy.Event, Any, None]:
        """Scan the surroundings, update the team's map and send the data product home."""
        cfg = self.team.scenario.robots
        yield self.env.timeout(cfg.scan_duration_s)
        energy_wh = self.draw_energy(cfg.scan_power_w, cfg.scan_duration_s)
        if not self.alive:
            return
        known = self.team.known
        new = sense(known, self.xyz[0], self.xyz[1], cfg.vision_radius_m, self.team.scenario.cave.sensing_model)
        self.team.log.emit(self.env.now, "scan", self.id, at=list(self.xyz), new_cells=new,
                           explored_m2=known.explored_area_m2, coverage=known.coverage, energy_wh=energy_wh)
        self.team.mesh.send(self.id, "base0", self.team.scenario.comms.data_product_bytes)

    def position_array(self) -> np.ndarray:
        """Position as a float array, m."""
        return np.asarray(self.xyz, dtype=float)
