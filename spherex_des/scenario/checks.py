"""Cross-field checks that a single key's type cannot express."""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from spherex_des.scenario.schema import Scenario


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
                    f"hop range {r.hop_range_m} m is smaller than one grid cell ({c.resolution_m} m)"))
    if s.planner.min_hop_m > r.hop_range_m:
        out.append(("planner.min_hop_m", f"shortest hop {s.planner.min_hop_m} m exceeds hop range {r.hop_range_m} m"))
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
        out.append(("robots.radius_m", "no robot fits through the tube: its diameter exceeds the tube width"))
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
        out.append(("robots.vision_radius_m", "vision radius is smaller than one grid cell"))
    for i, fault in enumerate(s.faults):
        if fault.robot > r.count:
            out.append((f"faults.{i}.robot", f"robot {fault.robot} does not exist (robots.count = {r.count})"))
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
        load_ros_map(Path(c.map_yaml), c.ceiling_height_m, (ex, ey), c.skylight_depth_m)
    except MapFileError as exc:
        return [("cave.map_yaml", str(exc))]
    return []
