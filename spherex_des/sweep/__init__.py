"""Sweeps and Monte Carlo: a spec of parameter points x replications, run serially, on a process
pool or on a Dask cluster, stored run by run in SQLite (resumable) and aggregated per point."""

from spherex_des.sweep.runner import SweepReport, run_sweep
from spherex_des.sweep.seeds import run_seed
from spherex_des.sweep.spec import RunTask, SweepSpec, load_spec, spec_from_data
from spherex_des.sweep.worker import RunOutcome, execute_run

__all__ = ["RunOutcome", "RunTask", "SweepReport", "SweepSpec", "execute_run", "load_spec", "run_seed",
           "run_sweep", "spec_from_data"]
