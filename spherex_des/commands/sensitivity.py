"""``spherex-des sensitivity SCENARIO --metric M``: which assumption moves the answer (table and tornado plot).

One parameter at a time is moved by ``+/- delta`` (relative) while the others keep the scenario's value
(``--method morris``: Morris elementary effects over the same ranges, with SALib); by default the parameters
are the numeric keys whose default the schema marks ``assumed``.  The runs go to the
sweep executors.  Exit codes: 0 every run succeeded; 1 some runs failed (they are listed in
``sensitivity.json``); 2 bad input; 130 interrupted.
"""

from __future__ import annotations

import argparse
import json
import math
from datetime import UTC, datetime
from pathlib import Path
from typing import TYPE_CHECKING, Any

from rich.table import Table

from spherex_des.commands.context import EXIT_INTERNAL, EXIT_OK, Context, bad_input
from spherex_des.commands.termination import interrupted_exit_code
from spherex_des.sweep.choice import DASK_HINT, EXECUTORS

if TYPE_CHECKING:
    from spherex_des.sensitivity.morris import MorrisEffect
    from spherex_des.sensitivity.oat import Effect
    from spherex_des.sensitivity.study import Plan



def add_parser(sub: Any) -> None:
    """Register the subcommand."""
    p = sub.add_parser("sensitivity", help="which assumption moves a metric: one parameter at a time, "
                                           "a table and a tornado plot")
    p.add_argument("scenario", metavar="NAME_OR_PATH", help="bundled scenario name or scenario file")
    p.add_argument("--metric", required=True, metavar="M",
                   help="dotted metric name, e.g. max_depth_m or latency_s.p50 (see docs/metrics.md)")
    p.add_argument("--params", default=None, metavar="P1,P2,...",
                   help="numeric scenario keys to perturb (default: every numeric key whose default is "
                        "marked assumed in the schema, see docs/scenarios.md)")
    p.add_argument("--delta", type=float, default=0.2, metavar="D",
                   help="relative perturbation: each parameter at value x (1 - D) and x (1 + D) (default 0.2)")
    p.add_argument("--replications", type=int, default=1, metavar="N",
                   help="runs per point, seeds SEED..SEED+N-1, the same at every point (default 1)")
    p.add_argument("--method", choices=("oat", "morris"), default="oat",
                   help="oat: one parameter at a time (default); morris: Morris elementary effects over "
                        "[x (1 - D), x (1 + D)] (SALib, the sensitivity extra)")
    p.add_argument("--trajectories", type=int, default=10, metavar="R",
                   help="Morris trajectories: R x (parameters + 1) points (default 10)")
    p.add_argument("--levels", type=int, default=4, metavar="P", help="Morris grid levels, even (default 4)")
    p.add_argument("--seed", type=int, default=None,
                   help="seed of the first replication and of a Morris sample (default: the scenario's)")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override a key of the base scenario (repeatable)")
    p.add_argument("--executor", choices=EXECUTORS, default="process",
                   help="where runs execute, as for sweep (default process)")
    p.add_argument("--workers", type=int, default=None, metavar="N", help="worker processes (default: the CPUs)")
    p.add_argument("--scheduler", default=None, metavar="ADDR", help="Dask scheduler address (with --executor dask)")
    p.add_argument("--out", type=Path, default=None, metavar="DIR",
                   help="where sensitivity.json, sensitivity.csv and tornado.png go "
                        "(default runs/sensitivity-<scenario>-<timestamp>)")
    p.add_argument("--overwrite", action="store_true", help="replace an earlier study in --out DIR")
    p.add_argument("--json", action="store_true", help="print the study as JSON instead of the table")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(handler=handle)


def _fmt(value: float | None) -> str:
    if value is None:
        return "—"
    if float(value).is_integer() and abs(value) < 1e15:
        return f"{int(value):,}"
    return f"{value:,.4g}" if abs(value) < 1e4 else f"{value:,.0f}"


def _signed(value: float | None, ci: float | None = None) -> str:
    if value is None:
        return "—"
    text = "0" if value == 0.0 else f"{value:+,.4g}"
    return text if ci is None else f"{text} ± {ci:,.2g}"


def effects_table(plan: Plan, effects: list[Effect], unit: str) -> Table:
    """The ranked table: parameter, its low and high values, the metric at each, the change, the elasticity.

    The base metric is the same for every row (the runs at the scenario's values): the title carries it.
    """
    from rich import box

    reps = plan.replications
    base = effects[0].metric_base if effects else None
    unit_text = f" {unit}" if unit else ""
    title = (f"{plan.metric}: ±{100 * plan.delta:g} % of each parameter — {plan.scenario.name}; base "
             f"{_fmt(base)}{unit_text}; metric at the low .. high value"
             + (f", mean of {reps} replications, change ± 95 %" if reps > 1 else ""))
    table = Table(title=title, title_style="bold", box=box.SIMPLE_HEAD, pad_edge=False)
    table.add_column("#", justify="right")
    table.add_column("parameter", overflow="fold", ratio=1)
    for name in ("low .. high", "metric", "change", "elast."):
        table.add_column(name, justify="right", no_wrap=True)
    for e in effects:
        table.add_row(str(e.rank), e.parameter, f"{_fmt(e.low)} .. {_fmt(e.high)}",
                      f"{_fmt(e.metric_low)} .. {_fmt(e.metric_high)}",
                      _signed(e.change, e.change_ci95 if reps > 1 else None),
                      "—" if e.elasticity is None else "0" if e.elasticity == 0 else f"{e.elasticity:+.2g}",
                      style="yellow" if e.change not in (None, 0.0) else None)
    return table


