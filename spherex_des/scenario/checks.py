"""Cross-field checks that a single key's type cannot express."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Final

if TYPE_CHECKING:
    from spherex_des.scenario.schema import Scenario

#: Most hop distances the planner tries per direction (``(hop_range_m - min_hop_m) / distance_step_m``): its
#: arrays hold one value per distance; 1e5 is a 1 mm step over a 100 m hop.
MAX_DISTANCE_STEPS: Final = 100_000

#: Most survival bookings a run may log (``robots.count x mission.duration_s / robots.survival_log_interval_s``):
#: each is a record of the event log; 1e7 records are about 1.5 GB of ``events.jsonl``.
MAX_SURVIVAL_RECORDS: Final = 10_000_000

#: Most packets in one data product: a queued message holds one 8-byte float per packet; 2^24 packets are
#: 128 MiB per message.
MAX_PACKETS_PER_MESSAGE: Final = 1 << 24

#: Most memory the packet buffers of one data product per robot may take, B (every robot holds at least its
#: own last scan's product until it leaves).
MAX_PRODUCT_BUFFER_BYTES: Final = 4 << 30

#: Largest generated paper grid that validation builds to check the robots' start positions, cells (the run
#: checks larger ones, and every lava tube, whose floor depends on the seed, as it builds the cave).
MAX_START_CHECK_CELLS: Final = 20_000_000


def semantic_issues(s: Scenario) -> list[tuple[str, str]]:
    """Return ``(key path, message)`` for every inconsistency between keys.

    Values that are valid one by one but make the mission impossible are reported here with an
    explanation, so that a run never hangs on them.
    """
    out: list[tuple[str, str]] = []
    r, c = s.robots, s.cave
    if r.propellant_kg >= r.wet_mass_kg:
        out.append(("robots.propellant_kg",
                    f"propellant ({r.propellant_kg} kg) must be less than the wet mass ({r.wet_mass_kg} kg)"))
    if r.propellant_reserve_kg > r.propellant_kg:
        out.append(("robots.propellant_reserve_kg",
                    f"reserve ({r.propellant_reserve_kg} kg) exceeds the propellant loaded ({r.propellant_kg} kg)"))
    if r.hop_range_m < c.resolution_m:
        out.append(("robots.hop_range_m",
                    f"hop range {r.hop_range_m} m is smaller than one grid cell "
                    f"(cave.resolution_m = {c.resolution_m} m)"))
    if s.planner.min_hop_m > r.hop_range_m:
        out.append(("planner.min_hop_m",
                    f"shortest hop {s.planner.min_hop_m} m exceeds robots.hop_range_m ({r.hop_range_m} m)"))
    if c.min_width_m > c.max_width_m:
        out.append(("cave.min_width_m", f"min width {c.min_width_m} m exceeds max width {c.max_width_m} m"))
    if c.rubble_min_radius_m > c.rubble_max_radius_m:
        out.append(("cave.rubble_min_radius_m",
                    f"min rubble radius {c.rubble_min_radius_m} m exceeds max {c.rubble_max_radius_m} m"))
    cells = (c.length_m / c.resolution_m) * (c.width_m / c.resolution_m)
    if cells > 200e6 and c.generator != "map_file":
        out.append(("cave.resolution_m",
                    f"{c.length_m} x {c.width_m} m at {c.resolution_m} m is {cells:.3g} cells; the limit is 2e8"))
    if c.generator != "map_file" and 2 * r.radius_m >= (c.min_width_m if c.generator == "lava_tube" else c.width_m):
        out.append(("robots.radius_m", "no robot fits through the tube: its diameter exceeds the tube width "
                    "(cave.width_m / cave.min_width_m)"))
    elif c.generator != "map_file" and 2 * (r.radius_m + s.planner.clearance_m) >= (
            c.max_width_m if c.generator == "lava_tube" else c.width_m):
        out.append(("planner.clearance_m", f"a robot of radius {r.radius_m} m kept {s.planner.clearance_m} m from "
                    "rock has no landing spot in the tube (cave.width_m / cave.max_width_m)"))
    ex, ey = c.entrance_xy_m
    if c.generator == "map_file":
        out.extend(_map_file_issues(s))
    elif not (0.0 <= ex <= c.length_m and 0.0 <= ey <= c.width_m):
        out.append(("cave.entrance_xy_m", f"entrance ({ex}, {ey}) lies outside the {c.length_m} x {c.width_m} m map"))
    if c.min_ceiling_height_m is not None and c.min_ceiling_height_m > c.ceiling_height_m:
        out.append(("cave.min_ceiling_height_m", f"lowest ceiling {c.min_ceiling_height_m} m exceeds the ceiling "
                    f"height {c.ceiling_height_m} m"))
    if c.ceiling_height_m < 2 * r.radius_m:
        out.append(("cave.ceiling_height_m", f"a {2 * r.radius_m} m robot does not fit under a "
                    f"{c.ceiling_height_m} m ceiling"))
    if c.map_yaml and c.generator != "map_file":
        out.append(("cave.map_yaml", f"a map file is given but cave.generator is {c.generator!r} (use map_file)"))
    if r.vision_radius_m < c.resolution_m:
        out.append(("robots.vision_radius_m", f"vision radius {r.vision_radius_m} m is smaller than one grid cell "
                    f"(cave.resolution_m = {c.resolution_m} m)"))
    out.extend(_size_issues(s))
    out.extend(_start_issues(s))
    out.extend(_fault_issues(s))
    out.extend(_swarm_return_issues(s))
    out.extend(_relay_issues(s))
    return out


def _size_issues(s: Scenario) -> list[tuple[str, str]]:
    """Values valid one by one whose product would take unbounded time or memory in a run."""
    out: list[tuple[str, str]] = []
    r, p, c, m = s.robots, s.planner, s.comms, s.mission
    steps = (r.hop_range_m - min(p.min_hop_m, r.hop_range_m)) / p.distance_step_m
    if steps > MAX_DISTANCE_STEPS:
        out.append(("planner.distance_step_m",
                    f"a {p.distance_step_m} m step over a {r.hop_range_m} m hop range is {steps:.3g} distances per "
                    f"direction; the limit is {MAX_DISTANCE_STEPS:g} (a coarser step or a shorter range)"))
    bookings = r.count * m.duration_s / r.survival_log_interval_s
    if bookings > MAX_SURVIVAL_RECORDS:
        out.append(("robots.survival_log_interval_s",
                    f"{r.count} robots booking every {r.survival_log_interval_s} s for {m.duration_s} s log "
                    f"{bookings:.3g} records; the limit is {MAX_SURVIVAL_RECORDS:g} (a longer interval)"))
    packets = math.ceil(8 * c.data_product_bytes / c.packet_bits)
    if packets > MAX_PACKETS_PER_MESSAGE:
        out.append(("comms.data_product_bytes",
                    f"{c.data_product_bytes} B in {c.packet_bits}-bit packets is {packets} packets per message; the "
                    f"limit is {MAX_PACKETS_PER_MESSAGE} (larger packets or a smaller product)"))
    elif r.count * packets * 8 > MAX_PRODUCT_BUFFER_BYTES:
        out.append(("comms.data_product_bytes",
                    f"one {c.data_product_bytes} B product per robot takes {r.count * packets * 8 / 2**30:.3g} GiB "
                    f"of packet buffers ({r.count} robots x {packets} packets x 8 B); the limit is "
                    f"{MAX_PRODUCT_BUFFER_BYTES / 2**30:g} GiB"))
    return out


def _start_issues(s: Scenario) -> list[tuple[str, str]]:
    """The robots' start grid: they must not overlap and (paper grids) must fit on the floor."""
    r, c = s.robots, s.cave
    if r.start_spacing_m < 2.0 * r.radius_m:
        return [("robots.start_spacing_m", f"robots {2.0 * r.radius_m} m wide on a {r.start_spacing_m} m start "
                 "grid would overlap (robots.radius_m)")]
    if c.generator != "paper_grid" or (c.length_m / c.resolution_m) * (c.width_m / c.resolution_m) > \
            MAX_START_CHECK_CELLS:
        return []
    import numpy as np

    from spherex_des.cave.generators.paper_grid import paper_grid
    from spherex_des.cave.start import start_positions

    try:   # the grid is fixed by the scenario (no draw from the stream)
        start_positions(paper_grid(c, np.random.default_rng(0)), r.count, r.start_spacing_m, r.radius_m)
    except ValueError as exc:
        return [("robots.start_spacing_m", f"{exc} (robots.count = {r.count}, robots.start_spacing_m = "
                 f"{r.start_spacing_m} m)")]
    return []


