"""Shares with spatial reuse from a conflict matrix, in numpy (fast path of ``ofdma.reuse_shares``).

:func:`~spherex_des.comms.radio.ofdma.reuse_shares` walks each link's closed neighbourhood in Python,
O(sum of the neighbourhoods' sizes) dict and list operations per allocation.  With equal weights (the
``work_conserving`` and ``equal`` schedulers) a link's share in a neighbourhood depends only on the
neighbourhood's size and the link's place in it, so :func:`reuse_shares_matrix` looks every one up at
once in a table of the one-domain splits of the sizes that occur (each row
:func:`~spherex_des.comms.radio.ofdma.one_domain_shares`' own values) and takes the column minima: the
same floats, bit for bit (tested).  With unequal weights it hands the neighbourhoods to the reference.
It finds each link's place in a neighbourhood from its pair's offset in the row-by-row list of pairs, O(pairs);
:func:`reuse_shares_matrix_dense`, the form it replaces (kept, and tested against it), counts over the whole
``n x n`` matrix.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

from spherex_des.comms.radio.ofdma import one_domain_shares, reuse_shares

__all__ = ["reuse_shares_matrix", "reuse_shares_matrix_dense"]


def reuse_shares_matrix(weights: Sequence[float], conflict: npt.NDArray[np.bool_], units: int) -> list[float]:
    """:func:`~spherex_des.comms.radio.ofdma.reuse_shares` of the links of a conflict matrix.

    The pairs of the closed neighbourhoods are listed row by row (``np.nonzero``: row ``j``'s members in
    ascending order), so the place of link ``i`` in the neighbourhood of ``j`` is the pair's offset from the
    start of row ``j``: no running count over the whole ``n x n`` matrix (:func:`reuse_shares_matrix_dense`,
    the form it replaces, takes one), only O(pairs) work.  The same table entries and the same minima, so the
    same floats (tested against both).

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
    j_idx, i_idx = np.nonzero(hood)              # row j's members i in ascending order, row after row
    size = hood.sum(axis=1)                      # size of each closed neighbourhood (at least 1: itself)
    # the one-domain splits of the sizes that occur, end to end, and where each size's split starts
    sizes = np.unique(size)
    splits = np.concatenate([_equal_split_array(m, units, float(weights[0])) for m in sizes.tolist()])
    split_at = np.zeros(int(sizes[-1]) + 1, dtype=np.int64)
    split_at[sizes] = np.cumsum(sizes) - sizes
    # pair k of row j is link i at place k - start_j of j's neighbourhood: its share there is entry
    # split_at[size_j] + k - start_j of the splits
    row_start = np.cumsum(size) - size
    entry = np.arange(j_idx.size) + np.repeat(split_at[size] - row_start, size)
    best_arr = np.full(n, np.inf)
    np.minimum.at(best_arr, i_idx, splits[entry])
    best: list[float] = best_arr.tolist()
    return best


def reuse_shares_matrix_dense(weights: Sequence[float], conflict: npt.NDArray[np.bool_], units: int) -> list[float]:
    """:func:`reuse_shares_matrix` by a running count over the whole ``n x n`` matrix (the reference it replaces).

    The place of link ``i`` in the neighbourhood of ``j`` is ``cumsum(hood, axis=1)[j, i] - 1``: O(n^2) work
    and memory per allocation whatever the number of conflicts.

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


@functools.lru_cache(maxsize=4096)
def _equal_split_array(links: int, units: int, weight: float) -> npt.NDArray[np.float64]:
    """:func:`_equal_split` as a read-only array (kept)."""
    split = np.asarray(_equal_split(links, units, weight), dtype=float)
    split.flags.writeable = False
    return split
