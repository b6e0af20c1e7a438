"""The closed-form FIFO train against the packet-by-packet recursion."""

from __future__ import annotations

import numpy as np
import pytest

from spherex_des.comms.trains import GroupSums, fifo_departures, fifo_departures_loop, first_index_by_id


@pytest.mark.parametrize("seed", range(5))
def test_closed_form_equals_recursion(seed: int) -> None:
    rng = np.random.default_rng(seed)
    n = 500
    ready = np.sort(rng.uniform(0, 50, n))
    service = rng.uniform(0.01, 0.3, n)
    got = fifo_departures(ready, service, 3.0)
    want = fifo_departures_loop(ready.tolist(), service.tolist(), 3.0)
    assert np.allclose(got, want, rtol=0, atol=1e-9)


def test_grouping_helpers() -> None:
    ids = np.array([4, 4, 7, 7, 7, 4, 9], dtype=np.int64)
    assert GroupSums(ids).as_dict(np.arange(7, dtype=float)) == {4: 0 + 1 + 5, 7: 2 + 3 + 4, 9: 6}
    assert first_index_by_id(ids) == {4: 0, 7: 2, 9: 6}
    many = np.tile(np.array([1, 2], dtype=np.int64), 100)
    assert GroupSums(many).as_dict(np.ones(200)) == {1: 100.0, 2: 100.0}


def test_group_sums_of_a_masked_weight_equal_the_sums_of_the_masked_entries() -> None:
    rng = np.random.default_rng(11)
    ids = rng.integers(3, 9, 500)
    w = rng.random(500) * 1e-3
    mask = rng.random(500) < 0.3
    got = GroupSums(ids).as_dict(w * mask)
    for m in np.unique(ids).tolist():
        alone = 0.0
        for x in w[(ids == m) & mask].tolist():   # in index order, one addition at a time
            alone += x
        assert got[m] == alone   # bit for bit


def test_first_index_by_id_on_interleaved_blocks_matches_unique() -> None:
    rng = np.random.default_rng(3)
    for n_ids in (2, 5, 40):
        ids = rng.integers(10, 10 + n_ids, 400)
        uniq, first = np.unique(ids, return_index=True)
        assert first_index_by_id(ids) == dict(zip(uniq.tolist(), first.tolist(), strict=True))