def _fault_issues(s: Scenario) -> list[tuple[str, str]]:
    """Cross-field checks of the ``faults`` list: timing, keys of the kind, robot ids (from the kind's registry
    entry, :data:`spherex_des.fault_kinds.FAULT_SPECS`)."""
    from spherex_des.fault_kinds import TIMING_KEYS, spec_of

    out: list[tuple[str, str]] = []
    count = s.robots.count
    for i, fault in enumerate(s.faults):
        spec = spec_of(fault.kind)
        # a key counts as given when it differs from its default (a resolved scenario lists every key)
        given = {k for k in fault.model_fields_set - {"kind"}
                 if getattr(fault, k) != type(fault).model_fields[k].default}
        timing = given & set(TIMING_KEYS)
        if len(timing) != 1:
            out.append((f"faults.{i}", f"{fault.kind}: give exactly one of {', '.join(TIMING_KEYS)} "
                        f"(got {', '.join(sorted(timing)) or 'none'})"))
        for key in sorted(timing - spec.timing):
            how = "per hop" if key == "rate_per_hop" else f"by {key}"
            use = " or ".join(k for k in TIMING_KEYS if k in spec.timing)
            out.append((f"faults.{i}.{key}", f"{fault.kind} cannot be triggered {how}; use {use}"))
        for key in sorted(given - timing - spec.keys):
            out.append((f"faults.{i}.{key}", f"{key} does not apply to a {fault.kind} fault"))
        if spec.scope == "robot" and "t_s" in timing and fault.robot is None:
            out.append((f"faults.{i}.robot", f"a scheduled {fault.kind} needs the robot it strikes"))
        if fault.robot is not None and fault.robot > count:
            out.append((f"faults.{i}.robot", f"robot {fault.robot} does not exist (robots.count = {count})"))
        if spec.scope == "mirror" and not s.relays.enabled:
            out.append((f"faults.{i}.kind", f"{fault.kind} needs the mirror trail (relays.enabled)"))
    return out


