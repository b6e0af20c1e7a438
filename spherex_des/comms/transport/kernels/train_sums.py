"""Per-message sums over a FIFO train, computed on runs of one message (pure numpy).

A node's queue holds each message's packets in long runs (a message is queued whole, and packets of
other messages come between runs only where flows merge), so the engine keeps, per train, the runs
of equal message id and the running sum of the packets' service times.  The airtime of any stretch of
packets is then a difference of two running sums, and the failed attempts live only at the few
retried packets: a train of long runs costs the order of its runs and retried packets, not of its
packets.  Where flows merged and messages alternate packet by packet, runs are as many as packets and
the sums are taken packet by packet instead.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

IntArray = npt.NDArray[np.int64]
FloatArray = npt.NDArray[np.float64]

#: Trains with at most this many runs are summed in plain Python (a numpy call costs more than a run).
FEW_RUNS = 16


def message_runs(msg: IntArray) -> tuple[IntArray, IntArray]:
    """Starts and ends (exclusive) of the maximal runs of equal values in ``msg``."""
    if msg.size == 0:
        empty = np.empty(0, dtype=np.int64)
        return empty, empty
    change = np.empty(msg.size + 1, dtype=bool)
    change[0] = change[-1] = True
    np.not_equal(msg[1:], msg[:-1], out=change[1:-1])
    edges = np.flatnonzero(change)
    return edges[:-1], edges[1:]


def one_run(n: int) -> tuple[IntArray, IntArray]:
    """:func:`message_runs` of ``n >= 1`` packets of one message: the one run ``0..n-1`` (without comparing them)."""
    return _RUN_AT_ZERO, np.array([n], dtype=np.int64)


_RUN_AT_ZERO = np.zeros(1, dtype=np.int64)
_RUN_AT_ZERO.flags.writeable = False   # shared by every train of one run


@dataclass(frozen=True)
class Sums:
    """Per-message sums over the first ``n`` packets of a train (arrays over :attr:`ids`, ascending).

    The *last* packet of a message is its first packet among the candidates given; *up to* includes
    it, *after* is strictly after it; both are empty (zero) for a message without a last packet.

    Attributes
    ----------
    ids : list of int
        Messages with packets among the first ``n``.
    airtime_s, retx, airtime_upto_s, retx_upto, airtime_after_s, retx_after : list of float
        Airtime (s) and failed attempts: all, up to the last packet, after it.
    n_after : list of int
        Packets after the last one.
    counted : list of int
        Packets not flagged (all packets less the flagged ones).
    last : list of int
        Index of the last packet (-1: none among the first ``n``).
    """

    ids: list[int]
    airtime_s: list[float]
    retx: list[float]
    airtime_upto_s: list[float]
    retx_upto: list[float]
    airtime_after_s: list[float]
    retx_after: list[float]
    n_after: list[int]
    counted: list[int]
    last: list[int]


def message_sums(msg: IntArray, service_s: FloatArray, run_start: IntArray, run_end: IntArray, run_msg: IntArray,
                 cum_s: FloatArray, n: int, retry_index: IntArray, retry_extra: IntArray, lasts: IntArray,
                 last_msg: IntArray, flagged_msg: IntArray) -> Sums:
    """Sums per message over the first ``n`` packets of a train (see :class:`Sums`).

    Where flows merged, messages alternate packet by packet and runs are as many as packets: then
    the sums are taken packet by packet (``np.bincount`` over the messages) instead of run by run.

    Parameters
    ----------
    msg : ndarray of int
        Message of each packet of the train.
    service_s : ndarray
        Service time of each packet, s.
    run_start, run_end, run_msg : ndarray of int
        The train's runs of one message (:func:`message_runs`) and the message of each.
    cum_s : ndarray
        Running sum of the service times with a leading zero (length packets + 1), s.
    n : int
        Packets summed (a prefix of the train).
    retry_index, retry_extra : ndarray of int
        Positions of the packets with failed attempts (increasing) and how many failed.
    lasts, last_msg : ndarray of int
        Candidate last packets (increasing positions) and their messages.
    flagged_msg : ndarray of int
        The message of each flagged packet among the first ``n`` (for :attr:`Sums.counted`).
    """
    if run_start.size == 1:
        return _one_run_sums(int(run_start[0]), int(run_end[0]), int(run_msg[0]), cum_s, n, retry_index, retry_extra,
                             lasts, flagged_msg)
    if run_start.size <= FEW_RUNS:
        return _few_runs_sums(run_start, run_end, run_msg, cum_s, n, retry_index, retry_extra, lasts, last_msg,
                              flagged_msg)
    if n <= 0:
        return Sums([], [], [], [], [], [], [], [], [], [])
    long_runs = 4 * run_start.size <= n
    if long_runs:
        keep = run_start < n
        rs, re, rm = run_start[keep], np.minimum(run_end[keep], n), run_msg[keep]
        lo, hi = int(rm.min()), int(rm.max())
    else:
        head = msg[:n]
        lo, hi = int(head.min()), int(head.max())
    span = hi - lo + 1
    cut = np.full(span, -1, dtype=np.int64)
    k_last = int(np.searchsorted(lasts, n)) if lasts.size else 0   # candidates are in increasing order
    li, lm = lasts[:k_last], last_msg[:k_last]
    if li.size:   # the earliest candidate of each message
        first = np.full(span, n, dtype=np.int64)
        np.minimum.at(first, lm - lo, li)
        cut = np.where(first < n, first, -1)
    if long_runs:   # sum run by run
        c = cut[rm - lo]
        split = np.where(c >= 0, np.clip(c + 1, rs, re), re)   # runs' ends of the part up to the last packet
        idx = rm - lo
        count = np.bincount(idx, weights=(re - rs).astype(np.float64), minlength=span)
        present = np.flatnonzero(count)
        has_last = cut[present] >= 0
        per_run = np.stack([cum_s[split] - cum_s[rs], cum_s[re] - cum_s[split],
                            np.where(c >= 0, re - split, 0).astype(np.float64)])
        up_raw, after_raw, n_after_raw = (np.bincount(idx, weights=w, minlength=span)[present] for w in per_run)
        airtime_total = (up_raw + after_raw).tolist()
        airtime_upto = np.where(has_last, up_raw, 0.0).tolist()
        airtime_after = np.where(has_last, after_raw, 0.0).tolist()
        n_after = n_after_raw.tolist()
    else:   # interleaved: packet by packet, the prefix up to each last packet in stretches between them
        idx = head - lo
        count = np.bincount(idx, minlength=span).astype(np.float64)
        total = np.bincount(idx, weights=service_s[:n], minlength=span)
        up = np.zeros(span)
        n_up = np.zeros(span)
        finishing = np.flatnonzero(cut >= 0)
        acc_w = np.zeros(span)
        acc_n = np.zeros(span)
        prev = 0
        for m_off, c_m in sorted(zip(finishing.tolist(), (cut[finishing] + 1).tolist(), strict=True),
                                 key=lambda pair: pair[1]):
            if c_m > prev:   # the packets between the previous last packet and this one
                part = idx[prev:c_m]
                acc_w += np.bincount(part, weights=service_s[prev:c_m], minlength=span)
                acc_n += np.bincount(part, minlength=span)
                prev = c_m
            up[m_off], n_up[m_off] = acc_w[m_off], acc_n[m_off]
        present = np.flatnonzero(count)
        has_last = cut[present] >= 0
        airtime_total = total[present].tolist()
        airtime_upto = up[present].tolist()
        airtime_after = np.where(has_last, total[present] - up[present], 0.0).tolist()
        n_after = np.where(has_last, count[present] - n_up[present], 0.0).tolist()

    def by_msg(values: FloatArray, at: IntArray) -> list[float]:
        out: list[float] = np.bincount(at, weights=values, minlength=span)[present].tolist()
        return out

    r_idx = retry_index[:int(np.searchsorted(retry_index, n))] if retry_index.size else retry_index
    if r_idx.size:
        r_extra = retry_extra[:r_idx.size].astype(np.float64)
        r_m = msg[r_idx] - lo
        r_cut = cut[r_m]
        r_upto = (r_cut >= 0) & (r_idx <= r_cut)
        r_after = (r_cut >= 0) & (r_idx > r_cut)
        retx = by_msg(r_extra, r_m)
        retx_upto, retx_after = by_msg(r_extra * r_upto, r_m), by_msg(r_extra * r_after, r_m)
    else:
        retx = retx_upto = retx_after = [0.0] * present.size
    counted = count[present]
    if flagged_msg.size:
        counted = counted - np.bincount(flagged_msg - lo, minlength=span)[present]
    return Sums(
        ids=(present + lo).tolist(),
        airtime_s=airtime_total,
        retx=retx, airtime_upto_s=airtime_upto, retx_upto=retx_upto,
        airtime_after_s=airtime_after, retx_after=retx_after,
        n_after=[int(x) for x in n_after],
        counted=[int(x) for x in counted.tolist()],
        last=cut[present].tolist(),
    )


def _one_run_sums(a: int, b: int, m: int, cum_s: FloatArray, n: int, retry_index: IntArray, retry_extra: IntArray,
                  lasts: IntArray, flagged_msg: IntArray) -> Sums:
    """:func:`message_sums` for a train of one message (the usual train: a node sending what it holds).

    The same sums as :func:`_few_runs_sums` with one run (``tests/unit/test_comms_train_sums.py`` compares
    them), without its per-run bookkeeping: every candidate last packet is the message's.
    """
    b = min(b, n)
    if a >= n:
        return Sums([], [], [], [], [], [], [], [], [], [])
    cut = int(lasts[0]) if lasts.size and int(lasts[0]) < n else -1
    split = min(max(cut + 1, a), b) if cut >= 0 else b
    c0, c1, cs = cum_s[[a, b, split]].tolist()
    retx = retx_upto = retx_after = 0.0
    sel = int(np.searchsorted(retry_index, n)) if retry_index.size else 0
    if sel:
        idx = retry_index[:sel]
        extra = retry_extra[:sel]
        inside = idx >= a
        retx = float(extra[inside].sum())
        if cut >= 0:
            retx_upto = float(extra[inside & (idx <= cut)].sum())
            retx_after = float(extra[inside & (idx > cut)].sum())
    has_cut = cut >= 0
    return Sums(
        ids=[m], airtime_s=[(cs - c0) + (c1 - cs)], retx=[retx],
        airtime_upto_s=[cs - c0 if has_cut else 0.0], retx_upto=[retx_upto],
        airtime_after_s=[c1 - cs if has_cut else 0.0], retx_after=[retx_after],
        n_after=[b - split if has_cut else 0], counted=[b - a - int(flagged_msg.size)], last=[cut],
    )


def _few_runs_sums(run_start: IntArray, run_end: IntArray, run_msg: IntArray, cum_s: FloatArray, n: int,
                   retry_index: IntArray, retry_extra: IntArray, lasts: IntArray, last_msg: IntArray,
                   flagged_msg: IntArray) -> Sums:
    """:func:`message_sums` for a train of few runs, run by run in Python (same sums)."""
    runs = [(a, min(b, n), m) for a, b, m in zip(run_start.tolist(), run_end.tolist(), run_msg.tolist(), strict=True)
            if a < n]
    if not runs:
        return Sums([], [], [], [], [], [], [], [], [], [])
    cut: dict[int, int] = {}
    for i, m in zip(lasts.tolist(), last_msg.tolist(), strict=True):
        if i < n and m not in cut:   # increasing positions: the first is the earliest
            cut[m] = i
    splits = [min(max(cut[m] + 1, a), b) if m in cut else b for a, b, m in runs]
    points = [a for a, _, _ in runs] + [b for _, b, _ in runs] + splits
    at = cum_s[points].tolist()
    k = len(runs)
    rows: dict[int, list[float]] = {}   # message: [up, after, n_after, count]
    for j, (a, b, m) in enumerate(runs):
        row = rows.setdefault(m, [0.0, 0.0, 0.0, 0.0])
        c0, c1, cs = at[j], at[k + j], at[2 * k + j]
        row[0] += cs - c0
        row[1] += c1 - cs
        if m in cut:
            row[2] += b - splits[j]
        row[3] += b - a
    ids = sorted(rows)
    retx = dict.fromkeys(ids, 0.0)
    retx_upto = dict.fromkeys(ids, 0.0)
    retx_after = dict.fromkeys(ids, 0.0)
    sel = int(np.searchsorted(retry_index, n)) if retry_index.size else 0
    if sel:
        starts = [a for a, _, _ in runs]
        which = np.searchsorted(run_start[:k], retry_index[:sel], side="right") - 1
        for i, j, extra in zip(retry_index[:sel].tolist(), which.tolist(), retry_extra[:sel].tolist(), strict=True):
            m = runs[j][2] if 0 <= j < k and i >= starts[j] else -1
            if m < 0:
                continue
            retx[m] += extra
            if m in cut:
                if i <= cut[m]:
                    retx_upto[m] += extra
                else:
                    retx_after[m] += extra
    counted = {m: int(rows[m][3]) for m in ids}
    for m in flagged_msg.tolist():
        counted[m] -= 1
    return Sums(
        ids=ids,
        airtime_s=[rows[m][0] + rows[m][1] for m in ids],
        retx=[retx[m] for m in ids], airtime_upto_s=[rows[m][0] if m in cut else 0.0 for m in ids],
        retx_upto=[retx_upto[m] for m in ids],
        airtime_after_s=[rows[m][1] if m in cut else 0.0 for m in ids],
        retx_after=[retx_after[m] for m in ids],
        n_after=[int(rows[m][2]) for m in ids], counted=[counted[m] for m in ids],
        last=[cut.get(m, -1) for m in ids],
    )
