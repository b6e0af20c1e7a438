"""``spherex-des sweep SPEC.yaml``: many runs on a serial loop, a process pool or Dask, aggregated.

Exit codes: 0 every run succeeded; 1 the sweep finished but some runs failed (their errors are in
``runs.csv`` and ``results.sqlite``); 2 bad input; 74 a file could not be written (full disk: the
stored runs are kept, free space and resume); 130 interrupted (Ctrl-C), 143 terminated (SIGTERM, handled
as Ctrl-C): resume with ``--resume``, which also retries the failed runs unless ``--keep-failed``.
"""

from __future__ import annotations

import argparse
import dataclasses
from collections.abc import Sequence
from contextlib import AbstractContextManager, nullcontext
from pathlib import Path
from typing import TYPE_CHECKING, Any

from spherex_des.commands.context import EXIT_INTERNAL, EXIT_OK, Context, bad_input
from spherex_des.commands.termination import interrupted_exit_code, terminated
from spherex_des.sweep.choice import DASK_HINT, EXECUTORS, dask_available

if TYPE_CHECKING:   # the sweep machinery (scipy, dask) is imported when a sweep runs, not at start-up
    from rich.console import RenderableType

    from spherex_des.sweep.progress import SweepProgress
    from spherex_des.sweep.runner import SweepReport
    from spherex_des.sweep.spec import SweepSpec
    from spherex_des.sweep.task import RunTask
    from spherex_des.sweep.worker import RunOutcome

def add_parser(sub: Any) -> None:
    """Register the subcommand."""
    p = sub.add_parser("sweep", help="many runs of a sweep spec (serial, process pool or Dask), aggregated")
    p.add_argument("spec", metavar="SPEC.yaml", help="sweep spec file (or a bundled spec name: fig9, bandwidth, "
                   "case1_vs_case2, case2_return_policies)")
    p.add_argument("--executor", choices=EXECUTORS, default=None,
                   help="where runs execute (default process; dask with --scheduler)")
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help="worker processes (default: the number of CPUs)")
    p.add_argument("--scheduler", default=None, metavar="ADDR",
                   help="Dask scheduler address (tcp://host:8786); implies --executor dask. "
                        "Without it, dask starts a LocalCluster on 127.0.0.1")
    p.add_argument("--out", type=Path, default=None, metavar="DIR", help="sweep directory (default runs/sweep-<name>)")
    p.add_argument("--resume", action="store_true",
                   help="continue the sweep in DIR: run the missing runs and retry the failed ones")
    p.add_argument("--keep-failed", action="store_true",
                   help="with --resume: leave the failed runs as stored (run only the missing ones)")
    p.add_argument("--rerun", type=int, action="append", default=[], metavar="ID",
                   help="run run ID of the sweep in DIR again, replacing what is stored (repeatable)")
    p.add_argument("--retries", type=int, default=2, metavar="N",
                   help="times a run is resubmitted after its worker process died (default 2)")
    p.add_argument("--parquet", action="store_true", help="also write runs.parquet and aggregate.parquet (pyarrow)")
    p.add_argument("--quiet", action="store_true", help="no progress bar and no table")
    p.add_argument("--max-runs", type=int, default=None, metavar="N",
                   help="most runs the spec may expand to, in place of its max_runs key (a bigger sweep is "
                        "refused before anything runs)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", dest="overrides",
                   help="set a scenario key in every run, added to the spec's fixed keys (cave.resolution_m=0.1); "
                        "repeatable; a resumed sweep needs the same ones")
    p.add_argument("--replications", type=int, default=None, metavar="N",
                   help="runs per parameter point, in place of the spec's replications")
    p.add_argument("--metrics", default=None, metavar="A,B,C",
                   help="metrics aggregated and shown (dotted metrics.json names, latency_s.p50), in place of the "
                        "spec's metrics; delivered_fraction is added beside a latency")
    p.add_argument("--validate", action="store_true",
                   help="check the spec (every point as a scenario) and print its size; run nothing")
    p.set_defaults(handler=handle)


def aggregate_table(spec: SweepSpec, table: list[dict[str, Any]], metrics: Sequence[str] | None = None,
                    width: int = 200) -> RenderableType:
    """The aggregate as rich tables fitted to ``width``: every metric of the spec (or ``metrics``)."""
    from spherex_des.terminal.sweep_table import aggregate_tables

    return aggregate_tables(spec.name, spec.parameter_keys, table, spec.metrics if metrics is None else metrics,
                            width)


