"""build_world(): the only wiring code. Hands each part only what it needs."""

from __future__ import annotations

from collections.abc import Hashable
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from spherex_des.agents.context import RunContext
from spherex_des.agents.faults import FaultInjector
from spherex_des.agents.mirrors import MirrorTrail, trail_from_scenario
from spherex_des.agents.mission import NOTHING_TO_START, MissionControl, Startable
from spherex_des.agents.navigator import Navigator, planner_limits
from spherex_des.agents.pose_source import PoseSource
from spherex_des.agents.relay_bases import NO_BASES, NoBases, RelayBases
from spherex_des.agents.robot import Robot
from spherex_des.agents.snapshots import Snapshots
from spherex_des.agents.team import Team
from spherex_des.agents.trail_hooks import NO_TRAIL, TrailHooks
from spherex_des.agents.turn_cycle import TurnCycle
from spherex_des.cave.generators import build_cave
from spherex_des.cave.grid import CaveMap
from spherex_des.cave.known import KnownMap
from spherex_des.cave.start import start_positions
from spherex_des.comms.radio.tx_power import RadioDraw, RadioPower
from spherex_des.comms.transport import Mesh
from spherex_des.comms.transport.cable import Backbone
from spherex_des.comms.transport.mesh import radio_power_for
from spherex_des.counting_env import CountingEnvironment
from spherex_des.events import EventLog
from spherex_des.planning.connectivity import Adjacency, BudgetModel, OpticalAdjacency, disk_model, disk_rock_model
from spherex_des.planning.localization import RelativeLocalizer
from spherex_des.rng import RandomStreams
from spherex_des.scenario.errors import Issue, ScenarioError
from spherex_des.scenario.schema import Scenario


@dataclass
class World:
    """Everything a run is made of."""

    env: CountingEnvironment
    scenario: Scenario
    streams: RandomStreams
    log: EventLog
    cave: CaveMap
    known: KnownMap
    mesh: Mesh
    team: Team
    mission: MissionControl
    faults: FaultInjector
    snapshots: Snapshots
    mirrors: MirrorTrail | None = None
    bases: RelayBases | NoBases = NO_BASES


