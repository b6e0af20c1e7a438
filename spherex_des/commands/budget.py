"""``spherex-des budget hops|link|optical|power|transfer``: closed-form what-if calculators.

Each calculator lives in its own module and is listed in :data:`CALCULATORS`; it registers a
sub-parser with ``add_parser(subparsers)`` that sets ``handler``.
"""

from __future__ import annotations

from typing import Any

from spherex_des.commands import budget_hops, budget_link, budget_optical, budget_power, budget_transfer

CALCULATORS: list[Any] = [budget_hops, budget_link, budget_optical, budget_power, budget_transfer]


def add_parser(sub: Any) -> None:
    """Register ``budget`` and its calculators."""
    p = sub.add_parser("budget", help="closed-form calculators (hops, link, optical, power, transfer)")
    calc = p.add_subparsers(dest="calculator", required=True, metavar="{" + ",".join(
        ["hops", "link", "optical", "power", "transfer"]) + "}")
    for module in CALCULATORS:
        module.add_parser(calc)
