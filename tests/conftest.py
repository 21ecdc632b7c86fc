"""Shared test helpers: build a plant, drive it, record what happened."""
from __future__ import annotations

import math

import pytest

from wheelchair_sim.plant import GroundTruth, Plant, PlantConfig
from wheelchair_sim.world import World


@pytest.fixture
def make_plant():
    """``make_plant(world=None, **config)`` -> a Plant closed after the test."""
    plants: list[Plant] = []

    def make(world: World | None = None, **config) -> Plant:
        plant = Plant(world, PlantConfig(**config))
        plants.append(plant)
        return plant

    yield make
    for plant in plants:
        plant.close()


def drive(plant: Plant, left: float, right: float, seconds: float) -> list[GroundTruth]:
    """Hold wheel set-points (rad/s) for ``seconds``; the ground truth after every step."""
    plant.set_wheel_speeds(left, right)
    trace = []
    for _ in range(round(seconds / plant.dt)):
        plant.step()
        trace.append(plant.truth)
    return trace


def travelled(trace: list[GroundTruth]) -> float:
    """Path length of a ground-truth trace, metres."""
    return sum(math.dist((a.x, a.y), (b.x, b.y)) for a, b in zip(trace, trace[1:]))
