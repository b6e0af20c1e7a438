"""``spherex-des budget hops``: how many equal hops the propellant allows (paper Fig. 3)."""

from __future__ import annotations

import argparse
import json
import math
from typing import TYPE_CHECKING, Any

from rich.table import Table

from spherex_des.commands.context import EXIT_OK, Context, bad_input
from spherex_des.units import BODY_GRAVITY_MPS2

if TYPE_CHECKING:
    from spherex_des.physics.hop_budget import HopBudget

#: The keys of one budget, in output order.
KEYS: tuple[str, ...] = ("hops", "total_distance_m", "delta_v_per_hop_mps", "delta_v_total_mps", "flight_time_s",
                         "apex_m")


def add_parser(sub: Any) -> None:
    """Register ``budget hops``."""
    p = sub.add_parser(
        "hops", help="hop count and total distance for repeated equal hops (paper Fig. 3)",
        description="Repeat fuel-optimal hops of one distance on level ground until the propellant is spent. "
                    "With several distances (--distance-m 1,2,5,10,20,50,100) prints one row per distance; "
                    "with --json one object: for one distance the six figures, for several a column "
                    "(list) per figure plus distance_m.")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--body", choices=sorted(BODY_GRAVITY_MPS2), default=None,
                       help="body whose surface gravity to use (default moon)")
    where.add_argument("--gravity-mps2", type=float, default=None, metavar="G", help="gravity, m/s^2")
    p.add_argument("--distance-m", required=True, metavar="D[,D...]", help="hop distance(s), m")
    p.add_argument("--wet-mass-kg", type=float, default=3.0, help="launch mass with propellant, kg (default 3.0)")
    p.add_argument("--propellant-kg", type=float, default=1.0, help="propellant loaded, kg (default 1.0)")
    p.add_argument("--isp-s", type=float, default=350.0, help="specific impulse, s (default 350)")
    p.add_argument("--reserve-kg", type=float, default=0.0, help="propellant kept in reserve, kg (default 0)")
    p.add_argument("--ceiling-m", type=float, default=None, metavar="H",
                   help="ceiling height above the floor, m (default: no ceiling)")
    p.add_argument("--clearance-m", type=float, default=0.4,
                   help="robot height plus margin kept below the ceiling, m (default 0.4)")
    p.add_argument("--json", action="store_true", help="print one JSON object instead of a table")
    p.set_defaults(handler=handle)


def _positive(name: str, value: float | None, allow_zero: bool = False) -> None:
    if value is None:
        return
    ok = math.isfinite(value) and (value >= 0.0 if allow_zero else value > 0.0)
    if not ok:
        raise bad_input(name, f"must be a {'non-negative' if allow_zero else 'positive'} number, got {value}")


def parse_distances(text: str) -> list[float]:
    """``"1,2,5"`` -> ``[1.0, 2.0, 5.0]``; raises a bad-input error naming ``--distance-m``."""
    out: list[float] = []
    for part in text.split(","):
        try:
            value = float(part)
        except ValueError:
            raise bad_input("--distance-m", f"{part.strip()!r} is not a number") from None
        if not (math.isfinite(value) and value > 0.0):
            raise bad_input("--distance-m", f"hop distance must be positive, got {part.strip()}")
        out.append(value)
    return out


def handle(args: argparse.Namespace, ctx: Context) -> int:
    """Compute and print the budget(s)."""
    from spherex_des.physics.hop import InfeasibleHopError  # scipy: imported when the calculator runs
    from spherex_des.physics.hop_budget import hop_budget
    from spherex_des.physics.propulsion import delta_v_available_mps


    distances = parse_distances(args.distance_m)
    for name in ("gravity_mps2", "wet_mass_kg", "propellant_kg", "isp_s", "ceiling_m"):
        _positive("--" + name.replace("_", "-"), getattr(args, name))
    _positive("--reserve-kg", args.reserve_kg, allow_zero=True)
    _positive("--clearance-m", args.clearance_m, allow_zero=True)
    if args.propellant_kg >= args.wet_mass_kg:
        raise bad_input("--propellant-kg", f"propellant ({args.propellant_kg} kg) must be less than the wet mass "
                                           f"({args.wet_mass_kg} kg)")
    if args.reserve_kg > args.propellant_kg:
        raise bad_input("--reserve-kg", f"reserve ({args.reserve_kg} kg) exceeds the propellant "
                                        f"({args.propellant_kg} kg)")
    body = args.body or ("moon" if args.gravity_mps2 is None else None)
    g = BODY_GRAVITY_MPS2[body] if body is not None else float(args.gravity_mps2)
    rows: list[HopBudget] = []
    for d in distances:
        try:
            rows.append(hop_budget(d, g, wet_mass_kg=args.wet_mass_kg, propellant_kg=args.propellant_kg,
                                   isp_s=args.isp_s, reserve_kg=args.reserve_kg, ceiling_m=args.ceiling_m,
                                   clearance_m=args.clearance_m))
        except InfeasibleHopError as exc:
            raise bad_input("--ceiling-m", f"no {d:g} m hop is possible: {exc.reason}") from None
    if args.json:
        if len(rows) == 1:
            obj: dict[str, Any] = rows[0].as_dict()
        else:
            obj = {"distance_m": distances}
            obj.update({key: [row.as_dict()[key] for row in rows] for key in KEYS})
        ctx.out.print(json.dumps(obj), markup=False, highlight=False, soft_wrap=True)
        return EXIT_OK
    dv = delta_v_available_mps(args.wet_mass_kg, args.propellant_kg, args.isp_s, args.reserve_kg)
    where = body if body is not None else "custom gravity"
    ceiling = ("no ceiling" if args.ceiling_m is None
               else f"ceiling {args.ceiling_m:g} m (clearance {args.clearance_m:g} m)")
    table = Table(title=f"Equal hops on level ground: {where}, g = {g:g} m/s², {args.wet_mass_kg:g} kg wet, "
                        f"{args.propellant_kg:g} kg propellant, Isp {args.isp_s:g} s, Δv available {dv:,.1f} m/s, "
                        f"{ceiling}", header_style="bold")
    for col in ("hop distance (m)", "hops", "total distance (m)", "Δv per hop (m/s)", "Δv total (m/s)",
                "flight time (s)", "apex (m)"):
        table.add_column(col, justify="right")
    for d, row in zip(distances, rows, strict=True):
        table.add_row(f"{d:g}", f"{row.hops:,}", f"{row.total_distance_m:,.0f}", f"{row.delta_v_per_hop_mps:.3f}",
                      f"{row.delta_v_total_mps:,.1f}", f"{row.flight_time_s:.2f}", f"{row.apex_m:.3f}")
    ctx.out.print(table)
    return EXIT_OK
