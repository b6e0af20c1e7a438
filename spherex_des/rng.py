"""Named random streams for one run.

All randomness of a run flows through one :class:`RandomStreams` object built from the run's
seed.  Each subsystem asks for its stream by name; a stream's seed depends only on the run seed
and the stream's name (``SeedSequence(seed, spawn_key=(crc32(name),))``, the same construction
``SeedSequence.spawn`` uses with a name-derived key instead of a counter), so adding a stream or
a robot never changes the numbers another subsystem draws: more robots do not change the terrain.
"""

from __future__ import annotations

import zlib
from typing import Final

import numpy as np

#: The subsystems that may draw random numbers; asking for any other name is a bug.
STREAM_NAMES: Final[tuple[str, ...]] = (
    "terrain",       # procedural cave generation
    "planner",       # frontier point and direction choices
    "hop_scatter",   # landing dispersion
    "comms",         # packet errors, channel draws
    "faults",        # random fault arrivals
    "localization",  # range/bearing measurement noise
    "sensing",       # sensor noise
    "relays",        # mirror pointing errors
)


class RandomStreams:
    """One seeded :class:`numpy.random.Generator` per subsystem.

    Parameters
    ----------
    seed : int
        The run's root seed (non-negative).
    """

    def __init__(self, seed: int) -> None:
        if seed < 0:
            raise ValueError(f"seed must be non-negative, got {seed}")
        self.seed = int(seed)
        self._streams: dict[str, np.random.Generator] = {}

    @staticmethod
    def seed_sequence(seed: int, name: str) -> np.random.SeedSequence:
        """Return the seed sequence of stream ``name`` under root ``seed``."""
        if name not in STREAM_NAMES:
            raise KeyError(f"unknown random stream {name!r}; known: {', '.join(STREAM_NAMES)}")
        return np.random.SeedSequence(seed, spawn_key=(zlib.crc32(name.encode("utf-8")),))

    def get(self, name: str) -> np.random.Generator:
        """Return the generator of subsystem ``name`` (created on first use)."""
        gen = self._streams.get(name)
        if gen is None:
            gen = np.random.Generator(np.random.PCG64(self.seed_sequence(self.seed, name)))
            self._streams[name] = gen
        return gen

    def __getitem__(self, name: str) -> np.random.Generator:
        return self.get(name)
