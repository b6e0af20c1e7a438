"""``spherex-des list``: the bundled scenarios with their descriptions."""

from __future__ import annotations

import argparse
from typing import Any

from rich.table import Table

from spherex_des.commands.context import EXIT_OK, Context
from spherex_des.scenario import ScenarioError, bundled_names
from spherex_des.scenario.loader import resolve_path
from spherex_des.scenario.yamlio import parse_yaml


def add_parser(sub: Any) -> None:
    """Register the subcommand."""
    p = sub.add_parser("list", help="list the bundled scenarios")
    p.set_defaults(handler=handle)


def _description(name: str) -> str:
    try:
        data, _ = parse_yaml(resolve_path(name).read_bytes(), name)
        return str(data.get("description", "")) if isinstance(data, dict) else ""
    except ScenarioError:
        return "(invalid file)"


def handle(args: argparse.Namespace, ctx: Context) -> int:
    """Print the table."""
    table = Table(show_header=True, header_style="bold")
    table.add_column("scenario")
    table.add_column("description")
    for name in bundled_names():
        table.add_row(name, _description(name))
    ctx.out.print(table)
    return EXIT_OK
