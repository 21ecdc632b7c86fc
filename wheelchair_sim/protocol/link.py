"""The link layer: typed message -> protected frame, and the one decode path back.

``Transmitter`` (one per sending node) turns a typed message into a frame: a light
``frame.Frame`` (:meth:`Transmitter.frame`, what a node's outbox holds) or a ``can.Message``
(:meth:`Transmitter.encode`). It fills the rolling counter, the truncated MAC when a key is set
(see ``secoc``) and the CRC (see ``e2e``), all at the places the DBC gives them, through the
message's encoder compiled from the DBC (see ``codec``).

``Receiver`` (one per receiving node) turns any ``can.Message`` or ``Frame`` into either
``Received`` (a
typed message and its sender) or ``Rejected`` (a ``Reason``), counted per link in a
``LinkMonitor`` and in total. Every frame, SECOC_SYNC included, takes one path; it checks, in
order: a classic data frame, a known identifier, the DBC length, the CRC, the counter (replayed,
or a jump that the link's age does not explain as loss; with a key, the MAC over every
freshness value the age allows, by the link's ``secoc.FreshnessWindow``), then every signal
against its DBC range (and NaN for float signals), and last, with a key, a SECOC_SYNC's own MAC
before it moves its link's window. Nothing that fails is handed on, and nothing raises, with or
without a key.
"""
from __future__ import annotations

import collections
import dataclasses
import enum
import math
import typing
from collections.abc import Callable

import can

from . import dbc, e2e, secoc
from .codec import OutOfLimits
from .frame import Frame
from .link_monitor import LinkMonitor, LinkTimeouts
from .messages import CommandLink, FreshnessSync
from .settings import ProtocolSettings

Clock = Callable[[], float]
_SYNC = FreshnessSync.MESSAGE
_CRC_TABLE, _CRC_FINAL_XOR = e2e.TABLE, e2e.FINAL_XOR


class Reason(enum.Enum):
    """Why a frame was not handed on."""

    NOT_DATA_FRAME = "not a classic data frame"  # remote, error or CAN FD frame
    UNKNOWN_ID = "unknown identifier"
    WRONG_LENGTH = "wrong length"
    BAD_CRC = "bad CRC"
    REPLAYED = "replayed counter"  # the same counter (or freshness) as the last good frame
    STALE = "stale counter"  # a counter jump past max_counter_jump, or freshness not yet known
    BAD_MAC = "bad MAC"
    OUT_OF_RANGE = "signal out of range"
    NAN = "NaN"


class Received(typing.NamedTuple):
    """A good frame: its typed message, the sending node and when it arrived (a named tuple:
    one is made for every good frame, at a third of a frozen dataclass's cost)."""

    message: object
    node_id: int
    can_id: int
    timestamp: float
    counter: int | None
    lost_before: int  # frames missing just before this one (from the counter gap)
    accepted = True


@dataclasses.dataclass(frozen=True, slots=True)
class Rejected:
    """A dropped frame and why; ``message`` and ``node_id`` when the identifier was known."""

    reason: Reason
    can_id: int
    node_id: int | None
    message: str | None
    detail: str = ""
    accepted = False


class EncodeError(ValueError):
    """A message that cannot be sent as it stands (a value out of its DBC range, NaN)."""


