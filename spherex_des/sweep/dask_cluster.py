"""The Dask executor: runs as ``dask.distributed`` tasks, on a LocalCluster or a running cluster.

Each run is submitted with its own key (``spherex-<sweep>-<token>-<index>``, ``pure=False``), so
identical arguments are never merged into one task. A worker that dies mid-run makes the scheduler
reschedule its tasks on another worker (up to ``retries`` deaths per task, the scheduler's
``allowed-failures``); a task that still cannot finish comes back as
:class:`distributed.KilledWorker` and is recorded as a failed run, the sweep goes on.
"""

from __future__ import annotations

import logging
import os
import uuid
from collections.abc import Sequence
from typing import Any

from spherex_des.scenario.errors import Issue, ScenarioError
from spherex_des.sweep.executor import OutcomeSink, RunFunction
from spherex_des.sweep.task import RunTask
from spherex_des.sweep.worker import RunOutcome, execute_run, failed_outcome

#: Environment of the LocalCluster's worker processes: one thread per numeric library.
SINGLE_THREADED_ENV = {"OMP_NUM_THREADS": 1, "MKL_NUM_THREADS": 1, "OPENBLAS_NUM_THREADS": 1}
#: Seconds the client keeps trying to reach a running scheduler (``--scheduler``) before it is bad input.
CONNECT_TIMEOUT_S = 20.0


class DaskExecutor:
    """Run tasks on a Dask cluster.

    Parameters
    ----------
    workers : int, optional
        Worker processes of the LocalCluster (default: the number of CPUs); ignored with ``scheduler``.
    scheduler : str, optional
        Address of a running scheduler (``tcp://host:8786``); without it a LocalCluster bound to
        127.0.0.1 is started for the sweep and closed after it.
    retries : int
        Worker deaths a run survives (and task retries on errors outside the run).
    label : str
        Readable part of the task keys.
    fn : callable
        The run function (top-level, importable on the workers).
    """

    name = "dask"

    def __init__(self, workers: int | None = None, scheduler: str | None = None, retries: int = 2,
                 label: str = "sweep", fn: RunFunction = execute_run) -> None:
        self.workers = max(1, workers or os.cpu_count() or 1)
        self.scheduler = scheduler
        self.retries = retries
        self.label = "".join(c if c.isalnum() else "-" for c in label) or "sweep"
        self.fn = fn
        self.client: Any = None
        self._cluster: Any = None

    def _connect(self) -> tuple[Any, Any]:
        import dask
        from distributed import Client, LocalCluster

        if self.scheduler is not None:
            security = _tls_security(self.scheduler)
            try:
                return None, Client(self.scheduler, timeout=CONNECT_TIMEOUT_S, security=security)  # type: ignore[no-untyped-call]
            except (OSError, ValueError) as exc:   # no scheduler there, or not one (a refused or wrong address)
                raise ScenarioError([Issue("--scheduler", "", f"cannot reach a Dask scheduler at {self.scheduler}: "
                                           f"{exc}")], "command-line input") from None
        # runs are CPU-bound Python and numpy: the workers' sampling profiler and GIL monitor would
        # only compete with them for the GIL, and dask's default MALLOC_TRIM_THRESHOLD_ turns off
        # glibc's adaptive mmap threshold, so every large temporary array is a fresh mmap (about
        # 17 % slower runs on the 1 cm paper grid); the thread limits of the default are kept
        settings = {"distributed.scheduler.allowed-failures": self.retries,
                    "distributed.worker.profile.enabled": False,
                    "distributed.admin.system-monitor.gil.enabled": False,
                    "distributed.nanny.pre-spawn-environ": dict(SINGLE_THREADED_ENV)}
        with dask.config.set(settings):
            cluster = LocalCluster(  # type: ignore[no-untyped-call]
                n_workers=self.workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                dashboard_address="127.0.0.1:0",
                worker_dashboard_address="127.0.0.1:0", silence_logs=logging.ERROR)
        return cluster, Client(cluster)  # type: ignore[no-untyped-call]

    def __enter__(self) -> DaskExecutor:
        """Start (or connect to) the cluster once for several :meth:`run` calls.

        Raises
        ------
        ScenarioError
            On ``--scheduler``: a scheduler that cannot be reached, or a ``tls://`` one without usable
            certificates.
        """
        self._cluster, self.client = self._connect()
        return self

    def __exit__(self, *exc: object) -> None:
        self._close()

    def _close(self) -> None:
        client, cluster = self.client, self._cluster
        self.client = self._cluster = None
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()

    def run(self, tasks: Sequence[RunTask], on_outcome: OutcomeSink) -> None:
        """Submit every task and deliver outcomes as they complete.

        Outside a ``with`` block the cluster is started for this call and closed after it.
        """
        from distributed import as_completed

        owned = self.client is None
        if owned:
            self._cluster, self.client = self._connect()
        client = self.client
        token = uuid.uuid4().hex[:8]
        futures: dict[str, tuple[Any, RunTask]] = {}
        try:
            for task in tasks:
                key = f"spherex-{self.label}-{token}-{task.index}"
                fut = client.submit(self.fn, task, key=key, pure=False, retries=self.retries)
                futures[fut.key] = (fut, task)
            for fut in as_completed([f for f, _ in futures.values()]):  # type: ignore[no-untyped-call]
                task = futures.pop(fut.key)[1]
                try:
                    outcome: RunOutcome = fut.result()
                except Exception as exc:  # KilledWorker, or a fault outside the run itself
                    outcome = failed_outcome(task.index, f"{type(exc).__name__}: {exc}")
                fut.release()
                on_outcome(outcome)
        except BaseException:
            if futures:
                client.cancel([f for f, _ in futures.values()], force=True)
            raise
        finally:
            if owned:
                self._close()


#: Dask's configuration keys that give the client its TLS files (PEM).
TLS_KEYS = ("distributed.comm.tls.ca-file", "distributed.comm.tls.client.cert", "distributed.comm.tls.client.key")


def _tls_security(address: str) -> Any:
    """Dask's security settings for ``address``: for ``tls://``, the client's certificates, checked; else None.

    The files come from Dask's configuration (:data:`TLS_KEYS`, e.g. ``DASK_DISTRIBUTED__COMM__TLS__CA_FILE``
    or a YAML file in ``~/.config/dask``).

    Raises
    ------
    ScenarioError
        On ``--scheduler`` when a ``tls://`` address has no CA file or client certificate configured, or
        when the files cannot be read as PEM certificate and key.
    """
    if not address.startswith("tls://"):
        return None
    import ssl

    from distributed import Security

    def bad(what: str) -> ScenarioError:
        return ScenarioError([Issue("--scheduler", "", f"{address}: {what}")], "command-line input")

    security: Any = Security()  # type: ignore[no-untyped-call]
    if not security.tls_ca_file or not security.tls_client_cert:
        raise bad("a tls:// scheduler needs the CA file and a client certificate in Dask's configuration: "
                  + ", ".join(TLS_KEYS) + " (the key may be appended to the certificate file)")
    try:
        security.get_connection_args("client")
    except (OSError, ssl.SSLError, ValueError) as exc:
        raise bad(f"cannot load the TLS files of Dask's configuration ({', '.join(TLS_KEYS)}): {exc}") from None
    return security