def morris_table(plan: Plan, effects: list[MorrisEffect], unit: str) -> Table:
    """The Morris table: parameter, its range, mu_star with its 95 % half-width, mu, sigma (metric units)."""
    from rich import box

    reps = plan.replications
    title = (f"{plan.metric}{f' ({unit})' if unit else ''}: Morris, {plan.trajectories} trajectories x "
             f"{plan.levels} levels over ±{100 * plan.delta:g} % — {plan.scenario.name}"
             + (f", mean of {reps} replications" if reps > 1 else ""))
    table = Table(title=title, title_style="bold", box=box.SIMPLE_HEAD, pad_edge=False)
    table.add_column("#", justify="right")
    table.add_column("parameter", overflow="fold", ratio=1)
    for name in ("low .. high", "mu*", "± 95 %", "mu", "sigma"):
        table.add_column(name, justify="right", no_wrap=True)
    for e in effects:
        table.add_row(str(e.rank), e.parameter, f"{_fmt(e.low)} .. {_fmt(e.high)}", _fmt(e.mu_star),
                      _fmt(e.mu_star_ci95),
                      _signed(e.mu), _fmt(e.sigma), style="yellow" if e.mu_star not in (None, 0.0) else None)
    return table


def _out_dir(args: argparse.Namespace, name: str) -> Path:
    from spherex_des.sensitivity.files import STUDY_FILE

    if args.out is None:
        if args.overwrite:
            raise bad_input("--overwrite", "goes with --out DIR (the default directory is always new)")
        stamp = datetime.now(UTC).strftime("%Y%m%dT%H%M%SZ")
        return Path("runs") / f"sensitivity-{name}-{stamp}"
    out: Path = args.out
    if out.exists() and not out.is_dir():
        raise bad_input("--out", f"{out} exists and is not a directory")
    if (out / STUDY_FILE).exists() and not args.overwrite:
        raise bad_input("--out", f"{out} already holds a sensitivity study; pass --overwrite to replace it")
    return out


def handle(args: argparse.Namespace, ctx: Context) -> int:
    """Run the study, print the table (or JSON) and write the files and the tornado plot."""
    from spherex_des.scenario import load_scenario
    from spherex_des.sensitivity.study import check_metric, plan_study, run_study
    from spherex_des.sweep.choice import dask_available, make_executor

    check_metric(args.metric)
    if not math.isfinite(args.delta) or args.delta <= 0.0:
        raise bad_input("--delta", f"must be a positive number (got {args.delta})")
    if args.workers is not None and args.workers < 1:
        raise bad_input("--workers", "must be a positive integer")
    if args.scheduler is not None and args.executor != "dask":
        raise bad_input("--scheduler", "only used with --executor dask")
    if args.method == "morris":
        from spherex_des.sensitivity.morris import SALIB_HINT, salib_available

        if not salib_available():
            raise bad_input("--method", SALIB_HINT)
    if args.executor == "dask" and not dask_available():
        raise bad_input("--executor", DASK_HINT)
    params = None if args.params is None else [p.strip() for p in args.params.split(",") if p.strip()]
    scenario = load_scenario(args.scenario, args.overrides)
    plan = plan_study(scenario, args.metric, params, args.delta, args.replications, args.seed, args.method,
                      args.trajectories, args.levels)
    out = _out_dir(args, scenario.name)
    executor = make_executor(args.executor, args.workers, 2, args.scheduler, f"sensitivity-{scenario.name}")
    quiet = args.quiet or args.json
    if not quiet:
        ctx.out.print(f"sensitivity ({plan.method}) of {plan.metric} in {scenario.name}: "
                      f"{len(plan.parameters)} parameters, "
                      f"{len(plan.points)} points x {plan.replications} replications = {plan.n_runs} runs on "
                      f"{executor.name}; results in {out}", soft_wrap=True)
    try:
        if quiet:
            result = run_study(plan, executor)
        else:
            from spherex_des.sweep.progress import SweepProgress

            with SweepProgress(ctx.out, plan.n_runs, label="sensitivity") as progress:
                result = run_study(plan, executor, lambda o: progress.advance(o.status == "ok"))
    except KeyboardInterrupt:
        ctx.err.print("interrupted: no study written")
        return interrupted_exit_code()  # 143 after SIGTERM
    return _finish(result, out, args, ctx)


def _finish(result: Any, out: Path, args: argparse.Namespace, ctx: Context) -> int:
    from spherex_des.report.sensitivity import study_plot
    from spherex_des.sensitivity.files import metric_unit, study_document, write_study

    try:
        files = write_study(result, out)
        files.append(study_plot(study_document(result), out))
    except OSError as exc:
        raise bad_input("--out", f"cannot write to {out}: {exc.strerror}") from None
    if args.json:
        ctx.out.print_json(json.dumps(study_document(result)))
    else:
        unit = metric_unit(result.plan.metric)
        draw = morris_table if result.plan.method == "morris" else effects_table
        ctx.out.print(draw(result.plan, result.effects, unit))
        for s in result.plan.skipped:
            ctx.out.print(f"left out {s.parameter}: {s.reason}", soft_wrap=True)
        for path in files:
            ctx.out.print(f"wrote {path}", soft_wrap=True)
    if result.failed:
        ctx.err.print(f"{result.failed} run(s) failed; their errors are in {out / 'sensitivity.json'}")
        return EXIT_INTERNAL
    return EXIT_OK
