"""A checker of the node contract, for any node (as gymnasium's env_checker is for envs).

``check_node(make)`` builds nodes with ``make(context)`` and checks that each one

- **beats**: over simulated seconds it sends HEARTBEAT at its period, from its own node id,
  and every frame it sends passes another node's decode path;
- **survives garbage**: frames of every kind of wrongness (unknown identifiers, wrong lengths,
  bad CRCs, remote, error and FD frames, extended identifiers, random bytes on its own
  subscribed identifiers) are counted and dropped, never raised, never reach its handlers,
  and it goes on beating;
- **honours its clock**: while its clock stands still nothing runs twice, after a jump its
  tasks run again, and it never reads the wall clock (``time.time``, ``time.monotonic``,
  ``time.perf_counter`` are made to fail while it runs).

It raises :class:`ContractViolation` naming what failed; tests call it for every node type.
"""
from __future__ import annotations

import contextlib
import random
import sys
import time
from collections.abc import Callable, Iterator
from unittest import mock

import can

from ..protocol import Received, Receiver, Rejected, dbc
from ..protocol.messages import Heartbeat
from .base import Node, RunContext


class ContractViolation(AssertionError):
    """A node that breaks the node contract; the message says how."""


class _ManualClock:
    def __init__(self) -> None:
        self.now = 0.0

    def __call__(self) -> float:
        return self.now


@contextlib.contextmanager
def _no_wall_clock(node: Node) -> Iterator[None]:
    """Fail if the node reads the wall clock (logging may: its records carry wall time)."""
    readers: list[str] = []

    def guarded(real):
        def read(*args, **kwargs):
            caller = sys._getframe(1).f_globals.get("__name__", "")
            if not caller.startswith("logging"):
                readers.append(caller)
            return real(*args, **kwargs)
        return read

    with mock.patch.object(time, "time", guarded(time.time)), \
            mock.patch.object(time, "monotonic", guarded(time.monotonic)), \
            mock.patch.object(time, "perf_counter", guarded(time.perf_counter)):
        yield
    if readers:
        raise ContractViolation(f"{node!r} read the wall clock (in {', '.join(sorted(set(readers)))}); "
                                "a node may use only its injected clock")


def _advance(node: Node, clock: _ManualClock, until: float) -> list[can.Message]:
    """Run the node's tasks up to ``until`` as a runner would; the frames it sent."""
    sent = []
    with _no_wall_clock(node):
        while node.next_due() <= until:
            clock.now = max(clock.now, node.next_due())
            node.run_due()
            sent += node.take_outbox()
        clock.now = until
        node.run_due()
        sent += node.take_outbox()
    return sent


def garbage_frames(node: Node, count: int = 300, seed: int = 0) -> list[can.Message]:
    """Frames a node must drop: every kind of wrong, and random bytes on its own identifiers."""
    rng = random.Random(seed)
    catalog = dbc.default_catalog()
    own = [catalog.by_name[name] for name in sorted(node.accepts()) if name in catalog.by_name]
    frames = [
        can.Message(arbitration_id=0x7FF, data=bytes(8), is_extended_id=False),  # unknown id
        can.Message(arbitration_id=0x12345, data=bytes(8), is_extended_id=True),
        can.Message(arbitration_id=0x701, is_remote_frame=True, dlc=8, is_extended_id=False),
        can.Message(arbitration_id=0x701, is_error_frame=True, is_extended_id=False),
        can.Message(arbitration_id=0x701, data=bytes(12), is_fd=True, is_extended_id=False),
        can.Message(arbitration_id=0x700, data=bytes(8), is_extended_id=False),  # node id 0
    ]
    for _ in range(count):
        spec = rng.choice(own)
        sender = rng.choice([i for i in range(1, 128) if i != node.node_id])
        length = rng.choice([spec.length, spec.length, rng.randrange(0, 9)])
        frames.append(can.Message(arbitration_id=dbc.frame_id(spec.function_code, sender),
                                  data=bytes(rng.randrange(256) for _ in range(length)),
                                  is_extended_id=False))
    return frames


def check_node(make: Callable[[RunContext], Node], seconds: float = 2.0) -> None:
    """Check the node contract for nodes built by ``make``; raises ContractViolation."""
    _check_heartbeat(make, seconds)
    _check_garbage(make)
    _check_clock(make)


def _build(make: Callable[[RunContext], Node]) -> tuple[Node, _ManualClock]:
    clock = _ManualClock()
    node = make(RunContext(clock))
    if not isinstance(node, Node):
        raise ContractViolation(f"{node!r} is not a Node")
    node.start()
    return node, clock


def _check_heartbeat(make, seconds: float) -> None:
    node, clock = _build(make)
    try:
        frames = _advance(node, clock, seconds)
        peer = Receiver(clock)
        beats = 0
        for frame in frames:
            result = peer.receive(frame)
            if isinstance(result, Rejected):
                raise ContractViolation(f"{node!r} sent a frame its peers reject: {result}")
            if result.node_id != node.node_id:
                raise ContractViolation(f"{node!r} sent as node {result.node_id}")
            beats += isinstance(result.message, Heartbeat)
        expected = seconds / node.heartbeat.period
        if not expected - 1 <= beats <= expected + 1:
            raise ContractViolation(f"{node!r} beat {beats} times in {seconds} s, expected about {expected:.0f}")
    finally:
        node.close()


def _check_garbage(make) -> None:
    node, clock = _build(make)
    try:
        _advance(node, clock, 0.5)
        garbage = garbage_frames(node)
        with _no_wall_clock(node):
            for frame in garbage:
                try:
                    result = node.handle(frame)
                except Exception as error:
                    raise ContractViolation(f"{node!r} raised on a garbage frame {frame}: {error!r}") from error
                if isinstance(result, Received) and not isinstance(result.message, Heartbeat):
                    # random bytes can make a valid frame only by a 1 in 256 CRC chance; such a
                    # frame is then a message like any other, handled, not an error
                    continue
        if node.stats.handler_errors:
            raise ContractViolation(f"{node!r}: garbage reached its handlers ({node.stats.handler_errors} errors)")
        if sum(node.receiver.rejections.values()) < len(garbage) * 0.9:
            raise ContractViolation(f"{node!r} did not count the garbage it dropped")
        after = _advance(node, clock, 2.0)
        if not any(frame.arbitration_id == dbc.frame_id(
                dbc.default_catalog().by_name["HEARTBEAT"].function_code, node.node_id) for frame in after):
            raise ContractViolation(f"{node!r} stopped beating after garbage")
    finally:
        node.close()


def _check_clock(make) -> None:
    node, clock = _build(make)
    try:
        _advance(node, clock, 0.3)
        runs = [task.runs for task in node._tasks]
        with _no_wall_clock(node):
            for _ in range(5):  # the clock stands still: nothing more is due
                node.run_due()
        if [task.runs for task in node._tasks] != runs or node.take_outbox():
            raise ContractViolation(f"{node!r} ran tasks while its clock stood still")
        clock.now = 10.0  # a jump (a paused process): each task runs once and catches up
        with _no_wall_clock(node):
            node.run_due()
        if node.next_due() <= clock.now:
            raise ContractViolation(f"{node!r} still has tasks due after running them")
        beats = [frame for frame in node.take_outbox()
                 if frame.arbitration_id >> dbc.FUNCTION_SHIFT
                 == dbc.default_catalog().by_name["HEARTBEAT"].function_code]
        if len(beats) != 1:
            raise ContractViolation(f"{node!r} sent {len(beats)} heartbeats after a clock jump, expected 1")
    finally:
        node.close()
