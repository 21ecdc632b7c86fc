"""Shared fixtures: a plant factory that closes what it made; how many processes ``-n auto``
runs the tests on."""
from __future__ import annotations

import os
import signal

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


@pytest.fixture(autouse=True)
def _signal_handlers_left_as_found(request):
    """A test leaves this process's SIGINT and SIGTERM handling as it found it: a handler left
    behind (SIGINT ignored, say) is inherited by every process a later test starts, whose
    Ctrl-C it then swallows."""
    before = {sig: (signal.getsignal(sig), _ignored(sig)) for sig in (signal.SIGINT, signal.SIGTERM)}
    yield
    after = {sig: (signal.getsignal(sig), _ignored(sig)) for sig in before}
    changed = {signal.Signals(sig).name: (before[sig], after[sig]) for sig in before if after[sig] != before[sig]}
    assert not changed, f"{request.node.nodeid} left signal handlers changed: {changed}"


def _ignored(sig: int) -> bool:
    """Whether the kernel has ``sig`` ignored for this process (C code can ignore a signal
    without Python's ``signal.getsignal`` knowing)."""
    with open("/proc/self/status", encoding="ascii") as status:
        mask = next(int(line.split()[1], 16) for line in status if line.startswith("SigIgn:"))
    return bool(mask >> (sig - 1) & 1)
