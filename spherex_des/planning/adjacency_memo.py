"""The link matrix of a pairwise link model, re-evaluated only in the rows of positions it has not seen (fast path).

The planner asks for the links of the whole team before every hop
(:class:`~spherex_des.planning.connectivity.LinkCheck`); between two asks one or two robots have moved and the
mover has changed places in the list, so all but a few rows are the last matrix's, permuted.
:class:`AdjacencyMemo` keeps the last positions and matrix; for the next positions it takes the rows and
columns of every position it saw last time from the last matrix and evaluates only the others
(the model's ``rows``).  The reference is the model called on the whole list.

It holds for a model whose link between two nodes is a function of their two positions alone, the same
whichever comes first: the disk model (:class:`~spherex_des.planning.connectivity.DiskModel`, a distance:
``(a - b)^2`` and ``(b - a)^2`` are the same number).  Two nodes at one spot are linked to each other but not to
themselves, so positions that repeat are evaluated in full.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import numpy.typing as npt

Positions = npt.NDArray[np.float64]
BoolMatrix = npt.NDArray[np.bool_]
#: ``rows(positions (n, 3), rows (k,)) -> (k, n)``: the rows ``rows`` of the full matrix, value for value.
RowModel = Callable[[Positions, npt.NDArray[np.int64]], BoolMatrix]

__all__ = ["AdjacencyMemo"]


class AdjacencyMemo:
    """The full link matrix of ``(n, 3)`` positions (m) from the last one's rows and the model's new rows.

    Parameters
    ----------
    rows : callable
        The model's row evaluation (see :data:`RowModel`).
    full : callable
        The model called on the whole list (the reference; used when the memo cannot help).

    Attributes
    ----------
    evaluated_rows : int
        Rows the model evaluated for the last call.
    """

    def __init__(self, rows: RowModel, full: Callable[[Positions], BoolMatrix]) -> None:
        self.rows = rows
        self.full = full
        self._index: dict[tuple[float, float, float], int] = {}
        self._adj: BoolMatrix = np.zeros((0, 0), dtype=bool)
        self.evaluated_rows = 0

    def __call__(self, positions: Positions) -> BoolMatrix:
        """The link matrix of ``positions``, value for value ``full(positions)``; a new array."""
        xyz = np.asarray(positions, dtype=float).reshape(-1, 3)
        keys = list(map(tuple, xyz.tolist()))
        n = len(keys)
        index = dict(zip(keys, range(n), strict=True))
        old = self._index
        src = [old.get(k, -1) for k in keys]
        fresh = [i for i, s in enumerate(src) if s < 0]
        if len(index) < n or not old or 2 * len(fresh) > n:   # repeated spots, or too little to keep
            adj = self.full(xyz)
            self.evaluated_rows = n
        else:
            take = np.asarray(src, dtype=np.int64)
            adj = self._adj.take(take, axis=0).take(take, axis=1)
            if fresh:
                rows = np.asarray(fresh, dtype=np.int64)
                new = np.asarray(self.rows(xyz, rows), dtype=bool)
                adj[rows, :] = new
                adj[:, rows] = new.T
            self.evaluated_rows = len(fresh)
        self._index, self._adj = index, adj.copy()
        return adj
