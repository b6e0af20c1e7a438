"""The sweep progress bar: runs done and failed, elapsed time and an estimate of the time left.

The estimate (:class:`RemainingTime`) is the throughput of this invocation so far applied to the runs
left: after ``k`` of ``n`` runs finished ``t_k`` seconds after the start, ``(n - k) * t_k / k``,
counting down from there until the next run finishes.  It is unbiased when every prefix of the run
order is a fair sample of the sweep, which the shuffled order of :mod:`~spherex_des.sweep.order`
makes it; in grid order, with runs that get longer along the grid, it would promise too early an end.
"""

from __future__ import annotations

import time
from types import TracebackType

from rich.console import Console
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    ProgressColumn,
    TaskID,
    TextColumn,
    TimeElapsedColumn,
)
from rich.progress import Task as ProgressTask
from rich.text import Text


class RemainingTime:
    """Estimate of the wall time left in a sweep from the runs finished in this invocation.

    Parameters
    ----------
    runs : int
        Runs this invocation has to do (the sweep's runs less those stored before).
    start_s : float
        When the invocation started, s (any clock; the same one as the other calls).
    """

    def __init__(self, runs: int, start_s: float) -> None:
        self.runs = runs
        self.start_s = start_s
        self.done = 0
        self.last_s = start_s
        self._estimate_s: float | None = None

    def finished(self, now_s: float) -> None:
        """Count one run finished at ``now_s``, s."""
        self.done += 1
        self.last_s = now_s
        left = max(0, self.runs - self.done)
        self._estimate_s = left * (now_s - self.start_s) / self.done

    def at_finish_s(self) -> float | None:
        """The estimate made when the last run finished, s (None before the first one)."""
        return self._estimate_s

    def left_s(self, now_s: float) -> float | None:
        """Time left at ``now_s``, s: the last estimate less the time since it was made (never below 0)."""
        if self._estimate_s is None:
            return None
        return max(0.0, self._estimate_s - (now_s - self.last_s))


class RemainingColumn(ProgressColumn):
    """``ETA h:mm:ss`` from a :class:`RemainingTime` (``ETA -:--:--`` before the first run finishes)."""

    def __init__(self, estimate: RemainingTime) -> None:
        super().__init__()
        self.estimate = estimate

    def render(self, task: ProgressTask) -> Text:
        """The column's text for the bar's task."""
        left = self.estimate.left_s(time.monotonic())
        if left is None:
            return Text("ETA -:--:--", style="progress.remaining")
        whole = round(left)
        return Text(f"ETA {whole // 3600}:{whole % 3600 // 60:02d}:{whole % 60:02d}", style="progress.remaining")


class SweepProgress:
    """A rich progress bar for ``total`` runs, ``already`` of which were stored before (resume).

    Parameters
    ----------
    console : Console
        Where the bar is drawn; nothing is drawn when it is not a terminal (a pipe or a file gets no bar,
        whose times would differ from one invocation to the next).
    total : int
        Runs in the sweep.
    already : int
        Runs already stored; the estimate counts only the runs of this invocation.
    failed : int
        Failed runs among ``already``.
    label : str
        The bar's name (``sweep``, ``sensitivity``; a fixed word of ours, read as rich markup).
    """

    def __init__(self, console: Console, total: int, already: int = 0, failed: int = 0,
                 label: str = "sweep") -> None:
        self.done = already
        self.failed = failed
        self.remaining = RemainingTime(total - already, time.monotonic())
        self._shown = console.is_terminal
        self._progress = Progress(
            TextColumn(f"[bold]{label}"), BarColumn(), MofNCompleteColumn(),
            TextColumn("[red]{task.fields[failed]} failed"), TimeElapsedColumn(), RemainingColumn(self.remaining),
            console=console, transient=False)
        self._task: TaskID = self._progress.add_task("runs", total=total, completed=already, failed=failed)

    def advance(self, ok: bool) -> None:
        """Count one finished run."""
        self.done += 1
        if not ok:
            self.failed += 1
        self.remaining.finished(time.monotonic())
        self._progress.update(self._task, advance=1, failed=self.failed)

    def __enter__(self) -> SweepProgress:
        if self._shown:
            self._progress.start()
        return self

    def __exit__(self, kind: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        if self._shown:
            self._progress.stop()
