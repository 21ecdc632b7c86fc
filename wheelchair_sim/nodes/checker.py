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
  ``time.perf_counter`` are made to fail while it runs);
- **survives a fuzzed bus**, without and with a key: genuine traffic with mutated and random
  frames mixed in (:class:`BusFuzzer`, :func:`fuzz_node`), and nothing raises, no handler or
  task fails, it sends only what its peers accept and goes on beating.

It raises :class:`ContractViolation` naming what failed; tests call it for every node type.
"""
from __future__ import annotations

import collections
import contextlib
import functools
import math
import random
import sys
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from unittest import mock

import can
import numpy as np

from ..protocol import Received, Receiver, Rejected, Transmitter, dbc, e2e, secoc
from ..protocol import messages as m
from ..protocol.dbc import BitField
from ..protocol.messages import CommandLink, Heartbeat, NodeType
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


def check_node(make: Callable[[RunContext], Node], seconds: float = 2.0, fuzz_frames: int = 3000,
               keyed: bool = True) -> None:
    """Check the node contract for nodes built by ``make``; raises ContractViolation.

    ``fuzz_frames``: frames of the fuzzed bus, each without and (if ``keyed``) with a key."""
    _check_heartbeat(make, seconds)
    _check_garbage(make)
    _check_clock(make)
    _check_fuzzed(make, fuzz_frames, (None, CHECK_KEY) if keyed else (None,))


#: the key :func:`check_node` fuzzes keyed nodes with (a test key, never a real one)
CHECK_KEY = secoc.SecretKey(b"wheelchair_sim check_node key...")


def _check_fuzzed(make, frames: int, keys) -> None:
    """A bus of genuine, mutated and random frames (:class:`BusFuzzer`), without and with a
    key: nothing raises, no handler or task error, it sends only what peers accept and beats."""
    if frames <= 0:
        return
    for key in keys:
        clock = _ManualClock()
        node = make(RunContext(clock, key=key))
        node.start()
        try:
            fuzz_node(node, clock, BusFuzzer(node, 0, key), frames)
        finally:
            node.close()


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



# -- fuzzing: a plausible bus, then its corruption --------------------------------------------

#: The genuine senders of the bus a :class:`BusFuzzer` makes, and what each sends (the default
#: node ids of docs/protocol.md): navigation 1, joystick 2, plant 3 (with its localisation
#: fixes), estimator 4. Every one also beats, and with a key syncs its command links.
GENUINE_SENDERS: dict[int, tuple[NodeType, tuple[str, ...]]] = {
    1: (NodeType.NAVIGATION, ("WHEEL_CMD", "STATUS")),
    2: (NodeType.JOYSTICK, ("JOYSTICK",)),
    3: (NodeType.PLANT, ("WHEEL_ODOM", "IMU", "POSE", "POSE_HEADING")),
    4: (NodeType.ESTIMATOR, ("POSE", "POSE_HEADING")),
}
#: Nodes that hold the bus key without being expected by anyone: their frames are authentic,
#: so they test what a receiver makes of a key holder it does not listen to.
KEY_HOLDERS = (90, 91)
#: The kinds of corrupt frame a :class:`BusFuzzer` mixes into the genuine traffic, with their
#: shares (normalised).
MUTATIONS: dict[str, float] = {
    "random frame": 6,  # any 11-bit identifier, any length, any bytes
    "random payload": 8,  # a message the node accepts, random bytes (the CRC mostly wrong)
    "random payload, CRC right": 12,  # the same with the CRC made right, as anyone can
    "bit flip": 8,  # a genuine frame with 1 to 3 bits flipped
    "bit flip, CRC right": 10,
    "wrong length": 5,  # a genuine frame cut short, or its DLC disagreeing with its data
    "wrong sender": 6,  # a genuine payload under another node id (its CRC is then wrong)
    "stranger": 8,  # a well-formed frame from a node nobody listens to (keyed: half hold the key)
    "replay": 8,  # one of the last 64 genuine frames again
    "counter jump": 5,  # a genuine link loses its next 1 to 19 frames (counted as they are lost)
    "secoc sync": 7,  # SECOC_SYNC, authentic or not, floors at 0, near 2**40 or anywhere
    "not a data frame": 4,  # extended identifier, remote, error and CAN FD frames
    "edge values": 10,  # signals at raw extremes (NaN, inf), from the genuine sender, link fields right
    "own id": 2,  # a frame bearing the receiver's own node id
    "estop": 0.1,  # a genuine ESTOP
}
# raw IEEE-754 patterns for float signals: quiet and signalling NaN, ±inf, -0, the smallest
# subnormal, ±the largest float, and 1e12 (STATUS.r_a's DBC maximum)
_FLOAT32_EDGES = (0x7FC00000, 0x7FA00000, 0x7F800000, 0xFF800000, 0x80000000, 0x00000001,
                  0x7F7FFFFF, 0xFF7FFFFF, 0x5368D4A5)
_FLOAT64_EDGES = (0x7FF8000000000000, 0x7FF0000000000000, 0xFFF0000000000000,
                  0x8000000000000000, 0x0000000000000001, 0x7FEFFFFFFFFFFFFF)
_COMMAND_LINK_NAMES = {int(link): link.name for link in CommandLink}
_POSE_HALVES = {"POSE": "POSE_HEADING", "POSE_HEADING": "POSE"}


@functools.lru_cache(maxsize=None)
def raw_edges(signal) -> tuple[int, ...]:
    """Raw values (the integer a frame holds) worth trying for a cantools ``signal``: the ends
    of its bit range, of its DBC range and one past them, 0 and ±1; for floats, NaN and inf."""
    if signal.is_float:
        return _FLOAT32_EDGES if signal.length == 32 else _FLOAT64_EDGES
    n = signal.length
    lowest, highest = (-(1 << (n - 1)), (1 << (n - 1)) - 1) if signal.is_signed else (0, (1 << n) - 1)
    edges = {lowest, highest, 0, max(lowest, -1), min(1, highest)}
    for physical in (signal.minimum, signal.maximum):
        if physical is not None:
            raw = round((physical - signal.offset) / signal.scale)
            edges.update(r for r in (raw - 1, raw, raw + 1) if lowest <= r <= highest)
    return tuple(sorted(edges))


def sign_frame(name: str, node_id: int, payload: int, freshness: int, key: secoc.SecretKey | None,
               timestamp: float = 0.0) -> can.Message:
    """A frame of message ``name`` from ``node_id`` whose payload signals are the bits of
    ``payload`` (the frame read as a little-endian integer; link fields ignored), with its link
    fields made as a sender makes them: the counter (the low bits of ``freshness``), the MAC
    under ``key`` (none without one) and the CRC. For SECOC_SYNC the freshness is the value it
    carries. Any raw content the DBC can hold, even out of range: the forger's view."""
    spec = dbc.default_catalog().by_name[name]
    can_id = dbc.frame_id(spec.function_code, node_id)
    bits = payload
    for field in (spec.crc, spec.counter, spec.mac):
        if field is not None:
            bits = field.put(bits, 0)
    if spec.counter is not None:
        bits = spec.counter.put(bits, freshness & 0xF)
    else:
        high = spec.dbc.get_signal_by_name("freshness_high")
        freshness = BitField(high.start, high.length).get(bits) << secoc.TRUNCATED_BITS
    if spec.mac is not None and key is not None:
        mac = key.mac(secoc.mac_input(can_id, freshness, bits.to_bytes(spec.length, "little")), spec.mac.length)
        bits = spec.mac.put(bits, mac)
    data = bytearray(bits.to_bytes(spec.length, "little"))
    if spec.crc is not None:
        data[0] = e2e.frame_crc(spec.data_id(node_id), bytes(data[1:]))
    return can.Message(arbitration_id=can_id, data=bytes(data), is_extended_id=False, timestamp=timestamp)


