"""Choosing an executor by name: ``serial``, ``process`` or ``dask`` (the command line and the Python API)."""

from __future__ import annotations

import importlib.util
from typing import TYPE_CHECKING

if TYPE_CHECKING:   # the command line reads the names at start-up; the executors load when one is made
    from spherex_des.sweep.executor import Executor

#: Executor names, in the order the command line lists them.
EXECUTORS: tuple[str, ...] = ("serial", "process", "dask")

#: What to do when the Dask executor is asked for and dask.distributed is not installed.
DASK_HINT = ("dask needs dask.distributed, which is not installed: pip install 'spherex-des[cluster]' "
             "(or use --executor process)")


def dask_available() -> bool:
    """Whether ``dask.distributed`` can be imported (the ``cluster`` extra), without importing it."""
    return importlib.util.find_spec("distributed") is not None


def make_executor(name: str, workers: int | None = None, retries: int = 2, scheduler: str | None = None,
                  label: str = "") -> Executor:
    """The executor called ``name``.

    Parameters
    ----------
    name : str
        ``serial`` (in-process loop, the reference), ``process`` (process pool) or ``dask``.
    workers : int, optional
        Worker processes (default: the number of CPUs; ignored by ``serial``).
    retries : int
        Times a run is resubmitted after its worker died (process pool and Dask).
    scheduler : str, optional
        Dask scheduler address; without it ``dask`` starts a local cluster.
    label : str
        Name in the Dask task keys (the sweep's name).

    Raises
    ------
    ValueError
        For an unknown name, or ``dask`` when ``dask.distributed`` is not installed (:data:`DASK_HINT`).
    """
    if name == "serial":
        from spherex_des.sweep.serial import SerialExecutor

        return SerialExecutor()
    if name == "process":
        from spherex_des.sweep.process_pool import ProcessExecutor

        return ProcessExecutor(workers, retries)
    if name == "dask":
        if not dask_available():
            raise ValueError(DASK_HINT)
        from spherex_des.sweep.dask_cluster import DaskExecutor

        return DaskExecutor(workers, scheduler, retries, label=label or "sweep")
    raise ValueError(f"unknown executor {name!r} (known: {', '.join(EXECUTORS)})")
