"""The ``spherex-des`` command line: the only place argv is handled.

Exit codes: 0 success, 1 internal error, 2 bad input, 130 interrupted (Ctrl-C).
"""

from __future__ import annotations

import argparse
import sys
import traceback
from collections.abc import Sequence
from pathlib import Path

from rich.console import Console

from spherex_des import __version__
from spherex_des.scenario import ScenarioError, bundled_names, dump_scenario, load_scenario
from spherex_des.scenario.loader import resolve_path
from spherex_des.scenario.yamlio import parse_yaml

EXIT_OK, EXIT_INTERNAL, EXIT_BAD_INPUT, EXIT_INTERRUPTED = 0, 1, 2, 130


class _Parser(argparse.ArgumentParser):
    """argparse that exits with code 2 and a one-line hint (its default) but never a traceback."""


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``spherex-des``."""
    from spherex_des.terminal.timeline import FILTERS

    parser = _Parser(prog="spherex-des", description="SphereX lava-tube exploration simulator")
    parser.add_argument("--version", action="version", version=f"spherex-des {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    run = sub.add_parser("run", help="run a scenario, print its timeline, write a run directory")
    run.add_argument("scenario", metavar="NAME_OR_PATH", help="bundled scenario name or YAML file")
    run.add_argument("--seed", type=int, default=None, help="root seed (default: the scenario's seed)")
    run.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                     help="override a scenario key, e.g. --set robots.count=20 (repeatable)")
    run.add_argument("--out", type=Path, default=None, metavar="DIR",
                     help="run directory (default runs/<scenario>-<seed>-<timestamp>)")
    run.add_argument("--quiet", action="store_true", help="print only the summary table")
    run.add_argument("--timeline", choices=sorted(FILTERS), default="all",
                     help="which events the timeline shows (default all)")
    run.add_argument("--robot", dest="robots", type=int, action="append", default=[], metavar="ID",
                     help="show only this robot's events in the timeline (repeatable)")

    val = sub.add_parser("validate", help="check a scenario file: 'ok' or every error")
    val.add_argument("scenario", metavar="NAME_OR_PATH")
    val.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE")

    sub.add_parser("list", help="list the bundled scenarios")
    return parser


def _description(name: str) -> str:
    try:
        data, _ = parse_yaml(resolve_path(name).read_bytes(), name)
        return str(data.get("description", "")) if isinstance(data, dict) else ""
    except ScenarioError:
        return "(invalid file)"


def cmd_list(console: Console) -> int:
    """Print bundled scenarios with their descriptions."""
    from rich.table import Table

    table = Table(show_header=True, header_style="bold")
    table.add_column("scenario")
    table.add_column("description")
    for name in bundled_names():
        table.add_row(name, _description(name))
    console.print(table)
    return EXIT_OK


def cmd_validate(args: argparse.Namespace, out: Console) -> int:
    """Validate a scenario; print ``ok``."""
    load_scenario(args.scenario, args.overrides)
    out.print("ok")
    return EXIT_OK


def cmd_run(args: argparse.Namespace, out: Console, err: Console) -> int:
    """Run a scenario and write its run directory."""
    from spherex_des.rundir import RunWriter, default_run_dir
    from spherex_des.simulation import Simulation
    from spherex_des.terminal.summary import summary_table
    from spherex_des.terminal.timeline import FILTERS, TimelinePrinter

    scenario = load_scenario(args.scenario, args.overrides)
    if args.seed is not None and args.seed < 0:
        raise ScenarioError([_issue("--seed", "seed must be a non-negative integer")])
    sim = Simulation(scenario, args.seed)
    run_dir = args.out if args.out is not None else default_run_dir(Path("runs"), scenario.name, sim.seed)
    if run_dir.exists() and not run_dir.is_dir():
        raise ScenarioError([_issue("--out", f"{run_dir} exists and is not a directory")])
    try:
        writer = RunWriter(run_dir)
    except OSError as exc:
        raise ScenarioError([_issue("--out", f"cannot create run directory {run_dir}: {exc.strerror}")]) from None
    writer.write_scenario(dump_scenario(sim.scenario))
    sim.subscribe(writer)
    printer = None
    if not args.quiet and args.timeline != "none":
        printer = TimelinePrinter(out, FILTERS[args.timeline], args.robots, scenario.mission.max_iterations)
        sim.subscribe(printer)
    try:
        result = sim.run(catch_interrupt=True)
    finally:
        if printer is not None:
            printer.close()
    writer.finish(result.metrics, result.timeseries, result.partial)
    out.print(summary_table(result.metrics, run_dir))
    if result.partial:
        err.print(f"interrupted: partial run written to {run_dir}")
        return EXIT_INTERRUPTED
    return EXIT_OK


def _issue(source: str, message: str):  # type: ignore[no-untyped-def]
    from spherex_des.scenario.errors import Issue

    return Issue(source, "", message)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``spherex-des``; returns the exit code."""
    out = Console(highlight=False)
    err = Console(stderr=True, highlight=False)
    try:
        args = build_parser().parse_args(argv)
        if args.command == "list":
            return cmd_list(out)
        if args.command == "validate":
            return cmd_validate(args, out)
        if args.command == "run":
            return cmd_run(args, out, err)
        return EXIT_BAD_INPUT
    except ScenarioError as exc:
        sys.stderr.write(exc.render() + "\n")
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        sys.stderr.write("interrupted\n")
        return EXIT_INTERRUPTED
    except SystemExit as exc:  # argparse
        return int(exc.code) if isinstance(exc.code, int) else EXIT_BAD_INPUT
    except Exception:  # an internal error is a bug: say so, with the traceback for the report
        sys.stderr.write("spherex-des: internal error (please report it with the output below)\n")
        traceback.print_exc()
        return EXIT_INTERNAL
