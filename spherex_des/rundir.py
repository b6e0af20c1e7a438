"""Run directories: atomic files, a streamed event log, and a partial marker.

Layout::

    runs/<scenario>-<seed>-<UTC timestamp>/
        scenario.yaml     fully resolved scenario (re-runnable)
        events.jsonl      one JSON object per event
        metrics.json      headline figures (see DESIGN §3)
        timeseries.csv    figures vs simulation time
        snapshots/        kNNNN.npz map snapshots at mission.snapshot_iterations (if any)
        map/              cave.generator map_file: a copy of the map (YAML and image), which scenario.yaml
                          names relative to the run directory and pins by its SHA-256
        PARTIAL           present only while a run is going or after it was interrupted

Every file but the event log and a streamed time series is written to a temporary file in the same
folder and moved into place with ``os.replace``, so a reader never sees half a file.  ``events.jsonl``
is streamed in place while the run goes on, in whole batches of lines, under the ``PARTIAL`` marker
(written first, removed last): whatever stops the run, also SIGKILL or a full disk, the records written
so far survive as a prefix of the run's log.  Only a kill in the middle of a write can leave its last
line cut (no newline at its end); a full disk cannot (the file is cut back to its last whole batch).
``run --stream`` streams ``timeseries.csv`` the same way: its rows go out with each batch of the log
(so the two files stop near the same simulation time), and what was written stays as a prefix.
"""

from __future__ import annotations

import contextlib
import csv
import functools
import io
import json
import os
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from datetime import UTC, datetime
from pathlib import Path
from typing import IO, TYPE_CHECKING, Any

from spherex_des.metrics import TIMESERIES_COLUMNS
from spherex_des.storage_error import StorageError, is_storage_error

if TYPE_CHECKING:
    from concurrent.futures import Future, ThreadPoolExecutor

    from spherex_des.scenario.schema import Scenario

PARTIAL_MARKER = "PARTIAL"
#: The run directory's folder holding its copy of a ``map_file`` map.
MAP_FOLDER = "map"


def _umask() -> int:
    """The process umask (set to 0 and back for a moment: not to be called while other threads create files)."""
    mask = os.umask(0)
    os.umask(mask)
    return mask


def file_mode() -> int:
    """The permission bits ``open()`` would give a new file: ``0o666`` less the umask."""
    return 0o666 & ~_umask()


def atomic_write_bytes(path: Path, write: Callable[[IO[bytes]], object], mode: int | None = None) -> None:
    """Write a file atomically: ``write(fh)`` fills a temp file in the same folder, then ``os.replace``.

    ``mode`` is the file's permission bits (default :func:`file_mode`, read now; a writer on another thread
    passes the bits read beforehand, since reading the umask changes it for a moment).
    """
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        os.chmod(tmp, file_mode() if mode is None else mode)
        with os.fdopen(fd, "wb") as fh:
            write(fh)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def _write_all(data: bytes, fh: IO[bytes]) -> None:
    """Write ``data`` to ``fh`` (for :func:`atomic_write_bytes`)."""
    fh.write(data)


def atomic_write_text(path: Path, text: str) -> None:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    atomic_write_bytes(path, lambda fh: fh.write(text.encode("utf-8")))


#: The files every complete run directory holds.
RUN_FILES: tuple[str, ...] = ("scenario.yaml", "events.jsonl", "metrics.json", "timeseries.csv")


def append_whole(fd: int, data: bytes, start: int, path: Path) -> None:
    """Write ``data`` to ``fd`` so that it lands whole at file offset ``start``, or not at all.

    The write goes on from the file's offset, so a call that Ctrl-C cut short is finished by calling again
    with the same ``data`` and ``start`` (no byte written twice).  A write the machine refuses cuts the
    file back to ``start`` and raises :class:`~spherex_des.storage_error.StorageError` naming ``path``
    (any other ``OSError`` is re-raised as it is, after the same cut).
    """
    view = memoryview(data)
    try:
        done = os.lseek(fd, 0, os.SEEK_CUR) - start
        while done < len(data):
            done += os.write(fd, view[done:])
    except OSError as exc:
        with contextlib.suppress(OSError):
            os.ftruncate(fd, start)
            os.lseek(fd, start, os.SEEK_SET)
        if not is_storage_error(exc):
            raise
        raise StorageError.from_os_error(path, exc) from None


def is_run_entry(name: str) -> bool:
    """Whether a directory entry is one a run or its report writes (files, marker, ``snapshots/``, pictures, page)."""
    return (name in RUN_FILES or name in (PARTIAL_MARKER, "snapshots", MAP_FOLDER, "report.html")
            or name.endswith((".png", ".gif")) or (name.startswith(".") and name.endswith(".tmp")))


