"""``spherex-des run NAME_OR_PATH``: run a scenario, print its timeline, write a run directory."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from spherex_des.commands.context import EXIT_INTERRUPTED, EXIT_OK, Context, bad_input
from spherex_des.rundir import RunWriter, default_run_dir
from spherex_des.scenario import dump_scenario, load_scenario
from spherex_des.simulation import Simulation
from spherex_des.terminal.summary import summary_table
from spherex_des.terminal.timeline import FILTERS, TimelinePrinter


def add_parser(sub: Any) -> None:
    """Register the subcommand."""
    p = sub.add_parser("run", help="run a scenario, print its timeline, write a run directory")
    p.add_argument("scenario", metavar="NAME_OR_PATH", help="bundled scenario name or YAML file")
    p.add_argument("--seed", type=int, default=None, help="root seed (default: the scenario's seed)")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override a scenario key, e.g. --set robots.count=20 (repeatable)")
    p.add_argument("--out", type=Path, default=None, metavar="DIR",
                   help="run directory (default runs/<scenario>-<seed>-<timestamp>)")
    p.add_argument("--quiet", action="store_true", help="print only the summary table")
    p.add_argument("--timeline", choices=list(FILTERS), default="all",
                   help="which events the timeline shows (default all)")
    p.add_argument("--robot", dest="robots", type=int, action="append", default=[], metavar="ID",
                   help="show only this robot's events in the timeline (repeatable)")
    p.set_defaults(handler=handle)


def handle(args: argparse.Namespace, ctx: Context) -> int:
    """Run and write the run directory; exit 130 (with a partial directory) on Ctrl-C."""
    scenario = load_scenario(args.scenario, args.overrides)
    if args.seed is not None and args.seed < 0:
        raise bad_input("--seed", "seed must be a non-negative integer")
    sim = Simulation(scenario, args.seed)
    run_dir = args.out if args.out is not None else default_run_dir(Path("runs"), scenario.name, sim.seed)
    if run_dir.exists() and not run_dir.is_dir():
        raise bad_input("--out", f"{run_dir} exists and is not a directory")
    try:
        writer = RunWriter(run_dir)
    except OSError as exc:
        raise bad_input("--out", f"cannot create run directory {run_dir}: {exc.strerror}") from None
    writer.write_scenario(dump_scenario(sim.scenario))
    sim.subscribe(writer)
    printer = None
    if not args.quiet and args.timeline != "none":
        printer = TimelinePrinter(ctx.out, FILTERS[args.timeline], args.robots, scenario.mission.max_iterations)
        sim.subscribe(printer)
    try:
        result = sim.run(catch_interrupt=True)
    finally:
        if printer is not None:
            printer.close()
    for snap in result.snapshots:
        writer.write_snapshot(snap)
    writer.finish(result.metrics, result.timeseries, result.partial)
    ctx.out.print(summary_table(result.metrics, run_dir))
    if result.partial:
        ctx.err.print(f"interrupted: partial run written to {run_dir}")
        return EXIT_INTERRUPTED
    return EXIT_OK