def build_world(scenario: Scenario, seed: int, log: EventLog) -> World:
    """Wire a scenario into a runnable world.

    Parameters
    ----------
    scenario : Scenario
        Validated scenario.
    seed : int
        Root seed of the run's :class:`RandomStreams`.
    log : EventLog
        The event log every component writes to.
    """
    streams = RandomStreams(seed)
    env = CountingEnvironment()
    cave = build_cave(scenario.cave, streams["terrain"])
    known = KnownMap(cave)
    ex, ey = cave.entrance_xy_m
    base1 = (ex, ey, 0.0)
    base0 = (ex, ey, cave.skylight_depth_m)
    robots_by_node: dict[Hashable, Robot] = {}

    def draw_radio_energy(node: Hashable, draw: RadioDraw) -> float:
        """A sender's radio energy (its power and duration from the mesh's :class:`RadioPower`), Wh; 0 for bases."""
        robot = robots_by_node.get(node)
        return robot.draw_energy(draw.power_w, draw.duration_s, "radio_tx") if robot and robot.alive else 0.0

    def draw_receive_energy(node: Hashable, draw: RadioDraw) -> float:
        """A receiver's radio energy, Wh; 0 for bases."""
        robot = robots_by_node.get(node)
        return robot.draw_energy(draw.power_w, draw.duration_s, "radio_rx") if robot and robot.alive else 0.0

    fixed = (("base0", "base1"),) if scenario.comms.skylight_link else ()
    # relay bases: their cables end at Base 1, and the mesh delivers at any of them (merged into Base 0)
    backbone = Backbone(env, log, "base0", "base1") if scenario.relays.bases.enabled else None
    mesh = Mesh(env, log, scenario.comms, fixed, draw_radio_energy, cave, streams["comms"],
                draw_rx_energy=draw_receive_energy, backbone=backbone, radio_power=radio_power_of(scenario))
    mesh.add_node("base0", base0)
    mesh.add_node("base1", base1)
    ctx = RunContext(env, log, scenario, cave, known, mesh, streams)
    # the planner checks connectivity with the same link model as the mesh
    comms = scenario.comms
    radio: Adjacency
    if comms.link_model == "disk" and comms.rock_model == "none":
        radio = disk_model(comms.range_m)  # the same links, without the budget tables
    elif comms.link_model == "disk" and comms.rock_model == "block":
        radio = disk_rock_model(comms.range_m, cave)  # the same links, without the budget tables
    else:
        radio = BudgetModel(comms, cave)
    p = scenario.planner
    localizer = RelativeLocalizer(streams["localization"], p.localization_range_sigma_m,
                                  p.localization_bearing_sigma_rad, p.localization_heading_sigma_rad)
    localizer.place("base1", base1[0], base1[1])
    r = scenario.robots
    limits = planner_limits(scenario)
    poses = PoseSource(localizer, p.position_source)
    in_transit: set[int] = set()  # robots released by a relay base (the brigade and the bases share it)
    try:   # a seeded cave (lava_tube) is known only now: its floor may not hold the start grid
        starts = start_positions(cave, r.count, r.start_spacing_m, r.radius_m)
    except ValueError as exc:
        raise ScenarioError([Issue(scenario.name, "robots.start_spacing_m", f"{exc} (robots.count = {r.count}, "
                                   f"robots.start_spacing_m = {r.start_spacing_m} m, {scenario.cave.generator} cave "
                                   f"of this seed)")]) from None
    benched: set[int] = set()  # robots out of the front team (relays.bases.strategy: reserve)
    team = Team(ctx, starts, base1, limits, poses, in_transit, benched)
    for robot in team.robots:
        robots_by_node[robot.id] = robot  # the mesh's energy callbacks book on the robot
        localizer.place(robot.id, robot.xyz[0], robot.xyz[1], chain=1)  # surveyed by Base 1 at deployment
    snapshots = Snapshots(ctx, team, localizer, scenario.mission.snapshot_iterations)
    log.subscribe(snapshots)
    mirrors: MirrorTrail | None = None
    trail: TrailHooks = NO_TRAIL
    beam: Startable = NOTHING_TO_START
    adjacency: Adjacency = radio
    if scenario.relays.enabled:
        optical = scenario.relays.optical_rate_bps > 0.0
        mirrors = trail = beam = trail_from_scenario(
            env, log, cave, scenario.relays, scenario.body.name, r.count, r.battery_capacity_wh, streams["relays"],
            scenario.mission.duration_s, team.positions, localizer, [mesh.refresh_topology] if optical else [])
        mirrors.packet_bits = scenario.comms.packet_bits
        if optical:
            adjacency = optical_adjacency(mirrors, mesh, team, radio, poses)
    bases: RelayBases | NoBases = NO_BASES
    if backbone is not None:
        bases = RelayBases(ctx, team, backbone, radio, base1, limits, in_transit, benched)
        team.reinforce = bases.reinforce
    navigator = Navigator(ctx, team, base1, adjacency, localizer, limits, snapshots, poses,
                          bases if isinstance(bases, RelayBases) else None)
    faults = FaultInjector(ctx, team, mirrors)
    cycles = [TurnCycle(ctx, robot, team, navigator, trail, faults, bases) for robot in team.robots]
    mission = MissionControl(ctx, team, cycles, trail, beam, faults, seed, bases)
    return World(env, scenario, streams, log, cave, known, mesh, team, mission, faults, snapshots, mirrors, bases)


def radio_power_of(scenario: Scenario) -> RadioPower:
    """The robots' radio power draws and the energy model that charges them (``comms.tx_energy_model``)."""
    relays = scenario.relays
    optical_w = (relays.optical_tx_power_w / relays.optical_tx_efficiency if relays.optical_energy == "terminal"
                 else None)
    return radio_power_for(scenario.comms, scenario.robots, optical_w)


def optical_adjacency(trail: MirrorTrail, mesh: Mesh, team: Team, radio: Adjacency,
                      poses: PoseSource) -> OpticalAdjacency:
    """Let the mirror trail carry optical links: the mesh routes over them, the planner counts them.

    The mover is recognised by the position the planner has it at (``poses``); mirrors stand where they were
    laid (their true positions).
    """
    mesh.optical = trail.optical_links
    mesh.refresh_topology()

    def reach(points: npt.NDArray[np.float64], mover: npt.NDArray[np.float64] | None) -> npt.NDArray[np.bool_]:
        if mover is None:
            return trail.optical_reach(points)
        at = (float(mover[0]), float(mover[1]), float(mover[2]))
        robot = next((rb for rb in team.robots if rb.alive and poses.planning_xyz(rb) == at), None)
        can_lay = robot is not None and trail.can_extend(robot.id, at)
        return trail.optical_reach(points, at, can_lay)

    return OpticalAdjacency(radio, reach)


def node_positions(world: World) -> dict[str, list[float]]:
    """Current positions of all mesh nodes (for snapshots), m."""
    return {str(k): [float(v) for v in np.asarray(xyz)] for k, xyz in world.mesh.positions.items()}
