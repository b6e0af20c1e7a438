"""Per-run seeds: child ``index`` of the sweep's root :class:`numpy.random.SeedSequence`.

A run's seed depends only on the sweep's root seed and the run's index, never on which worker runs
it or in which order, so serial, process-pool and Dask sweeps give identical per-run results.
"""

from __future__ import annotations

import numpy as np

#: Seeds are kept below 2**63 (the scenario schema's bound and SQLite's INTEGER range).
SEED_BITS = 63


def run_seed(root: int, index: int) -> int:
    """The seed of run ``index``: ``SeedSequence(root).spawn(index + 1)[index]`` reduced to 63 bits.

    ``SeedSequence(root, spawn_key=(index,))`` is exactly that child, built without spawning the
    ``index`` children before it.

    Parameters
    ----------
    root : int
        The sweep's root seed (non-negative).
    index : int
        The run index (non-negative).
    """
    if root < 0 or index < 0:
        raise ValueError(f"root seed and run index must be non-negative (got {root}, {index})")
    child = np.random.SeedSequence(root, spawn_key=(index,))
    word = int(child.generate_state(1, np.uint64)[0])
    return word >> (64 - SEED_BITS)