def payload_bits(message) -> int:
    """The payload of a typed message as the integer a frame holds (link fields zero)."""
    spec = dbc.default_catalog().by_class[type(message)]
    values = {signal.name: 0 for signal in spec.dbc.signals}
    values.update((field, getattr(message, field)) for field in spec.fields)
    return int.from_bytes(spec.dbc.encode(values, scaling=True, strict=False), "little")


@dataclass
class _Sender:
    """A node of the fuzzed bus: its Transmitter, and beside it the freshness each of its links
    has reached (the Transmitter keeps its own privately; the fuzzer signs frames of its own)."""

    node_id: int
    node_type: NodeType
    sends: tuple[str, ...]
    transmitter: Transmitter
    freshness: dict[int, int] = field(default_factory=dict)  # function code -> next frame's


class BusFuzzer:
    """A seeded stream of frames for one node under test: a plausible bus, and its corruption.

    The genuine senders (:data:`GENUINE_SENDERS`, each a :class:`Transmitter` keyed like the
    node) drive a chair on the node's clock: the stick holds neutral for 1.2 s, then pushes for
    1.8 s, and again (the neutral spell outlasts the SecOC sync period, 1 s, as a person waits
    for the chair to be ready: a command link a storm left without freshness is synchronised
    again before the push); the pose, odometry, IMU and wheel commands follow it; every sender beats
    and, with a key, syncs its command links. :meth:`tick` returns the genuine frames due and
    ``mutations`` corrupt ones of the kinds in :data:`MUTATIONS`, shuffled together. All of it
    comes from one ``numpy.random.Generator`` seeded with ``seed``: a failure reproduces from
    the seed alone.

    ``authentic`` holds every frame signed with the bus key as ``(identifier, data)``;
    ``by_kind`` counts the frames made by kind ("genuine" or a mutation).
    """

    # The neutral spell outlasts a keyed link's resync (its next SECOC_SYNC, at most the 1 s
    # sync period, plus the stale watchdog): a link lost in a storm is back before the person
    # pushes, so the node hears the neutral it needs before it drives again.
    NEUTRAL_SPELL = 1.2  # s
    PUSH_SPELL = 1.8  # s
    #: Any valid ESTOP stops the chair until it stands with the stick released, and without a
    #: key anyone can make one: at a fair share a chair under fuzzing would never move, and
    #: the paths that must not move it would go untried. So corrupt frames are ESTOP at this
    #: fraction of their fair share.
    ESTOP_SHARE = 0.05
    WHEEL_RADIUS, HALF_TRACK, TICKS_PER_TURN = 0.17, 0.3, 4096  # m, m, ticks: any plausible chair

    def __init__(self, node: Node, seed: int, key: secoc.SecretKey | None = None) -> None:
        self.seed = seed
        self.rng = np.random.default_rng(seed)
        self.key = key
        self.node_id = node.node_id
        self.catalog = dbc.default_catalog()
        self._sync_period = node.settings.sync_period
        self.accepted = sorted(name for name in node.accepts() if name in self.catalog.by_name)
        self.senders = [self._sender(node_id, node_type, names)
                        for node_id, (node_type, names) in GENUINE_SENDERS.items() if node_id != node.node_id]
        self.holders = [self._sender(node_id, NodeType.OTHER, ("WHEEL_CMD", "JOYSTICK", "ESTOP"))
                        for node_id in KEY_HOLDERS]
        self.authentic: set[tuple[int, bytes]] = set()
        self.by_kind: collections.Counter = collections.Counter()
        self._recent: collections.deque[can.Message] = collections.deque(maxlen=64)
        self._kinds = list(MUTATIONS)
        shares = np.array([MUTATIONS[kind] for kind in self._kinds], dtype=float)
        self._shares = shares / shares.sum()
        self._makers = {kind: getattr(self, "_" + kind.lower().replace(",", "").replace(" ", "_"))
                        for kind in self._kinds}
        self._uniforms: list[float] = []
        self._next_uniform = 0
        self.now = 0.0
        self._pose = [0.0, 0.0, 0.0]  # x, y (m), θ (rad) of the chair the genuine frames describe
        self._stick = (0, 0)
        self._ticks = [0.0, 0.0]
        self._next_due: dict[tuple[int, str], float] = {}
        self._wrong_keys = [secoc.SecretKey(self.rng.bytes(32)) for _ in range(4)]  # none is the bus key
        self._losses: dict[tuple[int, str], int] = {}  # genuine frames still to lose, by link

    def _sender(self, node_id: int, node_type: NodeType, sends: tuple[str, ...]) -> _Sender:
        commands = {name for name in sends if self.catalog.by_name[name].authenticated}
        transmitter = Transmitter(node_id, key=self.key, sends=tuple(sorted(commands)),
                                  sync_period=self._sync_period)
        return _Sender(node_id, node_type, sends, transmitter)

    # -- the genuine bus ---------------------------------------------------------------------

    def _encode(self, sender: _Sender, message) -> can.Message:
        """``message`` through the sender's Transmitter, its freshness tracked beside it."""
        spec = self.catalog.by_class[type(message)]
        frame = sender.transmitter.encode(message, self.now)
        if spec.counter is not None:
            freshness = sender.freshness.get(spec.function_code, 0)
            sender.freshness[spec.function_code] = freshness + 1
        if self.key is not None and spec.mac is not None:
            self.authentic.add((frame.arbitration_id, bytes(frame.data)))
        return frame

    def _take_freshness(self, sender: _Sender, name: str) -> int:
        """The sender's next freshness value of ``name``, used up (its Transmitter skips it)."""
        freshness = sender.freshness.get(self.catalog.by_name[name].function_code, 0)
        self._encode_extra(sender, name)
        return freshness

    def _encode_extra(self, sender: _Sender, name: str) -> can.Message:
        """A frame of ``name`` beside the sender's periodic ones. The two halves of a pose are
        always sent together, so their counters pair (docs/protocol.md): the other half is
        made as well (and lost)."""
        frame = self._encode(sender, self._message(name, sender))
        if name in _POSE_HALVES and name in sender.sends:
            self._encode(sender, self._message(_POSE_HALVES[name], sender))
        return frame

    def _wheels(self) -> tuple[float, float]:
        v, omega = self._stick[0] / 1000, self._stick[1] / 1000  # 1 m/s and 1 rad/s at full
        return ((v - omega * self.HALF_TRACK) / self.WHEEL_RADIUS, (v + omega * self.HALF_TRACK) / self.WHEEL_RADIUS)

    def _drive(self, dt: float) -> None:
        if self.now % (self.NEUTRAL_SPELL + self.PUSH_SPELL) < self.NEUTRAL_SPELL:
            self._stick = (0, 0)
        elif self._uniform() < 0.05:
            forward, turn = self._stick
            self._stick = (min(max(forward + self._int(-150, 300), 0), 1000),
                           min(max(turn + self._int(-150, 151), -1000), 1000))
        v, omega = self._stick[0] / 1000, self._stick[1] / 1000
        x, y, theta = self._pose
        self._pose = [x + v * math.cos(theta) * dt, y + v * math.sin(theta) * dt,
                      math.remainder(theta + omega * dt, math.tau)]
        for side, wheel in enumerate(self._wheels()):
            self._ticks[side] += wheel * dt * self.TICKS_PER_TURN / math.tau

    def _message(self, name: str, sender: _Sender):
        """The message ``name`` as ``sender`` would send it now (valid: in its DBC range)."""
        v, omega = self._stick[0] / 1000, self._stick[1] / 1000
        x, y, theta = self._pose
        if name == "WHEEL_CMD":
            return m.WheelCommand(*self._wheels(), m.WheelMode.DRIVE)
        if name == "JOYSTICK":
            return m.Joystick(*self._stick)
        if name == "WHEEL_ODOM":
            return m.WheelOdometry(*(int(ticks) % m.WheelOdometry.TICK_MODULUS for ticks in self._ticks))
        if name == "IMU":
            return m.Imu(omega, 0.0, v * omega)
        if name == "POSE":
            noise = 0.01 if sender.node_type is NodeType.PLANT else 0.0  # fixes are noisy
            return m.Pose(round(x + noise * self.rng.standard_normal(), 3),
                          round(y + noise * self.rng.standard_normal(), 3))
        if name == "POSE_HEADING":
            return m.PoseHeading(max(min(theta, 3.1415), -3.1415), 0.02, 0.02, 0.005)
        if name == "STATUS":
            return m.Status(m.DriveMode.SHARED, m.Maneuver.NONE, m.Failsafe.NONE, m.FailsafeCause.NONE, 1.0)
        if name == "HEARTBEAT":
            return m.Heartbeat(sender.node_type, m.NodeState.OPERATIONAL, m.Health.OK, round(self.now, 2))
        if name == "ESTOP":
            return m.EmergencyStop(m.StopReason.TEST)
        if name == "RANGE":  # one sonar group: an echo, nothing in range, an echo
            return m.Range.of(int(self.now * 40) % 4, (1.5, math.inf, 2.0))
        raise ValueError(f"no genuine {name}")

    def genuine(self, now: float, dt: float) -> list[can.Message]:
        """The frames the genuine senders send in ``(now - dt, now]``, in sending order."""
        self.now = now
        self._drive(dt)
        frames = []
        for sender in self.senders:
            for name in ("HEARTBEAT",) + sender.sends:
                due = self._next_due.get((sender.node_id, name), 0.0)
                if now + 1e-9 >= due:
                    link = (sender.node_id, name)
                    self._next_due[link] = max(due + self.catalog.by_name[name].cycle_time, now)
                    frame = self._encode(sender, self._message(name, sender))
                    if self._losses.get(link):
                        self._losses[link] -= 1
                        self.by_kind["counter jump"] += 1  # counted as made, though never sent
                    else:
                        frames.append(frame)
            for frame in sender.transmitter.due_sync_frames(now):
                self.authentic.add((frame.arbitration_id, bytes(frame.data)))
                frames.append(frame)
        self._recent.extend(frames)
        return frames

    # -- corruption --------------------------------------------------------------------------

    def tick(self, now: float, dt: float, mutations: int) -> list[tuple[str, can.Message]]:
        """``(kind, frame)``: the genuine frames of ``(now - dt, now]`` and ``mutations`` corrupt
        ones (some kinds make a few frames), shuffled together."""
        frames = [("genuine", frame) for frame in self.genuine(now, dt)]
        for kind in self.rng.choice(len(self._kinds), size=mutations, p=self._shares):
            kind = self._kinds[kind]
            frames += [(kind, frame) for frame in self._makers[kind]()]
        frames = [frames[i] for i in self.rng.permutation(len(frames))]
        self.by_kind.update(kind for kind, _ in frames)
        return frames

    def _uniform(self) -> float:
        """The next of the generator's uniforms in [0, 1), drawn in blocks (numpy is slow one
        at a time)."""
        if self._next_uniform == len(self._uniforms):
            self._uniforms, self._next_uniform = self.rng.random(4096).tolist(), 0
        self._next_uniform += 1
        return self._uniforms[self._next_uniform - 1]

    def _int(self, low: int, high: int) -> int:
        """An integer in [low, high)."""
        return low + int(self._uniform() * (high - low))

    def _pick(self, items):
        return items[int(self._uniform() * len(items))]

    def _accepted_name(self, sync: bool = True) -> str:
        """A message the node accepts, ESTOP only at ``ESTOP_SHARE`` of its fair share."""
        names = [name for name in self.accepted if sync or name != "SECOC_SYNC"]
        if self._uniform() >= self.ESTOP_SHARE:
            names = [name for name in names if name != "ESTOP"]
        return self._pick(names)

    def _any_node_id(self) -> int:
        return self._int(1, 128)

    def _a_genuine_frame(self) -> can.Message:
        """A genuine frame to corrupt: one of the last ones sent (a copy damaged on the wire),
        or now and then a new one of any of the senders' messages."""
        if self._recent and self._uniform() < 0.8:
            return self._recent[self._int(0, len(self._recent))]
        sender = self._pick(self.senders)
        return self._encode_extra(sender, self._pick(sender.sends + ("HEARTBEAT", "ESTOP")))

    def _frame(self, can_id: int, data: bytes, **kwargs) -> can.Message:
        return can.Message(arbitration_id=can_id, data=data, is_extended_id=False, timestamp=self.now, **kwargs)

    def _random_frame(self):
        return [self._frame(self._int(0, 0x800), self.rng.bytes(self._int(0, 9)))]

    def _random_payload(self, crc_right: bool = False):
        spec = self.catalog.by_name[self._accepted_name()]
        node_id = self._any_node_id() if self._uniform() < 0.5 else self._pick(self.senders).node_id
        data = bytearray(self.rng.bytes(spec.length))
        if crc_right and spec.crc is not None:
            data[0] = e2e.frame_crc(spec.data_id(node_id), bytes(data[1:]))
        return [self._frame(dbc.frame_id(spec.function_code, node_id), bytes(data))]

    def _random_payload_crc_right(self):
        return self._random_payload(crc_right=True)

    def _bit_flip(self, crc_right: bool = False):
        frame = self._a_genuine_frame()
        bits = int.from_bytes(frame.data, "little")
        for bit in {self._int(0, 64) for _ in range(self._int(1, 4))}:
            bits ^= 1 << bit
        data = bytearray(bits.to_bytes(8, "little"))
        spec = self.catalog.by_function_code[frame.arbitration_id >> dbc.FUNCTION_SHIFT]
        if crc_right and spec.crc is not None:
            data[0] = e2e.frame_crc(spec.data_id(frame.arbitration_id & dbc.NODE_MASK), bytes(data[1:]))
        return [self._frame(frame.arbitration_id, bytes(data))]

    def _bit_flip_crc_right(self):
        return self._bit_flip(crc_right=True)

    def _wrong_length(self):
        frame = self._a_genuine_frame()
        if self._uniform() < 0.5:
            return [self._frame(frame.arbitration_id, bytes(frame.data[:self._int(0, 8)]))]
        return [self._frame(frame.arbitration_id, bytes(frame.data), dlc=self._int(0, 8), check=False)]

    def _wrong_sender(self):
        frame = self._a_genuine_frame()
        return [self._frame((frame.arbitration_id & ~dbc.NODE_MASK) | self._any_node_id(), bytes(frame.data))]

    def _stranger(self):
        """A well-formed frame of a message the node accepts from a node nobody listens to:
        with a key, half from a key holder (authentic), half under a wrong key."""
        name = self._accepted_name(sync=False)
        if self.key is not None and self._uniform() < 0.5:
            holder = self._pick(self.holders)
            frames = list(holder.transmitter.due_sync_frames(self.now))
            self.authentic.update((frame.arbitration_id, bytes(frame.data)) for frame in frames)
            return frames + [self._encode(holder, self._message(name, self._pick(self.senders)))]
        message = self._message(name, self._pick(self.senders))
        wrong_key = self._pick(self._wrong_keys) if self.key is not None else None
        return [sign_frame(name, self._any_node_id(), payload_bits(message), self._int(0, 1 << 20),
                           wrong_key, self.now)]

    def _replay(self):
        if not self._recent:
            return []
        frame = self._recent[self._int(0, len(self._recent))]
        return [self._frame(frame.arbitration_id, bytes(frame.data))]

    def _counter_jump(self):
        """A genuine link loses its next 1 to 19 frames: made, never sent, so its counter jumps."""
        sender = self._pick(self.senders)
        self._losses[(sender.node_id, self._pick(sender.sends))] = self._int(1, 20)
        return []

    def _secoc_sync(self):
        """SECOC_SYNC for a valid or an invalid link with a floor at 0, near 2**40 or anywhere:
        authentic from a key holder, followed by frames of the synced link at freshness values
        around its floor (MAC right), or under a wrong key from any node."""
        spec = self.catalog.by_name["SECOC_SYNC"]
        link_signal, high_signal = (spec.dbc.get_signal_by_name(name) for name in ("link", "freshness_high"))
        link = self._int(0, 16) if self._uniform() < 0.2 else self._pick(list(_COMMAND_LINK_NAMES))
        high_limit = 1 << high_signal.length
        high = self._pick([0, 0, 1, high_limit - 1, high_limit - 2, self._int(0, high_limit)])
        bits = BitField(high_signal.start, high_signal.length).put(BitField(link_signal.start, link_signal.length)
                                                                   .put(0, link), high)
        if self.key is None or self._uniform() < 0.5:
            wrong_key = self._pick(self._wrong_keys) if self.key is not None else None
            node_id = self._pick([sender.node_id for sender in self.senders] + [self._any_node_id()])
            return [sign_frame("SECOC_SYNC", node_id, bits, 0, wrong_key, self.now)]
        holder = self._pick(self.holders)
        frames = [sign_frame("SECOC_SYNC", holder.node_id, bits, 0, self.key, self.now)]
        self.authentic.add((frames[0].arbitration_id, bytes(frames[0].data)))
        name = _COMMAND_LINK_NAMES.get(link)
        if name is not None:
            floor = high << secoc.TRUNCATED_BITS
            payload = payload_bits(self._message(name, self._pick(self.senders)))
            for freshness in [floor + self._int(-2, 20) for _ in range(3)]:
                if freshness < 0 or (name == "ESTOP" and self._uniform() >= self.ESTOP_SHARE):
                    # no such freshness (or an ESTOP beyond its share): any counter, CRC right,
                    # MAC random
                    spec_link = self.catalog.by_name[name]
                    junk = spec_link.mac.put(spec_link.counter.put(payload, self._int(0, 16)),
                                             self._int(0, 1 << spec_link.mac.length))
                    frame = sign_frame(name, holder.node_id, junk, self._int(0, 16), None, self.now)
                else:
                    frame = sign_frame(name, holder.node_id, payload, int(freshness), self.key, self.now)
                    self.authentic.add((frame.arbitration_id, bytes(frame.data)))
                frames.append(frame)
        return frames

    def _not_a_data_frame(self):
        spec = self.catalog.by_name[self._pick(self.accepted)]
        can_id = dbc.frame_id(spec.function_code, self._pick(self.senders).node_id)
        kind = self._pick(["extended", "remote", "error", "fd"])
        if kind == "extended":
            return [can.Message(arbitration_id=self._pick([can_id, self._int(0, 1 << 29)]),
                                is_extended_id=True, data=self.rng.bytes(8), timestamp=self.now)]
        if kind == "remote":
            return [self._frame(can_id, b"", is_remote_frame=True, dlc=8)]
        if kind == "error":
            return [self._frame(can_id, b"", is_error_frame=True)]
        return [self._frame(can_id, self.rng.bytes(self._pick([8, 12, 16, 64])), is_fd=True)]

    def _edge_values(self):
        """Every payload signal at a raw extreme (or random), from the message's genuine sender
        at its next freshness: CRC, counter and, keyed, MAC right. Out-of-range values must be
        rejected; in-range ones are what a faulty but authentic sender could send."""
        candidates = [(sender, name) for sender in self.senders for name in sender.sends + ("HEARTBEAT",)]
        sent = {name for _, name in candidates}
        # what no genuine sender sends (ESTOP; STATUS when the node is the navigation) comes from
        # a key holder
        candidates += [(self.holders[0], spec.name) for spec in self.catalog
                       if spec.name not in sent and spec.name != "SECOC_SYNC"]
        if self._uniform() >= self.ESTOP_SHARE:
            candidates = [(sender, name) for sender, name in candidates if name != "ESTOP"]
        sender, name = self._pick(candidates)
        spec = self.catalog.by_name[name]
        bits = 0
        for signal in spec.dbc.signals:
            if signal.name not in dbc.LINK_FIELDS:
                raw = self._pick(raw_edges(signal)) if self._uniform() < 0.7 \
                    else self._int(0, 1 << signal.length)
                bits = BitField(signal.start, signal.length).put(bits, raw)
        key = self.key if spec.mac is not None else None
        frame = sign_frame(name, sender.node_id, bits, self._take_freshness(sender, name), key, self.now)
        if key is not None:
            self.authentic.add((frame.arbitration_id, bytes(frame.data)))
        return [frame]

    def _own_id(self):
        spec = self.catalog.by_name[self._pick(self.accepted)]
        return [self._frame(dbc.frame_id(spec.function_code, self.node_id), self.rng.bytes(spec.length))]

    def _estop(self):
        sender = next((s for s in self.senders if s.node_type is NodeType.JOYSTICK), self.holders[0])
        return [self._encode(sender, m.EmergencyStop(m.StopReason.TEST))]