class Transmitter:
    """Encodes one node's messages, keeping a counter and freshness value per message.

    ``freshness_start``: the first freshness value of each link. Lockstep runs pass a fixed
    value (default 0) so logs repeat; a node on a real bus with a key passes
    ``secoc.freshness_start_from_wall_clock(time.time())`` so a restart never reuses one.
    """

    def __init__(self, node_id: int, *, key: secoc.SecretKey | None = None, freshness_start: int = 0,
                 catalog: dbc.MessageCatalog | None = None, sync_period: float = 1.0,
                 sends: tuple[str, ...] = ()):
        if not 1 <= node_id <= dbc.NODE_MASK:
            raise ValueError(f"node id must be 1..{dbc.NODE_MASK}, got {node_id}")
        if not 0 <= freshness_start < secoc.FRESHNESS_LIMIT:
            raise ValueError(f"freshness_start must be 0..2**{secoc.FRESHNESS_BITS}-1")
        self.node_id = node_id
        self._key = key
        self._catalog = catalog or dbc.default_catalog()
        self._start = freshness_start
        self._next: dict[int, int] = {}  # function code -> freshness value of the next frame
        self._plans: dict[type, tuple] = {}  # typed-message class -> what ``frame`` reads (``_plan``)
        self.sync_period = sync_period
        self._last_sync: float | None = None
        # Every node may have to send ESTOP, so receivers must know its freshness beforehand.
        self._command_links = {CommandLink.ESTOP}
        unknown = sorted(set(sends) - set(CommandLink.__members__))
        if unknown:
            raise ValueError(f"sends: {', '.join(unknown)} not authenticated command messages "
                             f"({', '.join(CommandLink.__members__)})")
        self._command_links.update(CommandLink[name] for name in sends)

    def encode(self, message, timestamp: float = 0.0) -> can.Message:
        """The frame for ``message`` (a typed message from ``messages``) as a ``can.Message``."""
        return self.frame(message, timestamp).to_message()

    def frame(self, message, timestamp: float = 0.0) -> Frame:
        """The frame for ``message`` (a typed message from ``messages``)."""
        plan = self._plans.get(message.__class__) or self._plan(type(message))
        spec, values_of, encode, code, command_link, can_id, mac, crc_start = plan
        values = values_of(message)
        try:
            if spec.counter is not None:
                freshness = self._next.get(code, self._start)
                bits = encode(*values, freshness & 0xF)  # crc and mac zero
                self._next[code] = freshness + 1
                if command_link is not None:
                    self._command_links.add(command_link())
            else:  # SECOC_SYNC: its freshness is the value it carries
                freshness = message.freshness_high << secoc.TRUNCATED_BITS
                bits = encode(*values)
        except Exception:  # a value out of its DBC range, not a number, or too wide for its bits
            raise self._encode_error(spec, values) from None
        if mac is not None:
            unprotected = bits.to_bytes(spec.length, "little")
            bits = mac.put(bits, self._key.mac(secoc.mac_input(can_id, freshness, unprotected), mac.length))
        data = bits.to_bytes(spec.length, "little")
        if crc_start is not None:  # byte 0, over the rest (e2e.frame_crc, the data id's part once)
            rest = data[1:]
            crc = crc_start
            table = _CRC_TABLE
            for byte in rest:
                crc = table[crc ^ byte]
            data = bytes((crc ^ _CRC_FINAL_XOR,)) + rest
        return Frame(can_id, data, timestamp)

    def _plan(self, cls: type) -> tuple:
        """What :meth:`frame` reads for a message class, looked up once: its spec, the spec's
        ``values`` and ``encode``, function code, command link (a function giving it, or None:
        not authenticated), identifier, MAC field (None: none, or no key) and the CRC's state
        after the data id (None: no CRC)."""
        spec = self._catalog.by_class[cls]
        code = spec.function_code
        plan = self._plans[cls] = (
            spec, spec.values, spec.encode, code,
            (lambda: CommandLink(code)) if spec.authenticated else None,
            (code << dbc.FUNCTION_SHIFT) | self.node_id,
            spec.mac if self._key is not None else None,
            None if spec.crc is None else e2e.data_id_crc(spec.data_id(self.node_id)))
        return plan

    @staticmethod
    def _encode_error(spec: dbc.MessageSpec, values: tuple) -> EncodeError:
        """Why ``values`` cannot be sent. The encoder checks the DBC range itself rather than
        cantools' strict mode: the same rule, in one comparison, NaN (which compares false with
        everything) refused; this says which rule failed."""
        for check, value in zip(spec.field_checks, values):
            try:
                in_range = check.minimum <= value <= check.maximum
            except TypeError:
                return EncodeError(f"{spec.name}.{check.name} is {value!r}, not a number")
            if not in_range:
                if value != value or value in (math.inf, -math.inf):
                    return EncodeError(f"{spec.name}.{check.name} is {value}; only finite values can be sent")
                return EncodeError(f"{spec.name}.{check.name}={value} is outside its DBC range "
                                   f"[{check.minimum:g}, {check.maximum:g}]")
            if check.choices is not None and value not in check.choices:
                return EncodeError(f"{spec.name}.{check.name}={value} is none of the DBC's values")
        return EncodeError(f"{spec.name}: a value does not fit its bits")

    def sync_frames(self, timestamp: float = 0.0) -> list[can.Message]:
        """SECOC_SYNC for every command link of this node (none without a key)."""
        if self._key is None:
            return []
        frames = []
        for link in sorted(self._command_links):
            freshness = self._next.get(int(link), self._start)
            frames.append(self.encode(FreshnessSync(link, freshness >> secoc.TRUNCATED_BITS), timestamp))
        return frames

    def due_sync_frames(self, now: float) -> list[can.Message]:
        """``sync_frames`` when a sync period has passed since the last (or none was sent)."""
        if self._key is None or (self._last_sync is not None and now - self._last_sync + 1e-9 < self.sync_period):
            return []
        self._last_sync = now
        return self.sync_frames(now)


