"""The team's knowledge of the cave: what has been sensed, and the frontier.

The frontier is the set of explored floor cells with an unexplored 4-neighbour.  It is kept
incrementally: a scan changes cells only inside its window, so only that window (grown by one
cell) is re-evaluated.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from spherex_des.cave.grid import FREE, OCCUPIED, UNKNOWN, CaveMap, GridGeometry


class KnownMap:
    """Per-team known map with an incrementally maintained frontier.

    Parameters
    ----------
    truth : CaveMap
        Ground truth the sensors read.
    """

    def __init__(self, truth: CaveMap) -> None:
        self.truth = truth
        self.geometry: GridGeometry = truth.geometry
        self.state = np.zeros(truth.geometry.shape, dtype=np.uint8)
        self.frontier = np.zeros(truth.geometry.shape, dtype=bool)
        self.explored_free = 0
        self.explored_cells = 0

    def reveal(self, window: tuple[slice, slice], mask: npt.NDArray[np.bool_]) -> int:
        """Mark the cells of ``mask`` inside ``window`` as sensed; return how many were new.

        Parameters
        ----------
        window : tuple of slice
            Row and column slices of the region the sensor covered.
        mask : ndarray of bool
            Cells of the window the sensor saw.
        """
        sub = self.state[window]
        new = mask & (sub == UNKNOWN)
        rock = self.truth.occupied[window]
        sub[new & rock] = OCCUPIED
        sub[new & ~rock] = FREE
        n_new = int(np.count_nonzero(new))
        self.explored_cells += n_new
        self.explored_free += int(np.count_nonzero(new & ~rock))
        self._update_frontier(window)
        return n_new

    def _update_frontier(self, window: tuple[slice, slice]) -> None:
        rows, cols = self.geometry.shape
        r0 = max(0, (window[0].start or 0) - 1)
        r1 = min(rows, (window[0].stop or rows) + 1)
        c0 = max(0, (window[1].start or 0) - 1)
        c1 = min(cols, (window[1].stop or cols) + 1)
        # pad by one more cell to see the neighbours of the border cells
        pr0, pr1, pc0, pc1 = max(0, r0 - 1), min(rows, r1 + 1), max(0, c0 - 1), min(cols, c1 + 1)
        block = self.state[pr0:pr1, pc0:pc1]
        unknown = block == UNKNOWN
        near_unknown = np.zeros_like(unknown)
        near_unknown[1:, :] |= unknown[:-1, :]
        near_unknown[:-1, :] |= unknown[1:, :]
        near_unknown[:, 1:] |= unknown[:, :-1]
        near_unknown[:, :-1] |= unknown[:, 1:]
        front = (block == FREE) & near_unknown
        self.frontier[r0:r1, c0:c1] = front[r0 - pr0 : r1 - pr0, c0 - pc0 : c1 - pc0]

    def frontier_cells(self) -> npt.NDArray[np.int64]:
        """Flat indices of the frontier cells (ascending)."""
        return np.flatnonzero(self.frontier)

    @property
    def coverage(self) -> float:
        """Explored fraction of the cave's floor."""
        total = self.truth.free_cells
        return self.explored_free / total if total else 1.0

    @property
    def explored_area_m2(self) -> float:
        """Explored floor area, m^2."""
        return self.explored_free * self.geometry.cell_area_m2
