"""The split of an OFDMA band among active links: one collision domain, and under conflicts (pure).

:func:`one_domain_shares` is the ``ofdma`` split of one collision domain (whole resource units by the
largest remainder, time-shared past as many links as units).  :func:`reuse_shares` is the split with
spatial reuse, from each link's conflicts, and :func:`first_fit` builds the schedule that shows it
feasible (see :mod:`spherex_des.comms.radio.scheduler`).  :func:`reuse_shares` is the reference of
:func:`~spherex_des.comms.radio.reuse_matrix.reuse_shares_matrix`, which the mesh uses.
"""

from __future__ import annotations

from collections.abc import Sequence

__all__ = ["FIT_TOLERANCE", "first_fit", "largest_remainder", "one_domain_shares", "reuse_shares"]

#: Band-time a link may be short of its share in :func:`first_fit` (float rounding of the pieces)
FIT_TOLERANCE = 1e-12


def largest_remainder(weights: Sequence[float], units: int) -> list[int]:
    """Split ``units`` integer units in proportion to ``weights``, at least one each.

    Requires ``len(weights) <= units``.  Ties in the remainders go to the earlier entry.
    """
    n = len(weights)
    if n == 0:
        return []
    if n > units:
        raise ValueError(f"{n} links cannot each get one of {units} units")
    spare = units - n
    total = float(sum(weights))
    ideal = [spare * (w / total if total > 0 else 1.0 / n) for w in weights]
    base = [int(x) for x in ideal]
    left = spare - sum(base)
    order = sorted(range(n), key=lambda i: (-(ideal[i] - base[i]), i))
    for i in order[:left]:
        base[i] += 1
    return [1 + b for b in base]


def one_domain_shares(weights: Sequence[float], units: int) -> list[float]:
    """The ``ofdma`` split of one collision domain: each link's share (0..1] of the band.

    With at most ``units`` links, whole units by :func:`largest_remainder` (at least one each); with more,
    the units time-shared in proportion to ``weights``.
    """
    if len(weights) <= units:
        return [ru / units for ru in largest_remainder(weights, units)]
    total = sum(weights)
    return [w / total for w in weights]


def reuse_shares(weights: Sequence[float], neighbours: Sequence[Sequence[int]], units: int) -> list[float]:
    """Shares (0..1] of the band with spatial reuse: the smallest one-domain share over the neighbourhoods.

    ``N[i]`` is link ``i`` with the links it conflicts with (``neighbours[i]``, in ascending order of
    index); ``s_H(i)`` is ``i``'s entry of :func:`one_domain_shares` of the links of ``H`` in that order.
    Link ``i`` gets ``t_i = min over j in N[i] of s_N[j](i)``.

    Feasibility: the conflicting links before ``i`` in any order hold at most
    ``sum over j in N(i) of t_j <= sum over j in N(i) of s_N[i](j) = 1 - s_N[i](i) <= 1 - t_i`` of the band
    (each ``t_j`` is at most its share in ``N[i]``, since ``i`` is in ``N[j]``, and the shares of one domain
    sum to the whole band), so each link finds its whole share free (:func:`first_fit`).  When every link
    conflicts with every other each ``N[j]`` is all of them and ``t`` is the one-domain split exactly.

    Parameters
    ----------
    weights : sequence of float
        Weight of each link (positive).
    neighbours : sequence of sequences of int
        For each link, the links it conflicts with (a symmetric relation, no self-loops).
    units : int
        Resource units of the band.
    """
    n = len(weights)
    hoods = [sorted({i, *neighbours[i]}) for i in range(n)]
    equal = all(w == weights[0] for w in weights)
    memo: dict[int, list[float]] = {}
    best = [1.0] * n
    for hood in hoods:
        if equal:
            split = memo.get(len(hood))
            if split is None:
                split = memo[len(hood)] = one_domain_shares([weights[0]] * len(hood), units)
        else:
            split = one_domain_shares([weights[j] for j in hood], units)
        for j, share in zip(hood, split, strict=True):
            if share < best[j]:
                best[j] = share
    return best


def first_fit(shares: Sequence[float], neighbours: Sequence[Sequence[int]],
              tolerance: float = FIT_TOLERANCE) -> list[list[tuple[float, float]]]:
    """A schedule of the band that gives each link its share, no two conflicting links at once (the witness).

    The band over a frame is the interval ``[0, 1)`` (the units side by side, each a slice of time-frequency);
    in order, each link takes the lowest pieces of it that no conflicting link before it holds, until it has
    its share.

    Returns
    -------
    list of lists of (start, end)
        The pieces of each link, disjoint from those of every link it conflicts with.

    Raises
    ------
    ValueError
        When a link cannot find its share free (more than ``tolerance`` short): the shares are not feasible
        in this order.
    """
    pieces: list[list[tuple[float, float]]] = []
    for i, want in enumerate(shares):
        busy = sorted(p for j in neighbours[i] if j < i for p in pieces[j])
        mine: list[tuple[float, float]] = []
        at, left = 0.0, want
        for start, end in [*busy, (1.0, 1.0)]:
            if left <= 0.0:
                break
            stop = min(at + left, start)
            if stop > at:
                mine.append((at, stop))
                left -= stop - at
            at = max(at, end)
        if left > tolerance:
            raise ValueError(f"link {i} finds {want - left} of its share {want} free")
        pieces.append(mine)
    return pieces