def clear_run(path: Path) -> list[str]:
    """Remove an earlier run's entries from ``path``; return the names of the entries that are not a run's.

    Nothing is removed when some entry is not a run's (the caller refuses: a directory of other files is not
    replaced).  ``snapshots/`` goes with every file in it.
    """
    import shutil

    names = sorted(entry.name for entry in path.iterdir())
    foreign = [n for n in names if not is_run_entry(n)]
    if foreign:
        return foreign
    for name in names:
        entry = path / name
        if entry.is_dir() and not entry.is_symlink():
            shutil.rmtree(entry)
        else:
            entry.unlink()
    return []


def default_run_dir(root: Path, scenario: str, seed: int, now: datetime | None = None) -> Path:
    """``root/<scenario>-<seed>-<YYYYmmddTHHMMSSZ>``, with a numeric suffix if that exists."""
    stamp = (now or datetime.now(UTC)).strftime("%Y%m%dT%H%M%SZ")
    base = root / f"{scenario}-{seed}-{stamp}"
    path, n = base, 1
    while path.exists():
        n += 1
        path = base.with_name(f"{base.name}-{n}")
    return path


def timeseries_csv(rows: list[dict[str, float]]) -> str:
    """Render time-series rows as CSV text with the standard columns.

    The text ``csv.DictWriter`` writes (a missing column is empty).  Rows of plain floats and ints are
    joined directly: a float is written as its ``repr`` and an int as its ``str``, as the ``csv`` module
    writes them, and neither needs quoting; a column whose value is the very object of the row before
    reuses that row's text (most figures change at few events).  Any other row goes through ``csv.writer``.
    """
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(TIMESERIES_COLUMNS)
    columns = TIMESERIES_COLUMNS
    last: list[object] = [None] * len(columns)
    last_text = [""] * len(columns)
    for row in rows:
        texts = []
        for i, name in enumerate(columns):
            value = row.get(name, "")
            if value is last[i]:
                texts.append(last_text[i])
                continue
            cls = value.__class__
            if cls is float:
                text = repr(value)
            elif cls is int:
                text = str(value)
            else:
                writer.writerow([row.get(k, "") for k in columns])
                break
            last[i], last_text[i] = value, text
            texts.append(text)
        else:
            buf.write(",".join(texts))
            buf.write("\n")
    return buf.getvalue()


