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
    if ready_s.size == 0:
        return np.empty(0)
    total = np.cumsum(service_s)
    before = total - service_s
    start_bound = np.maximum.accumulate(np.maximum(ready_s - before, free_at_s))
    out: FloatArray = total + start_bound
    return out


def fifo_departures_loop(ready_s: list[float], service_s: list[float], free_at_s: float) -> list[float]:
    """The same recursion one packet at a time (the reference the closed form is tested against)."""
    out: list[float] = []
    last = free_at_s
    for r, s in zip(ready_s, service_s, strict=True):
        last = max(r, last) + s
        out.append(last)
    return out


def first_index_by_id(ids: IntArray) -> dict[int, int]:
    """Index of the first occurrence of each distinct id (small non-negative integers)."""
    if ids.size == 0:
        return {}
    lo = int(ids.min())
    first = np.full(int(ids.max()) - lo + 1, ids.size, dtype=np.int64)
    np.minimum.at(first, ids - lo, np.arange(ids.size, dtype=np.int64))
    present = np.flatnonzero(first < ids.size)
    return dict(zip((present + lo).tolist(), first[present].tolist(), strict=True))


class GroupSums:
    """Per-id sums of several weight arrays over one id array, in one pass each (``np.bincount``).

    The sums add the entries in index order, exactly as a loop over the entries would, and a masked
    weight (``w * mask``) gives the same sums as summing the masked entries alone.

    Parameters
    ----------
    ids : ndarray
        Non-negative integer ids (message numbers).
    """

    def __init__(self, ids: IntArray) -> None:
        self.lo = int(ids.min()) if ids.size else 0
        self._idx = ids - self.lo
        self.counts: IntArray = np.bincount(self._idx).astype(np.int64)
        present = np.flatnonzero(self.counts)
        self.present: list[int] = (present + self.lo).tolist()
        self._present = present

    def sums(self, weights: FloatArray) -> FloatArray:
        """Sum of ``weights`` per id, indexed by ``id - lo``."""
        out = np.bincount(self._idx, weights=weights, minlength=self.counts.size)
        return np.asarray(out, dtype=np.float64)

    def as_dict(self, weights: FloatArray) -> dict[int, float]:
        """Sum of ``weights`` per present id."""
        return dict(zip(self.present, self.sums(weights)[self._present].tolist(), strict=True))


def cut_after_last(ids: IntArray, seq: IntArray, last_seq: IntArray, ok: BoolArray) -> IntArray:
    """Index, per entry, of the first entry of its id whose ``seq`` is the id's last (-1 if none).

    ``last_seq[id]`` is the sequence number of each id's last packet (-1 for ids to ignore) and
    ``ok`` masks the entries that may count as that last packet.  One pass, whatever the number of ids.
    """
    n = ids.size
    cut = np.full(last_seq.size, -1, dtype=np.int64)
    if n == 0:
        return np.empty(0, np.int64)
    hit = np.flatnonzero((seq == last_seq[ids]) & ok)
    if 0 < hit.size <= 64:   # few hits: one per message at most
        for i, m in zip(hit.tolist(), ids[hit].tolist(), strict=True):
            if cut[m] < 0:
                cut[m] = i
    elif hit.size:
        uniq, first = np.unique(ids[hit], return_index=True)
        cut[uniq] = hit[first]
    out: IntArray = cut[ids]
    return out