def _relay_issues(s: Scenario) -> list[tuple[str, str]]:
    """Cross-field checks of the ``relays`` section."""
    out: list[tuple[str, str]] = []
    rl, c = s.relays, s.cave
    load_kg = rl.mirrors_per_robot * rl.mirror_mass_kg
    if load_kg > rl.payload_bay_kg + 1e-12:
        out.append(("relays.mirrors_per_robot",
                    f"{rl.mirrors_per_robot} mirrors of {rl.mirror_mass_kg} kg weigh {load_kg:.3g} kg; the payload bay "
                    f"carries {rl.payload_bay_kg} kg (relays.payload_bay_kg)"))
    out.extend(_base_issues(s, load_kg))
    if rl.enabled and rl.mirrors_per_robot == 0:
        out.append(("relays.mirrors_per_robot", "relays are enabled but no robot carries a mirror"))
    sched = rl.sun_schedule
    if not sched:
        out.append(("relays.sun_schedule", "the sun schedule needs at least one point"))
    else:
        if sched[0].t_s != 0.0:
            out.append(("relays.sun_schedule.0.t_s", f"the schedule must start at t = 0 s, not {sched[0].t_s} s"))
        for i in range(1, len(sched)):
            if sched[i].t_s <= sched[i - 1].t_s:
                out.append((f"relays.sun_schedule.{i}.t_s",
                            f"times must increase: {sched[i].t_s} s follows {sched[i - 1].t_s} s"))
        if rl.sun_period_s > 0.0 and sched[-1].t_s >= rl.sun_period_s:
            out.append(("relays.sun_period_s",
                        f"period {rl.sun_period_s} s must exceed the last schedule time {sched[-1].t_s} s"))
    if rl.target_depth_m is not None and rl.target_depth_m > c.length_m:
        out.append(("relays.target_depth_m",
                    f"target depth {rl.target_depth_m} m exceeds the map length {c.length_m} m"))
    if rl.mount_height_m > c.ceiling_height_m:
        out.append(("relays.mount_height_m",
                    f"mirrors at {rl.mount_height_m} m would stand above the {c.ceiling_height_m} m ceiling"))
    return out