class Watch:
    """What a test checks on a node while it is fuzzed (override the hooks it needs). A hook
    raises ``AssertionError`` saying what went wrong; :func:`fuzz_node` adds where and the seed."""

    def handled(self, kind: str, frame: can.Message, result: Received | Rejected | None) -> None:
        """After ``node.handle(frame)`` returned ``result``."""

    def ticked(self, now: float, sent: list[can.Message]) -> None:
        """After ``node.run_due()`` at ``now``; ``sent`` is what the node sent then."""

    def finished(self) -> None:
        """After the last frame."""


@dataclass
class FuzzReport:
    """What a fuzzed node went through: frames by kind, its rejections by reason, failures."""

    node: str
    seed: int
    keyed: bool
    frames: int = 0
    ticks: int = 0
    simulated: float = 0.0  # s on the node's clock
    by_kind: collections.Counter = field(default_factory=collections.Counter)
    rejections: dict[str, int] = field(default_factory=dict)  # Reason name -> count
    received: int = 0
    echoes: int = 0
    exceptions: int = 0  # raised out of handle() or run_due(): must be 0
    violations: int = 0  # handler or task errors, frames peers reject, a watch's complaints
    failures: list[str] = field(default_factory=list)  # the first few, in words

    MAX_FAILURES = 20

    def fail(self, text: str, exception: bool = False) -> None:
        if exception:
            self.exceptions += 1
        else:
            self.violations += 1
        if len(self.failures) < self.MAX_FAILURES:
            self.failures.append(text)


