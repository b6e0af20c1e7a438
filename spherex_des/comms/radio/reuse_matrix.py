"""Shares with spatial reuse from a conflict matrix, in numpy (fast path of ``ofdma.reuse_shares``).

:func:`~spherex_des.comms.radio.ofdma.reuse_shares` walks each link's closed neighbourhood in Python,
O(sum of the neighbourhoods' sizes) dict and list operations per allocation.  With equal weights (the
``work_conserving`` and ``equal`` schedulers) a link's share in a neighbourhood depends only on the
neighbourhood's size and the link's place in it, so :func:`reuse_shares_matrix` looks every one up at
once in a table of the one-domain splits of the sizes that occur (each row
:func:`~spherex_des.comms.radio.ofdma.one_domain_shares`' own values) and takes the column minima: the
same floats, bit for bit (tested).  With unequal weights it hands the neighbourhoods to the reference.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

from spherex_des.comms.radio.ofdma import one_domain_shares, reuse_shares

__all__ = ["reuse_shares_matrix"]


def reuse_shares_matrix(weights: Sequence[float], conflict: npt.NDArray[np.bool_], units: int) -> list[float]:
    """:func:`~spherex_des.comms.radio.ofdma.reuse_shares` of the links of a conflict matrix.

    Parameters
    ----------
    weights : sequence of float
        Weight of each link (positive).
    conflict : ndarray of bool, shape (n, n)
        Whether links ``i`` and ``j`` conflict (symmetric, ``False`` on the diagonal).
    units : int
        Resource units of the band.
    """
    n = len(weights)
    if n == 0:
        return []
    if any(w != weights[0] for w in weights):
        return reuse_shares(weights, [np.flatnonzero(row).tolist() for row in conflict], units)
    hood = conflict.copy()
    hood[np.arange(n), np.arange(n)] = True
    size = hood.sum(axis=1)
    place = np.cumsum(hood, axis=1) - 1          # place of link i in the neighbourhood of link j
    sizes = np.unique(size).tolist()
    table = np.full((int(sizes[-1]) + 1, int(sizes[-1])), np.inf)
    for m in sizes:
        table[m, :m] = _equal_split(m, units, float(weights[0]))
    j_idx, i_idx = np.nonzero(hood)
    best_arr = np.full(n, np.inf)
    np.minimum.at(best_arr, i_idx, table[size[j_idx], place[j_idx, i_idx]])
    best: list[float] = best_arr.tolist()
    return best


@functools.lru_cache(maxsize=4096)
def _equal_split(links: int, units: int, weight: float) -> tuple[float, ...]:
    """:func:`~spherex_des.comms.radio.ofdma.one_domain_shares` of ``links`` equal weights (kept)."""
    return tuple(one_domain_shares([weight] * links, units))
