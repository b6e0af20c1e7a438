"""Named random streams: reproducible, independent, stable when streams are added."""

from __future__ import annotations

import numpy as np
import pytest

from spherex_des.rng import RandomStreams


def test_same_seed_same_numbers() -> None:
    a, b = RandomStreams(42), RandomStreams(42)
    assert np.array_equal(a["terrain"].random(5), b["terrain"].random(5))


def test_streams_do_not_depend_on_use_of_others() -> None:
    a, b = RandomStreams(7), RandomStreams(7)
    a["planner"].random(1000)  # drawing from one stream ...
    assert np.array_equal(a["terrain"].random(5), b["terrain"].random(5))  # ... leaves the others alone


def test_streams_differ_by_name_and_seed() -> None:
    s = RandomStreams(1)
    assert not np.array_equal(s["terrain"].random(5), s["planner"].random(5))
    assert not np.array_equal(RandomStreams(1)["terrain"].random(5), RandomStreams(2)["terrain"].random(5))


def test_unknown_stream_and_negative_seed() -> None:
    with pytest.raises(KeyError):
        RandomStreams(1)["weather"]
    with pytest.raises(ValueError):
        RandomStreams(-1)
