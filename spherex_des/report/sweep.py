"""Where sweep directories will be reported (the sweep command defines their layout).

:func:`is_sweep_dir` is the dispatch point ``spherex-des report`` consults before treating a
directory as a single run.  Until the sweep results store lands it recognises nothing, and the
command reports that the directory is not a run directory.  A sweep reporter plugs in here:
recognise the store in :func:`is_sweep_dir` and add a ``write_sweep_report(path)`` that builds
the aggregated tables and plots (using :mod:`spherex_des.report.style` for figures).
"""

from __future__ import annotations

from pathlib import Path

#: Files whose presence marks a sweep directory (filled in by the sweep store).
SWEEP_MARKERS: tuple[str, ...] = ()


def is_sweep_dir(path: Path) -> bool:
    """Whether ``path`` is a sweep results directory."""
    return any((path / name).exists() for name in SWEEP_MARKERS)
