"""SocketCAN tests: they need a real ``vcan0`` and run only where there is one.

On a machine whose kernel has no CAN they are skipped; ``tests/vm/run-in-vm`` runs them in a
throw-away guest that has one (``.ci/run`` does so on every run). On Linux with vcan loaded
they run directly: ``./dev test -m socketcan tests/socketcan``.
"""
from __future__ import annotations

import socket
from pathlib import Path

import pytest

from wheelchair_sim.protocol.bus import open_bus

CHANNEL = "vcan0"  # the shipped bus profile configs/bus/vcan0.yaml


def vcan0_missing() -> str | None:
    """Why SocketCAN tests cannot run here, or None when they can."""
    if not hasattr(socket, "AF_CAN"):
        return "no AF_CAN sockets on this platform"
    if not Path(f"/sys/class/net/{CHANNEL}").exists():
        return f"no {CHANNEL} (run them in the guest: tests/vm/run-in-vm .venv/bin/python -m pytest -m socketcan tests/socketcan)"
    try:
        with socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW) as probe:
            probe.bind((CHANNEL,))
    except OSError as error:
        return f"cannot bind a CAN socket to {CHANNEL}: {error}"
    return None


def pytest_collection_modifyitems(config, items):
    reason = vcan0_missing()
    if reason:
        skip = pytest.mark.skip(reason=reason)
        for item in items:
            if "socketcan" in item.keywords:
                item.add_marker(skip)


@pytest.fixture
def vcan0():
    """``vcan0()`` -> a new python-can bus on vcan0 through the project's profile; all shut at the end."""
    buses = []

    def open_one(**overrides):
        buses.append(open_bus(CHANNEL, **overrides))
        return buses[-1]

    yield open_one
    for bus in buses:
        bus.shutdown()


@pytest.fixture
def report(capsys):
    """``report(text)``: one line of a measured figure, shown in the test run's output."""
    def say(text: str) -> None:
        with capsys.disabled():
            print(f"\n  measured: {text}", flush=True)
    return say
