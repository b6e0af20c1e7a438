"""The packet engines' node queue against a plain list of packets (the reference it stands for)."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from spherex_des.comms.transport.kernels.packet_queue import NodeQueue

# an operation: ("one", msg) append one packet; ("many", msg, k) append k packets; ("drop", k) drop the first k;
# ("remove", msg) remove every packet of a message
OPS = st.lists(st.one_of(
    st.tuples(st.just("one"), st.integers(1, 4)),
    st.tuples(st.just("many"), st.integers(1, 4), st.integers(1, 6)),
    st.tuples(st.just("drop"), st.integers(0, 5)),
    st.tuples(st.just("remove"), st.integers(1, 4)),
), max_size=30)


@settings(max_examples=200, deadline=None)
@given(OPS)
def test_queue_is_a_fifo_of_packets(ops: list[tuple[object, ...]]) -> None:
    q = NodeQueue()
    ref: list[tuple[int, int, float]] = []
    seq = 0
    for op in ops:
        if op[0] == "one":
            m = int(op[1])  # type: ignore[call-overload]
            q.append(m, seq, 1024.0, 0.0)
            ref.append((m, seq, 1024.0))
            seq += 1
        elif op[0] == "many":
            m, k = int(op[1]), int(op[2])  # type: ignore[call-overload]
            bits = np.full(k, 1024.0)
            bits[-1] = 100.0 + k
            q.append_arrays(np.full(k, m, np.int64), np.arange(seq, seq + k, dtype=np.int64), bits)
            ref.extend((m, s, float(b)) for s, b in zip(range(seq, seq + k), bits.tolist(), strict=True))
            seq += k
        elif op[0] == "drop":
            k = min(int(op[1]), len(ref))  # type: ignore[call-overload]
            q.drop_front(k)
            del ref[:k]
        else:
            m = int(op[1])  # type: ignore[call-overload]
            want = sum(1 for p in ref if p[0] == m)
            assert q.remove_message(m) == want
            ref = [p for p in ref if p[0] != m]
        msg, sq, bits = q.expand(len(ref) + 3)
        assert list(zip(msg.tolist(), sq.tolist(), bits.tolist(), strict=True)) == ref
        for limit in (0, 1, len(ref) // 2, len(ref)):   # prefixes: within the first chunk (views) or across chunks
            msg, sq, bits = q.expand(limit)
            assert list(zip(msg.tolist(), sq.tolist(), bits.tolist(), strict=True)) == ref[:limit]
        assert len(q) == len(ref)
        assert q.total_bits() == sum(p[2] for p in ref)
        counts: dict[int, int] = {}
        for p in ref:
            counts[p[0]] = counts.get(p[0], 0) + 1
        assert q.counts == counts