@dataclass(frozen=True)
class StormsAndCalms:
    """Corrupt frames per tick (call it with the clock's time) that alternate, a ``cycle`` (s)
    each, between a calm (``calm`` per tick; none by default) and a storm: the storms try what
    must never move the chair, the calms that a person can drive on after them (the cycle is
    the :class:`BusFuzzer`'s drive's: each calm starts with the stick at neutral)."""

    storm: int = 30
    calm: int = 0
    cycle: float = 3.0

    def cycle_of(self, now: float) -> int:
        return int(now // self.cycle)

    def is_calm(self, now: float) -> bool:
        return self.cycle_of(now) % 2 == 0

    def __call__(self, now: float) -> int:
        return self.calm if self.is_calm(now) else self.storm


def fuzz_node(node: Node, clock: Callable[[], float], fuzzer: BusFuzzer, frames: int, *,
              tick: float = 0.01, mutations_per_tick: int | Callable[[float], int] = 20,
              watches: tuple[Watch, ...] = (),
              stop_on_failure: bool = True) -> FuzzReport:
    """Feed ``node`` at least ``frames`` frames from ``fuzzer`` (the genuine ones included),
    ``tick`` seconds of its clock at a time with ``mutations_per_tick`` corrupt frames among
    them (a number, or a function of the clock's time), running its tasks after each tick, and check the
    node contract all along: nothing raises out of ``handle()`` or ``run_due()``, no handler or
    task error, every frame it sends passes a peer's decode path, it beats, it can encode what
    it means to send; and each of ``watches``. ``clock`` must have a settable ``now`` (s).

    A failure raises :class:`ContractViolation` naming the seed, the frame and what broke; with
    ``stop_on_failure=False`` failures are counted in the report instead (a campaign)."""
    report = FuzzReport(repr(node), fuzzer.seed, fuzzer.key is not None)
    peer = Receiver(clock, key=fuzzer.key, settings=node.settings)
    heartbeat_code = dbc.default_catalog().by_name["HEARTBEAT"].function_code
    beats = 0
    stats = node.stats
    where = f"{node!r}, seed {fuzzer.seed}{' with a key' if fuzzer.key is not None else ''}"

    def failed(text: str, exception: bool = False) -> None:
        text = f"{where}, at {clock():.2f} s: {text}"
        if stop_on_failure:
            raise ContractViolation(text)
        report.fail(text, exception)

    errors = (stats.handler_errors, stats.task_errors, stats.encode_errors)
    start = clock()
    step = 0
    while report.frames < frames:
        now = start + step * tick
        clock.now = now
        step += 1
        mutations = mutations_per_tick(now) if callable(mutations_per_tick) else mutations_per_tick
        for kind, frame in fuzzer.tick(now, tick, mutations):
            report.frames += 1
            try:
                result = node.handle(frame)
            except Exception as error:
                failed(f"handle() raised {error!r} on frame {report.frames} ({kind}): {frame}", exception=True)
                continue
            if stats.handler_errors != errors[0]:
                errors = (stats.handler_errors, *errors[1:])
                failed(f"a handler failed on frame {report.frames} ({kind}): {frame}")
            for watch in watches:
                try:
                    watch.handled(kind, frame, result)
                except AssertionError as error:
                    failed(f"frame {report.frames} ({kind}) {frame}: {error}")
        try:
            node.run_due()
        except Exception as error:
            failed(f"run_due() raised {error!r}", exception=True)
        if (stats.task_errors, stats.encode_errors) != errors[1:]:
            failed(f"{stats.task_errors - errors[1]} task errors and {stats.encode_errors - errors[2]} messages "
                   f"of its own it could not encode (a node must keep its outputs in their DBC range; "
                   f"its log says which) after frame {report.frames}")
            errors = (stats.handler_errors, stats.task_errors, stats.encode_errors)
        sent = node.take_outbox()
        for frame in sent:
            result = peer.receive(frame)
            if isinstance(result, Rejected):
                failed(f"it sent a frame its peers reject ({result.reason.name}): {frame}")
            beats += frame.arbitration_id >> dbc.FUNCTION_SHIFT == heartbeat_code
        for watch in watches:
            try:
                watch.ticked(now, sent)
            except AssertionError as error:
                failed(f"after its tasks ran: {error}")
    report.ticks = step
    report.simulated = clock() - start
    expected = report.simulated / node.heartbeat.period
    if beats < expected - 2:
        failed(f"it beat {beats} times in {report.simulated:.1f} s under fuzzing, expected about {expected:.0f}")
    for watch in watches:
        try:
            watch.finished()
        except AssertionError as error:
            failed(str(error))
    report.by_kind = fuzzer.by_kind.copy()
    report.rejections = {reason.name: count for reason, count in sorted(node.receiver.rejections.items(),
                                                                       key=lambda item: item[0].name)}
    report.received = node.receiver.received
    report.echoes = stats.echoes
    return report