def overrides(texts: Sequence[str]) -> dict[str, Any]:
    """``--set KEY=VALUE`` strings as the spec's ``fixed`` mapping (values read as YAML scalars, as by ``run``).

    Raises
    ------
    ScenarioError
        Naming ``--set`` for a string without ``=`` or a value YAML cannot read.
    """
    from spherex_des.scenario.errors import ScenarioError
    from spherex_des.scenario.yamlio import parse_scalar

    out: dict[str, Any] = {}
    for text in texts:
        key, sep, raw = text.partition("=")
        if not sep or not key.strip():
            raise bad_input(f"--set {text}", "expected KEY=VALUE (for example cave.resolution_m=0.1)")
        try:
            out[key.strip()] = parse_scalar(raw, f"--set {key.strip()}")
        except ScenarioError as exc:
            raise bad_input(f"--set {key.strip()}", "; ".join(i.message for i in exc.issues)) from None
    return out


def chosen_metrics(text: str) -> tuple[str, ...]:
    """The metrics ``--metrics a,b,c`` names, with ``delivered_fraction`` beside a latency.

    Raises
    ------
    ScenarioError
        Naming ``--metrics`` and every unknown name.
    """
    from spherex_des.sweep.metric_names import known_metrics, with_delivered_fraction

    names = tuple(dict.fromkeys(n.strip() for n in text.split(",") if n.strip()))
    if not names:
        raise bad_input("--metrics", "expected a comma-separated list of metric names (latency_s.p50,hops)")
    unknown = [n for n in names if n not in known_metrics()]
    if unknown:
        raise bad_input("--metrics", f"unknown metric {', '.join(map(repr, unknown))} "
                                     f"(known: {', '.join(known_metrics())})")
    return with_delivered_fraction(names)


