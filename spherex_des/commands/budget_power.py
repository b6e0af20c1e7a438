"""``spherex-des budget power``: the power a relay base's charger gets down the cable's copper pair (closed form)."""

from __future__ import annotations

import argparse
import json
import math
from typing import Any

from spherex_des.commands.context import EXIT_OK, Context, bad_input

#: The scenario whose ``relays.bases`` cable and charger settings the calculator uses by default (it keeps the
#: schema's defaults there; pass a YAML path such as benchmarks/scenarios/deep_tube_bases.yaml for another).
DEFAULT_SCENARIO = "paper_case1"


def add_parser(sub: Any) -> None:
    """Register ``budget power``."""
    p = sub.add_parser(
        "power", help="power delivered to the newest relay base L m of cable from Base 1 (relays.bases.power)",
        description="The copper pair of the relay-base cable is fed at power_feed_v at Base 1; at L m of cable its "
                    "loop resistance is 2 r L and it delivers P = V I - I^2 R at I = min(I_max, V / 2R), at most "
                    "V^2 / 4R.  Prints that, what is left for the charger after the bases' own loads, each robot's "
                    "share and the time to charge a pack (relays.bases.* of the scenario).")
    p.add_argument("--length-m", type=float, required=True, metavar="L", action="append",
                   help="cable from Base 1 to the newest base, m (repeatable: one row per length)")
    p.add_argument("--bases", type=int, default=None, metavar="N",
                   help="relay bases on the line (default: L / spacing_m, rounded up)")
    p.add_argument("--robots", type=int, default=1, metavar="K",
                   help="robots sharing the line's chargers (default 1: one robot alone, the fastest charge; the "
                        "scenario's charge_slots is the most at once, the slowest)")
    p.add_argument("--scenario", default=DEFAULT_SCENARIO,
                   help=f"bundled scenario name or YAML path (default {DEFAULT_SCENARIO})")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a scenario key (relays.bases.power_feed_v=400), repeatable")
    p.add_argument("--json", action="store_true", help="print the rows as a JSON list")
    p.set_defaults(handler=handle)


def power_rows(cfg: Any, lengths_m: list[float], bases: int | None, robots: int, capacity_wh: float,
               survival_w: float, from_wh: float, rechargeable: bool = True) -> list[dict[str, Any]]:
    """One row of figures per cable length (see the command's description); ``from_wh``: the pack's level.

    A primary pack (``rechargeable`` false) takes no charge: its ``charge_time_s`` is ``None`` and
    ``loads_carried`` says whether the robot's share carries its survival loads (its cells then stop draining).
    """
    from spherex_des.relays.cable_power import (
        charge_time_s,
        charger_power_w,
        line_current_a,
        line_power_w,
        loop_resistance_ohm,
        robot_charge_power_w,
    )

    rows = []
    for length in lengths_m:
        n = bases if bases is not None else max(1, math.ceil(length / cfg.spacing_m))
        k = min(robots, cfg.charge_slots)   # the line splits among at most charge_slots robots
        loop = loop_resistance_ohm(length, cfg.power_ohm_per_m)
        current = line_current_a(cfg.power_feed_v, loop, cfg.power_max_current_a)
        charger = charger_power_w(cfg.power_feed_v, length, cfg.power_ohm_per_m, cfg.power_max_current_a, n,
                                  cfg.base_load_w)
        each = robot_charge_power_w(charger, k, cfg.charge_power_w)
        t = charge_time_s(from_wh, capacity_wh, each, survival_w) if rechargeable else math.inf
        rows.append({"length_m": length, "loop_ohm": loop, "current_a": current,
                     "line_power_w": line_power_w(cfg.power_feed_v, length, cfg.power_ohm_per_m,
                                                  cfg.power_max_current_a),
                     "max_power_w": cfg.power_feed_v ** 2 / (4.0 * loop) if loop > 0.0 else None,
                     "bases": n, "charger_power_w": charger, "robots": k, "robots_asked": robots, "robot_power_w": each,
                     "rechargeable": rechargeable, "loads_carried": each >= survival_w,
                     "charge_from_wh": from_wh, "capacity_wh": capacity_wh,
                     "charge_time_s": t if math.isfinite(t) else None})
    return rows


def handle(args: argparse.Namespace, ctx: Context) -> int:
    """Compute and print the budget."""
    from spherex_des.scenario.errors import ScenarioError
    from spherex_des.scenario.loader import load_scenario

    for value in args.length_m:
        if not (math.isfinite(value) and 0.0 < value <= 1e7):
            raise bad_input("--length-m", f"must be a positive number of at most 1e7, got {value}")
    for name in ("bases", "robots"):
        value = getattr(args, name)
        if value is not None and not 1 <= value <= 10_000:
            raise bad_input("--" + name, f"must be between 1 and 10000, got {value}")
    try:
        scenario = load_scenario(args.scenario, args.set)
    except (ScenarioError, FileNotFoundError, OSError) as exc:
        raise bad_input("--scenario", str(exc)) from None
    cfg = scenario.relays.bases
    r = scenario.robots
    rows = power_rows(cfg, args.length_m, args.bases, args.robots, r.battery_capacity_wh, r.survival_power_w,
                      cfg.retire_energy_wh, r.battery_kind == "rechargeable")
    if args.json:
        ctx.out.print(json.dumps(rows), markup=False, highlight=False, soft_wrap=True)
        return EXIT_OK
    ctx.out.print(f"pair             {cfg.power_ohm_per_m:g} ohm/m a conductor, fed at {cfg.power_feed_v:g} V, "
                  f"rated {cfg.power_max_current_a:g} A; {cfg.base_load_w:g} W a base; charger {cfg.charge_power_w:g} "
                  f"W a robot at most", markup=False, highlight=False)
    for row in rows:
        slots = "" if row["robots"] == row["robots_asked"] else " (charge_slots)"
        bases = f"{row['bases']} base{'' if row['bases'] == 1 else 's'}"
        ctx.out.print(f"L {row['length_m']:8.1f} m  R {row['loop_ohm']:8.1f} ohm  I {row['current_a']:.4f} A  "
                      f"line {row['line_power_w']:8.2f} W  charger {row['charger_power_w']:8.2f} W "
                      f"({bases})  {row['robot_power_w']:6.3f} W each of {row['robots']}{slots}  "
                      f"{_charge_text(row, r.survival_power_w)}", markup=False, highlight=False)
    return EXIT_OK


def _charge_text(row: dict[str, Any], survival_w: float) -> str:
    """What a robot's share does for its pack: the time to charge, or why it never charges."""
    t = row["charge_time_s"]
    if t is not None:
        return f"{row['charge_from_wh']:g}->{row['capacity_wh']:g} Wh in {t / 3600.0:.2f} h"
    carried = "carries" if row["loads_carried"] else "does not carry"
    if not row["rechargeable"]:
        return f"primary cells take no charge; the share {carried} the {survival_w:g} W survival loads"
    return f"never charges: the share {carried} the {survival_w:g} W survival loads"