class RunWriter:
    """Writes one run directory, streaming ``events.jsonl`` while the run goes on.

    The writer is a sink of the run's encoded records (:meth:`take`, given to
    :meth:`Simulation.stream_events_to <spherex_des.simulation.Simulation.stream_events_to>`): the batches
    the run's hasher encodes reach ``events.jsonl`` too, so each record is encoded once and the file is
    made of the bytes that were hashed.  The file is written in place, batch by batch, while the
    ``PARTIAL`` marker says the run is not over; :meth:`finish` syncs it, writes the other files and
    removes the marker.  A write the machine refuses raises
    :class:`~spherex_des.storage_error.StorageError`; :meth:`abort` then leaves the directory consistent.

    Parameters
    ----------
    path : Path
        The run directory (created if missing).

    Raises
    ------
    StorageError
        The marker could not be written (full disk...).
    """

    def __init__(self, path: Path) -> None:
        self.path = path
        self._created = not path.exists()
        path.mkdir(parents=True, exist_ok=True)
        self._events = path / "events.jsonl"
        self._series_path = path / "timeseries.csv"
        self._fd: int | None = None
        self._batch: bytes | None = None   # the batch being written, and the file offset where it begins
        self._batch_start = 0
        self._series: Any = None   # csv.DictWriter of streamed rows into _series_text, or None
        self._series_text = io.StringIO()   # streamed rows not yet written
        self._series_fd: int | None = None
        self._series_pending = b""   # rows being written to the file, and the file offset where they begin
        self._series_start = 0
        self._snapshot_pool: ThreadPoolExecutor | None = None
        self._snapshot_jobs: list[Future[Path]] = []
        self._mode = file_mode()  # read once, here: snapshots are written on another thread
        with self._writing(path / PARTIAL_MARKER):
            atomic_write_text(path / PARTIAL_MARKER, "run in progress (or killed before it finished)\n")

    @staticmethod
    @contextmanager
    def _writing(target: Path) -> Iterator[None]:
        """Turn an :class:`OSError` of the machine (full disk...) while writing ``target`` into a StorageError."""
        try:
            yield
        except OSError as exc:
            if not is_storage_error(exc):
                raise
            raise StorageError.from_os_error(target, exc) from None

    def discard(self) -> None:
        """Remove what the writer has written (bad input found as the run was built) and the directory it made."""
        self.wait_snapshots()
        self._close_events()
        names = [PARTIAL_MARKER, "scenario.yaml", self._events.name]
        if self._series is not None:
            self._close_series()
            names.append(self._series_path.name)
        for name in names:
            (self.path / name).unlink(missing_ok=True)
        if (self.path / MAP_FOLDER).is_dir():
            import shutil

            shutil.rmtree(self.path / MAP_FOLDER, ignore_errors=True)
        if self._created:
            with contextlib.suppress(OSError):   # not empty: something else was put there meanwhile
                self.path.rmdir()

    def pin_map(self, scenario: Scenario) -> Scenario:
        """Copy a ``map_file`` scenario's map into ``map/``; return the scenario naming and pinning the copy.

        The scenario returned names the copy relative to the run directory (``map/NAME.yaml``) with its
        SHA-256 in ``cave.map_sha256``: its ``scenario.yaml`` runs the same from any working directory.  Other
        scenarios are returned as they are.
        """
        cave = scenario.cave
        if cave.generator != "map_file" or not cave.map_yaml:
            return scenario
        from spherex_des.cave.map_import import map_copy, map_digest

        folder = self.path / MAP_FOLDER
        name, files = map_copy(Path(cave.map_yaml))
        for file_name, data in files.items():
            with self._writing(folder / file_name):
                folder.mkdir(exist_ok=True)
                atomic_write_bytes(folder / file_name, functools.partial(_write_all, data))
        digest = map_digest(folder / name)
        pinned = cave.model_copy(update={"map_yaml": f"{MAP_FOLDER}/{name}", "map_sha256": digest})
        return scenario.model_copy(update={"cave": pinned})

    def write_scenario(self, yaml_text: str) -> None:
        """Write the resolved scenario."""
        with self._writing(self.path / "scenario.yaml"):
            atomic_write_text(self.path / "scenario.yaml", yaml_text)

    def write_snapshot(self, arrays: dict[str, Any]) -> Path:
        """Write one map snapshot as ``snapshots/kNNNN.npz`` (compressed, atomic); return its path."""
        import numpy as np

        folder = self.path / "snapshots"
        target = folder / f"k{int(arrays['k']):04d}.npz"
        with self._writing(target):
            folder.mkdir(exist_ok=True)
            atomic_write_bytes(target, lambda fh: np.savez_compressed(fh, **arrays), self._mode)
        return target

    def write_snapshot_soon(self, arrays: dict[str, Any]) -> None:
        """Queue one map snapshot for :meth:`write_snapshot` on a background thread.

        Compressing a snapshot (zlib, about 50 ms for the 800 x 5000 cells of ``paper_case1``) releases the
        interpreter lock, so snapshots handed over while the run goes on are written alongside it.  The
        arrays must not change afterwards (:class:`~spherex_des.simulation.Simulation` hands over the
        copies the team keeps).  :meth:`wait_snapshots` (and :meth:`finish`) wait for the queue.  The
        thread does not touch the process umask: the files get the permission bits read when the writer
        was made.
        """
        if self._snapshot_pool is None:
            from concurrent.futures import ThreadPoolExecutor

            self._snapshot_pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="snapshots")
        self._snapshot_jobs.append(self._snapshot_pool.submit(self.write_snapshot, arrays))

    def wait_snapshots(self) -> list[Path]:
        """Wait until every queued snapshot is on disk; return their paths in queue order.

        Raises
        ------
        OSError
            The first error a queued write raised (the later ones are still waited for).
        """
        jobs, self._snapshot_jobs = self._snapshot_jobs, []
        if self._snapshot_pool is not None:
            self._snapshot_pool.shutdown(wait=True)
            self._snapshot_pool = None
        return [job.result() for job in jobs]

    def _events_fd(self) -> int:
        if self._fd is None:
            with self._writing(self._events):
                self._fd = os.open(self._events, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, self._mode)
        return self._fd

    def take(self, data: bytes) -> None:
        """Append a batch of ``events.jsonl`` lines to the file, whole.

        Given the same batch again (the hasher hands a batch over again when Ctrl-C cut the hand-over
        short) the writer goes on from the file's offset, so no byte is written twice.  A write the
        machine refuses cuts the file back to where the batch began (whole lines only) and raises
        :class:`~spherex_des.storage_error.StorageError`.
        """
        fd = self._events_fd()
        if data is not self._batch:
            self._batch, self._batch_start = data, os.lseek(fd, 0, os.SEEK_CUR)
        append_whole(fd, data, self._batch_start, self._events)
        self._write_series()

    def timeseries_row(self, row: dict[str, float]) -> None:
        """Stream one time-series row (for runs that do not keep rows in memory).

        ``timeseries.csv`` is created in place with its header at the first row; the rows go out to it
        with the next batch of the event log (:meth:`take`) and at :meth:`finish`.
        """
        if self._series is None:
            with self._writing(self._series_path):
                self._series_fd = os.open(self._series_path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, self._mode)
            self._series = csv.DictWriter(self._series_text, fieldnames=list(TIMESERIES_COLUMNS),
                                          lineterminator="\n")
            self._series.writeheader()
            self._write_series()   # the header at once: a file cut back keeps it
        self._series.writerow({k: row.get(k, "") for k in TIMESERIES_COLUMNS})

    def _write_series(self) -> None:
        """Append the streamed rows not yet written to ``timeseries.csv``, whole.

        A write the machine refuses cuts the file back to its last whole row and raises
        :class:`~spherex_des.storage_error.StorageError`.
        """
        fd = self._series_fd
        if fd is None:
            return
        if self._series_text.tell():
            if not self._series_pending:
                self._series_start = os.lseek(fd, 0, os.SEEK_CUR)
            self._series_pending += self._series_text.getvalue().encode("utf-8")
            self._series_text.seek(0)
            self._series_text.truncate()
        try:
            append_whole(fd, self._series_pending, self._series_start, self._series_path)
        except (OSError, StorageError):
            self._series_pending = b""   # cut back: nothing is left to resume (Ctrl-C keeps them pending)
            raise
        self._series_pending = b""

    def _close_series(self) -> None:
        if self._series_fd is not None:
            fd, self._series_fd = self._series_fd, None
            os.close(fd)

    def finish(self, metrics: dict[str, Any], rows: list[dict[str, float]], partial: bool) -> None:
        """Sync the event log and write metrics and time series.

        Rows streamed with :meth:`timeseries_row` come first, then ``rows``.  A partial run keeps (and
        rewrites) the ``PARTIAL`` marker; a complete one removes it.  Snapshots queued with
        :meth:`write_snapshot_soon` are on disk first.

        Raises
        ------
        StorageError
            A file could not be written (full disk...): call :meth:`abort`.
        """
        self.wait_snapshots()
        fd = self._events_fd()
        with self._writing(self._events):
            os.fsync(fd)
        self._close_events()
        series = self._series_path
        if self._series is not None:
            for row in rows:
                self.timeseries_row(row)
            self._write_series()
            if self._series_fd is not None:
                with self._writing(series):
                    os.fsync(self._series_fd)
            self._close_series()
        else:
            with self._writing(series):
                atomic_write_text(series, timeseries_csv(rows))
        with self._writing(self.path / "metrics.json"):
            atomic_write_text(self.path / "metrics.json", json.dumps(metrics, indent=2) + "\n")
        marker = self.path / PARTIAL_MARKER
        with self._writing(marker):
            if partial:
                atomic_write_text(marker, f"interrupted at t = {metrics.get('sim_time_s')} s; files hold the run "
                                  "so far\n")
            elif marker.exists():
                marker.unlink()

    def _close_events(self) -> None:
        if self._fd is not None:
            fd, self._fd = self._fd, None
            os.close(fd)

    def abort(self, reason: str) -> None:
        """Leave the directory of a run that cannot finish consistent; never raises an OSError.

        The queued snapshots are waited for (their errors dropped), ``events.jsonl`` (and a streamed
        ``timeseries.csv``) are closed as written (whole lines: a refused write was cut back), the temporary
        files are removed, and the ``PARTIAL`` marker says ``reason`` (when the disk takes it; the marker
        written at the start stays otherwise).  ``metrics.json`` is not written, nor a time series kept in
        memory: the run has no end to measure.
        """
        with contextlib.suppress(Exception):
            self.wait_snapshots()
        with contextlib.suppress(OSError):
            self._close_events()
        with contextlib.suppress(OSError):
            self._close_series()
        for folder in (self.path, self.path / "snapshots"):
            with contextlib.suppress(OSError):
                for entry in folder.iterdir():
                    if entry.name.startswith(".") and entry.name.endswith(".tmp"):
                        with contextlib.suppress(OSError):
                            entry.unlink()
        with contextlib.suppress(OSError):
            atomic_write_text(self.path / PARTIAL_MARKER, f"{reason}\nevents.jsonl holds the records written "
                              "before (a prefix of the run's log), a streamed timeseries.csv its rows so far; "
                              "there is no metrics.json\n")