def handle(args: argparse.Namespace, ctx: Context) -> int:
    """Run the sweep; 0 when every run succeeded, 1 when some failed, 130 on Ctrl-C (``--validate``: 0 or 2)."""
    from spherex_des.sweep.ranges import MAX_RUNS
    from spherex_des.sweep.spec import load_spec, resolve_spec_path

    if args.workers is not None and args.workers < 1:
        raise bad_input("--workers", "must be a positive integer")
    if args.retries < 0:
        raise bad_input("--retries", "must be zero or more")
    if args.keep_failed and not args.resume:
        raise bad_input("--keep-failed", "goes with --resume")
    if args.replications is not None and not 1 <= args.replications <= MAX_RUNS:
        raise bad_input("--replications", f"must be between 1 and {MAX_RUNS:,} (got {args.replications})")
    if args.max_runs is not None and not 1 <= args.max_runs <= MAX_RUNS:
        raise bad_input("--max-runs", f"must be between 1 and {MAX_RUNS:,} (got {args.max_runs})")
    if args.metrics is not None:
        chosen_metrics(args.metrics)
    fixed = overrides(args.overrides)
    if args.validate:
        checked = load_spec(args.spec, args.max_runs, fixed, args.replications)
        ctx.out.print(f"ok: sweep {checked.name}: {len(checked.points)} points x {checked.replications} "
                      f"replications = {checked.n_runs} runs ({checked.design} design on {checked.base_source}, "
                      f"cap {checked.max_runs:,})", markup=False, highlight=False, soft_wrap=True)
        return EXIT_OK
    from spherex_des.storage_error import EXIT_WRITE_FAILED, StorageError
    from spherex_des.sweep.export import PARQUET_HINT, parquet_available  # what running needs (scipy among it)
    from spherex_des.sweep.progress import SweepProgress
    from spherex_des.sweep.runner import AGGREGATE_CSV, RUNS_CSV, STORE_NAME, run_sweep
    from spherex_des.sweep.worker import STATUS_OK

    if args.scheduler is not None and args.executor not in (None, "dask"):
        raise bad_input("--scheduler", "only used with --executor dask")
    if args.scheduler is not None:
        problem = scheduler_address_problem(args.scheduler)
        if problem:
            raise bad_input("--scheduler", problem)
    if args.executor is None:
        args.executor = "dask" if args.scheduler is not None else "process"
    if args.executor == "dask" and not dask_available():
        raise bad_input("--executor", DASK_HINT)
    if args.parquet and not parquet_available():
        raise bad_input("--parquet", PARQUET_HINT.replace("; the CSV files are written", ""))
    spec = load_spec(args.spec, args.max_runs, fixed, args.replications)
    if args.metrics is not None:
        spec = dataclasses.replace(spec, metrics=chosen_metrics(args.metrics))
    out: Path = args.out if args.out is not None else Path("runs") / f"sweep-{spec.name}"
    bad_ids = [i for i in args.rerun if not 0 <= i < spec.n_runs]
    if bad_ids:
        raise bad_input("--rerun", f"no run {bad_ids[0]}: run ids go from 0 to {spec.n_runs - 1}")
    if args.rerun and not (out / STORE_NAME).is_file():
        raise bad_input("--rerun", f"{out} holds no sweep to rerun a run of (run the sweep first)")
    try:
        spec_text: str | None = resolve_spec_path(args.spec).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        spec_text = None
    from spherex_des.sweep.choice import make_executor

    executor = make_executor(args.executor, args.workers, args.retries, args.scheduler, spec.name)
    progress: SweepProgress | None = None

    def shown(task: RunTask, outcome: RunOutcome) -> None:
        if progress is not None:
            progress.advance(outcome.status == STATUS_OK)

    report: SweepReport | None = None
    resume_hint = f"continue with: spherex-des sweep {args.spec} --out {out} --resume"
    # a running scheduler is reached first: one that cannot be is bad input, found before the sweep's
    # directory, spec copy and store are made
    from spherex_des.sweep.dask_cluster import DaskExecutor

    session: AbstractContextManager[object] = nullcontext()
    if isinstance(executor, DaskExecutor) and executor.scheduler is not None:
        session = executor
    with session:
        try:
            if args.quiet:
                report = run_sweep(spec, out, executor, args.resume, spec_text, args.parquet, shown,
                                   keep_failed=args.keep_failed, rerun=args.rerun)
            else:
                ctx.out.print(f"sweep {spec.name}: {len(spec.points)} points x {spec.replications} replications = "
                              f"{spec.n_runs} runs on {executor.name}; results in {out}", markup=False)
                already = _already(out, args.keep_failed) if args.resume and not args.rerun else (0, 0)
                with SweepProgress(ctx.out, spec.n_runs, *already) as progress:
                    report = run_sweep(spec, out, executor, args.resume, spec_text, args.parquet, shown,
                                       keep_failed=args.keep_failed, rerun=args.rerun)
        except KeyboardInterrupt:
            what = "terminated (SIGTERM)" if terminated() else "interrupted"
            ctx.err.print(f"{what}: the runs finished so far are stored in {out / STORE_NAME}; {resume_hint}",
                          markup=False, highlight=False, soft_wrap=True)
            return interrupted_exit_code()
        except StorageError as exc:
            ctx.err.print(f"spherex-des: {exc}; the sweep stopped, the runs stored before are kept in "
                          f"{out / STORE_NAME}; free some space, then {resume_hint}",
                          markup=False, highlight=False, soft_wrap=True)
            return EXIT_WRITE_FAILED
    if not args.quiet:
        ctx.out.print(aggregate_table(spec, report.table, width=ctx.out.width))
    ok = report.stored - report.failed
    ctx.out.print(f"{report.stored}/{report.total} runs stored ({report.skipped} from before, {report.ran} now): "
                  f"{ok} ok, {report.failed} failed. Tables: {out / RUNS_CSV}, {out / AGGREGATE_CSV}", markup=False)
    if report.failed:
        ctx.err.print(f"{report.failed} run(s) failed; their errors are in the error column of {out / RUNS_CSV}",
                      markup=False)
        return EXIT_INTERNAL
    return EXIT_OK


def _already(out: Path, keep_failed: bool) -> tuple[int, int]:
    """Runs not run again and failed ones among them, stored in ``out`` (0, 0 when there is no store yet).

    The failed runs are run again unless ``keep_failed``.
    """
    from spherex_des.sweep.runner import STORE_NAME
    from spherex_des.sweep.worker import STATUS_OK

    path = out / STORE_NAME
    if not path.is_file():
        return 0, 0
    from spherex_des.sweep.store import ResultStore

    with ResultStore(path) as store:
        rows = store.rows()
    failed = sum(1 for r in rows if r.status != STATUS_OK)
    return (len(rows), failed) if keep_failed else (len(rows) - failed, 0)


def scheduler_address_problem(address: str) -> str:
    """What is wrong with a Dask scheduler address (``tcp://HOST:PORT`` or ``tls://HOST:PORT``); empty if nothing."""
    from urllib.parse import urlsplit

    want = "expected tcp://HOST:PORT or tls://HOST:PORT (e.g. tcp://10.0.0.5:8786)"
    try:
        parts = urlsplit(address)
        port = parts.port
    except ValueError as exc:
        return f"{address!r}: {exc}; {want}"
    if parts.scheme not in ("tcp", "tls"):
        return f"{address!r}: {want}"
    if not parts.hostname or port is None or port == 0 or parts.path not in ("", "/") or parts.query:
        return f"{address!r}: {want}"
    return ""
