"""Shared fixtures: a plant factory that closes what it made; how many processes ``-n auto``
runs the tests on."""
from __future__ import annotations

import os

import pytest

from wheelchair_sim.plant.simulation import Plant, PlantConfig
from wheelchair_sim.plant.world import World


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


def pytest_xdist_auto_num_workers(config) -> int:
    """``-n auto`` (``./dev test``): a process a core, at most four. Many of the tests start
    processes of their own (a launched stack is five nodes in real time, a sweep two workers),
    so more test processes than that would only crowd the cores they share."""
    return max(1, min(4, os.cpu_count() or 1))