def _map_file_issues(s: Scenario) -> list[tuple[str, str]]:
    """Load the ``map_file`` map once to report bad files at validation time."""
    from pathlib import Path

    from spherex_des.cave.map_import import MapFileError, load_ros_map

    c = s.cave
    if not c.map_yaml:
        return [("cave.map_yaml", "generator map_file needs cave.map_yaml (the map_server YAML file)")]
    ex, ey = c.entrance_xy_m
    try:
        cave = load_ros_map(Path(c.map_yaml), c.ceiling_height_m, (ex, ey), c.skylight_depth_m)
    except MapFileError as exc:
        return [("cave.map_yaml", str(exc))]
    if c.map_sha256:
        from spherex_des.cave.map_import import map_digest

        try:
            digest = map_digest(Path(c.map_yaml))
        except MapFileError as exc:
            return [("cave.map_yaml", str(exc))]
        if digest != c.map_sha256:
            return [("cave.map_sha256", f"the map {c.map_yaml} has SHA-256 {digest}, not the pinned "
                     f"{c.map_sha256} (the map changed; set cave.map_sha256= to drop the pin)")]
    from spherex_des.cave.start import start_positions

    r = s.robots
    try:
        start_positions(cave, r.count, r.start_spacing_m, r.radius_m)
    except ValueError as exc:
        return [("robots.count", f"{exc} (robots.start_spacing_m = {r.start_spacing_m} m, map {c.map_yaml})")]
    return []


def _swarm_return_issues(s: Scenario) -> list[tuple[str, str]]:
    """A return setting that the chosen ``planner.swarm_return`` would silently ignore.

    A key at its default is not reported: resolved scenarios (``scenario.yaml`` of a run) list every key.
    """
    p = s.planner
    defaults = type(p).model_fields
    out: list[tuple[str, str]] = []
    for key, policy in (("upload_buffer_bytes", "buffer"), ("upload_every_iterations", "schedule")):
        if p.swarm_return != policy and getattr(p, key) != defaults[key].default:
            out.append((f"planner.{key}", f"planner.{key} is used only by planner.swarm_return: {policy} "
                        f"(it is {p.swarm_return!r}); set swarm_return: {policy} or remove the key"))
    return out



def _base_issues(s: Scenario, mirrors_kg: float) -> list[tuple[str, str]]:
    """Cross-field checks of ``relays.bases`` (``mirrors_kg``: the mirrors each robot carries, kg)."""
    out: list[tuple[str, str]] = []
    b = s.relays.bases
    if not b.enabled:
        return out
    if s.planner.mode != "connected":
        out.append(("relays.bases.enabled", "relay bases need planner.mode: connected (the chain ends at a base)"))
    if b.delivery == "carried":
        kit_kg = b.kit_kg
        if mirrors_kg + kit_kg > s.relays.payload_bay_kg + 1e-12:
            out.append(("relays.bases.base_mass_kg",
                        f"a base kit of {kit_kg:.3g} kg (base_mass_kg + cable_reel_m x the cable's kg/m, the "
                        f"copper pair's included with power: cable) and "
                        f"{mirrors_kg:.3g} kg of mirrors exceed the payload bay's {s.relays.payload_bay_kg} kg "
                        f"(relays.payload_bay_kg)"))
        if b.trigger == "distance" and b.cable_reel_m < b.spacing_m:
            out.append(("relays.bases.cable_reel_m",
                        f"a reel of {b.cable_reel_m} m cannot reach a base {b.spacing_m} m on "
                        f"(relays.bases.spacing_m)"))
    if b.reserve_follow and b.strategy != "reserve":
        out.append(("relays.bases.reserve_follow", "a reserve that follows the bases needs strategy: reserve"))
    if b.power == "cable" and b.strategy != "reserve":
        out.append(("relays.bases.power", "the bases' chargers serve parked robots: power: cable needs strategy: "
                                          "reserve"))
    return out
