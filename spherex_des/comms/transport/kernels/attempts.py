"""Transmission attempts of a train of packets under independent packet errors (pure numpy).

Each attempt of a packet fails with probability ``per``, independently, so a packet needs a
geometric number of attempts: ``P(a = k) = per**(k - 1) (1 - per)``.  Most packets need one.  The
packets whose first attempt fails form a Bernoulli process along the train: the gaps between them
are geometric with parameter ``per``, and each of them needs ``1 + G`` attempts with ``G`` geometric
with parameter ``1 - per`` (attempts are memoryless).  Drawing the gaps and then the extra attempts
gives each packet exactly the geometric law and the packets independence, at a cost of the order of
``n per`` draws instead of ``n``.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

IntArray = npt.NDArray[np.int64]


def retried_packets(rng: np.random.Generator, per: float, n: int) -> tuple[IntArray, IntArray]:
    """Which of ``n`` packets need more than one attempt, and how many attempts they need.

    Parameters
    ----------
    rng : numpy.random.Generator
        The stream the draws come from.
    per : float
        Probability that one attempt fails, ``0 <= per < 1``.
    n : int
        Packets in the train.

    Returns
    -------
    index : ndarray of int
        Positions of the packets whose first attempt fails, increasing.
    attempts : ndarray of int
        Attempts each of them needs (at least 2), not truncated at any retry limit.
    """
    empty = np.empty(0, dtype=np.int64)
    if per <= 0.0 or n <= 0:
        return empty, empty
    found: list[IntArray] = []
    last = -1
    while last < n - 1:
        k = int(min(n, n * per * 1.25 + 8 * np.sqrt(n * per + 1.0) + 8))
        pos = last + np.cumsum(rng.geometric(per, size=k).astype(np.int64))
        if not found and pos[0] >= n:   # no failure in the whole train (the usual case on a good link)
            return empty, empty
        found.append(pos)
        last = int(pos[-1])
    index = found[0] if len(found) == 1 else np.concatenate(found)
    index = index[:int(np.searchsorted(index, n))]
    attempts = 1 + rng.geometric(1.0 - per, size=index.size).astype(np.int64)
    return index, attempts


def head_progress(done_bits: float, first_work_bits: float, first_attempt: int, bits: float,
                  max_attempts: int) -> tuple[int, float]:
    """The attempt a packet on the air is at, and the bits left of it, after ``done_bits`` were sent.

    The packet's current attempt had ``first_work_bits`` left when its transmission (re)started, at attempt
    ``first_attempt``; every later attempt sends all ``bits``.  Once the attempts run out the count stays at
    ``max_attempts`` (the engine's horizon drops the message there).

    Parameters
    ----------
    done_bits : float
        Bits sent since the transmission (re)started, bit.
    first_work_bits : float
        Bits left of the attempt in progress when it (re)started, bit.
    first_attempt : int
        Number of that attempt (1 for the first transmission).
    bits : float
        Size of the packet, bit.
    max_attempts : int
        Attempts a packet may take (``1 + arq_max_retries``).

    Returns
    -------
    attempts : int
        The attempt in progress.
    work_left_bits : float
        Bits left of it, bit, within ``[0, bits]``.
    """
    if done_bits < first_work_bits:
        attempts, work_left = first_attempt, first_work_bits - done_bits
    else:
        extra = done_bits - first_work_bits
        more = int(extra // bits)
        attempts = first_attempt + 1 + more
        work_left = bits - (extra - more * bits)
        if attempts > max_attempts:
            attempts, work_left = max_attempts, min(work_left, bits)
    return attempts, min(max(work_left, 0.0), bits)