@dataclasses.dataclass(slots=True)
class _Link:
    monitor: LinkMonitor
    spec: dbc.MessageSpec
    node_id: int
    # What the decode path reads of the spec and the settings, looked up once per link:
    crc_start: int | None  # the CRC over the data id (``e2e.data_id_crc``); None: no CRC
    counter_shift: int | None  # where the 4-bit counter is; None: SECOC_SYNC, which has none
    by_freshness: bool  # an authenticated message on a keyed receiver (the MAC checks it)
    sync: bool  # a SECOC_SYNC on a keyed receiver (its MAC checked and its link moved)
    lost_after: float  # the monitor's ``timeouts.lost_after``
    last_counter: int | None = None  # unauthenticated links
    # Authenticated links with a key: the last freshness accepted, and a sync's floor.
    freshness: secoc.FreshnessWindow = dataclasses.field(default_factory=secoc.FreshnessWindow)
    # Unauthenticated links: out-of-window frames that follow each other (counter + 1 each);
    # the reference moves to them only once ``resync_after`` have come in a row.
    candidate: int | None = None
    candidate_run: int = 0


class Receiver:
    """The one decode path of a node, with a LinkMonitor per (sending node, message)."""

    def __init__(self, clock: Clock, *, key: secoc.SecretKey | None = None,
                 settings: ProtocolSettings | None = None, catalog: dbc.MessageCatalog | None = None):
        self._clock = clock
        self._key = key
        self.settings = settings or ProtocolSettings()
        self._catalog = catalog or dbc.default_catalog()
        self._max_jump = self.settings.max_counter_jump
        self._slack = self.settings.counter_slack_periods
        self._resync_after = self.settings.resync_after
        self._latency = self.settings.latency_from_timestamps
        self._links: dict[tuple[int, int], _Link] = {}
        self._by_id: dict[int, _Link] = {}  # the same links by the identifier they come on
        self.rejections: collections.Counter = collections.Counter()  # Reason -> count, all links
        self.received = 0

    # -- links -------------------------------------------------------------------------------
    def link(self, node_id: int, message: str) -> LinkMonitor:
        """The monitor of messages ``message`` from ``node_id`` (made now if never heard)."""
        spec = self._catalog.by_name[message]
        return self._link(node_id, spec).monitor

    @property
    def links(self) -> dict[tuple[int, str], LinkMonitor]:
        return {(link.monitor.node_id, link.monitor.message): link.monitor for link in self._links.values()}

    def timeouts(self, spec: dbc.MessageSpec) -> LinkTimeouts:
        override = self.settings.links.get(spec.name)
        lost = (override and override.lost_after) or self.settings.lost_after
        if override and override.stale_after:
            stale = override.stale_after
        elif spec.cycle_time is not None:
            stale = spec.cycle_time * self.settings.stale_after_periods
        else:
            stale = lost
        return LinkTimeouts(min(stale, lost), lost)

    def _link(self, node_id: int, spec: dbc.MessageSpec) -> _Link:
        key = (node_id, spec.function_code)
        link = self._links.get(key)
        if link is None:
            timeouts = self.timeouts(spec)
            monitor = LinkMonitor(node_id, spec.name, self._clock, timeouts, spec.cycle_time,
                                  self.settings.bad_mac_alarm)
            keyed = self._key is not None
            link = self._links[key] = self._by_id[dbc.frame_id(spec.function_code, node_id)] = _Link(
                monitor, spec, node_id,
                crc_start=None if spec.crc is None else e2e.data_id_crc(spec.data_id(node_id)),
                counter_shift=None if spec.counter is None else spec.counter.start,
                by_freshness=spec.authenticated and keyed, sync=spec.name == _SYNC and keyed,
                lost_after=timeouts.lost_after)
        return link

    def _link_for(self, can_id: int) -> _Link | None:
        """The link of a base-format identifier (made now if never heard), None if the
        identifier is no message of the catalogue's or names no node."""
        function_code, node_id = dbc.split_frame_id(can_id)
        spec = None if can_id >> 11 else self._catalog.by_function_code[function_code]
        if spec is None or node_id == 0:
            return None
        return self._link(node_id, spec)

    # -- the decode path ---------------------------------------------------------------------
    def receive(self, frame: can.Message | Frame) -> Received | Rejected:
        """``Received`` with a typed message, or ``Rejected`` with the reason (counted)."""
        try:
            return self._receive(frame)
        except Exception as error:  # a last guard: bad input is counted, never raised
            return self._reject(Reason.OUT_OF_RANGE, getattr(frame, "arbitration_id", -1), None, None,
                                detail=f"undecodable: {type(error).__name__}")

    def _receive(self, frame: can.Message | Frame) -> Received | Rejected:
        can_id = frame.arbitration_id
        data = frame.data
        if frame.__class__ is not Frame:  # a Frame is a classic base-format data frame
            if frame.is_error_frame or frame.is_remote_frame or frame.is_fd:
                return self._reject(Reason.NOT_DATA_FRAME, can_id, None, None)
            if frame.is_extended_id:
                return self._reject(Reason.UNKNOWN_ID, can_id, None, None)
            dlc = frame.dlc
        else:
            dlc = len(data)
        link = self._by_id.get(can_id)
        if link is None:
            link = self._link_for(can_id)
            if link is None:
                return self._reject(Reason.UNKNOWN_ID, can_id, None, None)
        spec = link.spec
        length = spec.length
        if len(data) != length or dlc != length:
            return self._reject(Reason.WRONG_LENGTH, can_id, link.node_id, spec, link, f"{len(data)} bytes")
        bits = int.from_bytes(data, "little")
        crc = link.crc_start
        if crc is not None:  # e2e.frame_crc, from the data id's part computed once per link
            table = _CRC_TABLE
            for byte in data[1:]:
                crc = table[crc ^ byte]
            if data[0] != crc ^ _CRC_FINAL_XOR:
                return self._reject(Reason.BAD_CRC, can_id, link.node_id, spec, link)
        lost = 0
        counter = None
        shift = link.counter_shift
        if shift is not None:  # every message but SECOC_SYNC, whose freshness it carries
            counter = (bits >> shift) & 0xF
            if link.by_freshness:
                result = self._check_freshness(spec, can_id, link.node_id, link, counter, bits)
            else:
                # s since the link's last good frame (read once: the clock is the frame's)
                last_good = link.monitor.last_good
                age = None if last_good is None else self._clock() - last_good
                last, cycle_time = link.last_counter, spec.cycle_time
                # _check_counter's common case in place: a live periodic link, the counter a
                # step on within the window its age explains (``_window``'s, age below lost_after)
                if (last is not None and age is not None and age < link.lost_after and cycle_time is not None
                        and 0 < (step := (counter - last) % e2e.COUNTER_MODULUS)
                        <= max(self._max_jump, math.floor(age / cycle_time + self._slack)) < e2e.COUNTER_MODULUS):
                    link.last_counter, link.candidate = counter, None
                    result = step - 1
                else:
                    result = self._check_counter(spec, can_id, link.node_id, link, counter, age)
            if result.__class__ is Rejected:
                return result
            lost = result
        try:
            values = spec.decode(bits)
        except OutOfLimits:
            reason, detail = self._check_values(spec, spec.decode_unchecked(bits)) or (Reason.OUT_OF_RANGE, "")
            return self._reject(reason, can_id, link.node_id, spec, link, detail)
        message = spec.typed(values)
        if link.sync:
            refused = self._apply_sync(message, spec, can_id, link.node_id, link, bits)
            if refused is not None:
                return refused
        timestamp = frame.timestamp
        link.monitor.record_good(lost, timestamp if self._latency else None)
        self.received += 1
        return Received(message, link.node_id, can_id, timestamp, counter, lost)

    def _window(self, spec: dbc.MessageSpec, link: _Link, age: float | None) -> int:
        """The largest counter step the link's age explains as loss: frames the sender has
        sent since the last good one if it kept its DBC period, plus ``counter_slack_periods``
        for jitter; never below ``max_counter_jump``. Event messages (ESTOP, no period) have
        no such clock: any step of the counter (1..15) is taken."""
        if spec.cycle_time is None:
            return 15
        age = min(age or 0.0, link.lost_after)
        return max(self._max_jump, math.floor(age / spec.cycle_time + self._slack))

    def _check_counter(self, spec, can_id, node_id, link: _Link, counter: int, age: float | None) -> int | Rejected:
        """Lost frames before this one, or the rejection (E2E profile 1 sequence check, with
        the window widened by ``age``, the link's: a jump that the time since the last good
        frame explains is loss, not a replay)."""
        last = link.last_counter
        if last is None or age is None or age >= link.lost_after:
            link.last_counter, link.candidate = counter, None  # first frame, or first after the link was lost
            return 0
        step = (counter - last) % e2e.COUNTER_MODULUS  # e2e.counter_delta
        window = self._window(spec, link, age)
        if step == 0 and window < e2e.COUNTER_MODULUS:
            return self._reject(Reason.REPLAYED, can_id, node_id, spec, link, f"counter {counter} again")
        if 0 < step <= window or window >= e2e.COUNTER_MODULUS:
            link.last_counter, link.candidate = counter, None
            if window < e2e.COUNTER_MODULUS:
                return step - 1
            # Past 15 frames the 4-bit counter wraps (a step of 0 may be 16): the loss nearest
            # the age is the estimate.
            elapsed = age / spec.cycle_time
            wraps = max(0 if step else 1, round((elapsed - step) / e2e.COUNTER_MODULUS))
            return step - 1 + wraps * e2e.COUNTER_MODULUS
        # Out of the window. One such frame (a forgery, a stray replay) must not cost the
        # genuine next one, so the reference stays; only ``resync_after`` frames in a row that
        # follow each other move it (a sender restart).
        if link.candidate is not None and e2e.counter_delta(counter, link.candidate) == 1:
            link.candidate_run += 1
        else:
            link.candidate_run = 1
        link.candidate = counter
        if link.candidate_run >= self._resync_after:
            link.last_counter, link.candidate = counter, None
            link.monitor.record_resync()
            return 0
        return self._reject(Reason.STALE, can_id, node_id, spec, link,
                            f"counter jumped by {step}, more than the {window} frames its age explains")

    def _check_freshness(self, spec, can_id, node_id, link: _Link, counter: int, bits: int) -> int | Rejected:
        """Lost frames before this one, or the rejection (SecOC freshness and MAC check by the
        link's freshness window, over the step the link's age explains)."""
        age = link.monitor.age
        verdict = link.freshness.admit(
            counter, lambda freshness: self._mac_ok(spec, can_id, freshness, bits),
            max_step=self._window(spec, link, age), max_jump=self._max_jump,
            link_lost=age is not None and age >= link.lost_after)
        if isinstance(verdict, secoc.Refused):
            return self._reject(Reason[verdict.refusal.name], can_id, node_id, spec, link, verdict.detail)
        if verdict.resync:
            link.monitor.record_resync()
        return verdict.lost

    def _apply_sync(self, sync: FreshnessSync, spec, can_id, node_id, link: _Link, bits: int) -> Rejected | None:
        """A SECOC_SYNC's MAC over the freshness it carries, then its link's window moved."""
        floor = sync.freshness_high << secoc.TRUNCATED_BITS
        if not self._mac_ok(spec, can_id, floor, bits):
            return self._reject(Reason.BAD_MAC, can_id, node_id, spec, link)
        target = self._link(node_id, self._catalog.by_function_code[int(sync.link)])
        if not target.freshness.sync(floor):
            return self._reject(Reason.STALE, can_id, node_id, spec, link, "freshness behind the link's")
        return None

    def _mac_ok(self, spec: dbc.MessageSpec, can_id: int, freshness: int, bits: int) -> bool:
        zeroed = bits & ~(spec.mac.mask | (spec.crc.mask if spec.crc else 0))
        expected = self._key.mac(secoc.mac_input(can_id, freshness, zeroed.to_bytes(spec.length, "little")),
                                 spec.mac.length)
        return expected == spec.mac.get(bits)

    @staticmethod
    def _check_values(spec: dbc.MessageSpec, values: tuple) -> tuple[Reason, str] | None:
        for check, value in zip(spec.field_checks, values):
            if check.is_float and value != value:
                return Reason.NAN, check.name
            if not check.minimum - check.tolerance <= value <= check.maximum + check.tolerance:
                return Reason.OUT_OF_RANGE, f"{check.name}={value}"
            if check.choices is not None and value not in check.choices:
                return Reason.OUT_OF_RANGE, f"{check.name}={value} has no meaning"
        return None

    def _reject(self, reason: Reason, can_id: int, node_id: int | None, spec: dbc.MessageSpec | None,
                link: _Link | None = None, detail: str = "") -> Rejected:
        self.rejections[reason] += 1
        if link is not None:
            link.monitor.record_rejected(reason)
        return Rejected(reason, can_id, node_id, spec.name if spec else None, detail)


__all__ = ["EncodeError", "Reason", "Received", "Receiver", "Rejected", "Transmitter"]
