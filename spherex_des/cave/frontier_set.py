"""A set of cell indices with O(1) insert, delete and uniform random draw.

The planner draws random frontier cells many times per hop; scanning the whole grid for them
would make each draw cost grow with the map.  This set keeps the frontier's flat indices in a
dense list plus a position table (swap-with-last on delete), so membership changes cost O(1) and
a uniform draw is one random integer.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
import numpy.typing as npt


class IndexSet:
    """Dense, order-stable set of non-negative integers.

    The iteration order depends only on the sequence of inserts and deletes, so two runs that
    make the same changes draw the same elements from the same random numbers.
    """

    def __init__(self) -> None:
        self._items: list[int] = []
        self._pos: dict[int, int] = {}

    def __len__(self) -> int:
        return len(self._items)

    def __contains__(self, item: object) -> bool:
        return item in self._pos

    def add_many(self, items: Iterable[int]) -> None:
        """Insert every item not already present (in the given order)."""
        pos, arr = self._pos, self._items
        for item in items:
            if item not in pos:
                pos[item] = len(arr)
                arr.append(item)

    def extend_new(self, items: list[int]) -> None:
        """Insert ``items``, none of them present and no two alike (unchecked), in the given order.

        The same as :meth:`add_many` on such items, without the membership test per item.
        """
        start = len(self._items)
        self._items.extend(items)
        self._pos.update(zip(items, range(start, start + len(items)), strict=True))

    def discard_present(self, items: list[int]) -> None:
        """Remove ``items``, all of them present and no two alike (unchecked), in the given order.

        The same as :meth:`discard_many` on such items (each removal moves the last item into the hole).
        """
        pos, arr = self._pos, self._items
        pop_pos, pop_arr = pos.pop, arr.pop
        n = len(arr)
        for item in items:
            i = pop_pos(item)
            last = pop_arr()
            n -= 1
            if i < n:
                arr[i] = last
                pos[last] = i

    def discard_many(self, items: Iterable[int]) -> None:
        """Remove every item present (absent ones are ignored)."""
        pos, arr = self._pos, self._items
        for item in items:
            i = pos.pop(item, None)
            if i is None:
                continue
            last = arr.pop()
            if i < len(arr):
                arr[i] = last
                pos[last] = i

    def at(self, positions: npt.NDArray[np.int64]) -> npt.NDArray[np.int64]:
        """The items stored at the given dense positions (``0 <= p < len``)."""
        arr = self._items
        return np.fromiter((arr[int(p)] for p in positions), dtype=np.int64, count=len(positions))

    def sorted(self) -> npt.NDArray[np.int64]:
        """All items, ascending."""
        return np.sort(np.asarray(self._items, dtype=np.int64))
