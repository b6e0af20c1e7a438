"""The sweep progress bar: runs done and failed, elapsed time and an ETA."""

from __future__ import annotations

from types import TracebackType

from rich.console import Console
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TaskID,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)


class SweepProgress:
    """A rich progress bar for ``total`` runs, ``already`` of which were stored before (resume).

    Parameters
    ----------
    console : Console
        Where the bar is drawn (nothing is drawn when it is not a terminal).
    total : int
        Runs in the sweep.
    already : int
        Runs already stored; the ETA counts only the runs of this invocation.
    failed : int
        Failed runs among ``already``.
    """

    def __init__(self, console: Console, total: int, already: int = 0, failed: int = 0) -> None:
        self.done = already
        self.failed = failed
        self._progress = Progress(
            TextColumn("[bold]sweep"), BarColumn(), MofNCompleteColumn(),
            TextColumn("[red]{task.fields[failed]} failed"), TimeElapsedColumn(), TextColumn("ETA"),
            TimeRemainingColumn(), console=console, transient=False)
        self._task: TaskID = self._progress.add_task("runs", total=total, completed=already, failed=failed)

    def advance(self, ok: bool) -> None:
        """Count one finished run."""
        self.done += 1
        if not ok:
            self.failed += 1
        self._progress.update(self._task, advance=1, failed=self.failed)

    def __enter__(self) -> SweepProgress:
        self._progress.start()
        return self

    def __exit__(self, kind: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self._progress.stop()
