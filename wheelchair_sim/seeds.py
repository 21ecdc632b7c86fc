"""Every random stream of a run, derived from the scenario's one seed.

A run's randomness (the plant's sensor noise, its localisation fixes, each link impairment)
comes from numpy's :class:`~numpy.random.SeedSequence`: the scenario's seed is the entropy,
and each stream is told apart by a spawn key of the node id that owns it and the stream's
name, ``SeedSequence(seed, spawn_key=(node_id, crc32(name)))``. SeedSequence hashes entropy
and spawn key together, so no two (seed, node, stream) share a stream: seed 1 on node 3 and
seed 2 on node 2 are as unrelated as any two seeds (an arithmetic ``seed + node_id`` made
them one stream). One scenario and one seed still give one bus log.
"""
from __future__ import annotations

import zlib

import numpy as np

#: the streams a run draws from, by the name that keys them
SENSORS = "sensors"            # the plant's IMU noise, bias and bias walk
LOCALISATION = "localisation"  # the plant's simulated pose fixes
RANGE = "range"                # the plant's sonar and lidar noise and dropouts
HUMAN = "human"                # a human model's own randomness (tremor, lapses, noise)


def impairment_stream(message: str | None) -> str:
    """The stream name of a sending node's link impairment (one message, or all: ``*``)."""
    return f"impairment {message or '*'}"


def seed_sequence(seed: int, node_id: int, stream: str) -> np.random.SeedSequence:
    """The seed sequence of ``stream`` owned by node ``node_id`` in a run seeded ``seed``."""
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ValueError(f"a run's seed must be a non-negative integer, not {seed!r}")
    return np.random.SeedSequence(seed, spawn_key=(node_id, zlib.crc32(stream.encode("utf-8"))))


def generator(seed: int, node_id: int, stream: str) -> np.random.Generator:
    """A generator for ``stream`` of node ``node_id`` in a run seeded ``seed``."""
    return np.random.default_rng(seed_sequence(seed, node_id, stream))
