"""Departure times of a FIFO train of packets on a constant-rate server (pure numpy).

A node sends packet ``k`` as soon as it has arrived (``ready[k]``) and the previous one has left:
``d[k] = max(ready[k], d[k-1]) + service[k]`` with ``d[-1] = free_at``.  With ``S[k]`` the running
sum of service times this max-plus recursion has the closed form
``d[k] = S[k] + max(free_at, max_{j<=k} (ready[j] - S[j-1]))``, one cumulative sum and one
cumulative maximum for the whole train.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]
BoolArray = npt.NDArray[np.bool_]


def fifo_departures(ready_s: FloatArray, service_s: FloatArray, free_at_s: float) -> FloatArray:
    """Departure times of a FIFO train, s (see the module docstring).

    Parameters
    ----------
    ready_s : ndarray
        Arrival time of each packet at the node, in queue order, s.
    service_s : ndarray
        Time each packet occupies the transmitter (all its attempts), s.
    free_at_s : float
        Earliest time the transmitter may start, s.
    """
    return fifo_departures_and_work(ready_s, service_s, free_at_s)[0]


def fifo_departures_and_work(ready_s: FloatArray, service_s: FloatArray, free_at_s: float
                             ) -> tuple[FloatArray, FloatArray]:
    """Departure times of a FIFO train (s), and the running sum of its service times with a leading zero (s).

    ``cum[k]`` is the time the transmitter spends on the first ``k`` packets, so the airtime of any
    stretch ``a..b-1`` of the train is ``cum[b] - cum[a]``.
    """
    if ready_s.size == 0:
        return np.empty(0), np.zeros(1)
    cum = np.empty(ready_s.size + 1)
    cum[0] = 0.0
    total = cum[1:]
    np.add.accumulate(service_s, out=total)   # ``np.cumsum``, without its wrapper
    slack = ready_s - cum[:-1]   # the start bound is the running maximum of max(slack, free_at)
    late = slack > free_at_s
    j = int(late.argmax()) if late.size else 0
    if not late[j]:   # no packet waits for its arrival (a node sending what it holds): the bound is free_at
        out: FloatArray = total + free_at_s
        return out, cum
    # before the first packet that waits, the running maximum is free_at; from it on, the scan (a slow ufunc)
    start_bound = np.empty_like(slack)
    start_bound[:j] = free_at_s
    np.maximum.accumulate(np.maximum(slack[j:], free_at_s), out=start_bound[j:])
    out = total + start_bound
    return out, cum


def fifo_departures_held(service_s: FloatArray, free_at_s: float) -> tuple[FloatArray, FloatArray]:
    """:func:`fifo_departures_and_work` for a train whose every packet is held at ``free_at_s`` (s).

    A node sending only what it holds: every ``ready`` is ``free_at_s``, no packet waits for its arrival
    (``free_at_s - S[k-1] <= free_at_s``), and the departures are ``S[k] + free_at_s`` -- the same floats as
    the general form, without its slack and scan (``tests/unit/test_comms_burst_kernels.py`` compares them).
    """
    if service_s.size == 0:
        return np.empty(0), np.zeros(1)
    cum = np.empty(service_s.size + 1)
    cum[0] = 0.0
    total = cum[1:]
    np.add.accumulate(service_s, out=total)   # ``np.cumsum``, without its wrapper
    out: FloatArray = total + free_at_s
    return out, cum


def fifo_departures_loop(ready_s: list[float], service_s: list[float], free_at_s: float) -> list[float]:
    """The same recursion one packet at a time (the reference the closed form is tested against)."""
    out: list[float] = []
    last = free_at_s
    for r, s in zip(ready_s, service_s, strict=True):
        last = max(r, last) + s
        out.append(last)
    return out


def first_index_by_id(ids: IntArray) -> dict[int, int]:
    """Index of the first occurrence of each distinct id (small non-negative integers), by increasing id."""
    if ids.size == 0:
        return {}
    if ids.size <= 16:   # a numpy call costs more than a few elements in Python
        first: dict[int, int] = {}
        for i, m in enumerate(ids.tolist()):
            first.setdefault(m, i)
        return dict(sorted(first.items()))
    lo = int(ids.min())
    at = np.full(int(ids.max()) - lo + 1, ids.size, dtype=np.int64)
    np.minimum.at(at, ids - lo, np.arange(ids.size, dtype=np.int64))
    present = np.flatnonzero(at < ids.size)
    return dict(zip((present + lo).tolist(), at[present].tolist(), strict=True))
