"""The bus's message catalogue, read from ``configs/wheelchair.dbc`` through cantools.

The DBC is the one place a frame layout lives. This module adds what a DBC cannot say by
itself, all derived from it:

- **Identifiers** follow CANopen's predefined connection set: bits 10..7 are the function code
  (which message; the DBC defines each message at node id 0), bits 6..0 the sending node's id,
  1..127. So every frame names its sender, two nodes never send the same identifier, and lower
  function codes win arbitration. ``cantools decode -m 0x780`` reads a log of this bus.
- **Link fields** are signals with reserved names: ``crc`` (byte 0), ``counter``
  (4 bits), ``mac`` (any width). Their positions come from the DBC; the link layer sets and
  reads them as bit fields of the little-endian frame, it never lays out a frame itself.
- **Data id** (E2E): the message's ``E2EDataID`` attribute times 128 plus the node id.
- **Codec**: each message's encoder and decoder compiled once from its signal definitions
  (``codec``), taking and giving the typed message's fields in order; cantools stays the
  reference they are tested against.
"""
from __future__ import annotations

import dataclasses
import enum
import functools
import operator
import typing
from pathlib import Path

import cantools
from cantools.database.can import Message, Signal

from ..config import ConfigError
from ..resources import config_path
from . import messages
from .codec import MessageCodec

FUNCTION_SHIFT = 7
NODE_MASK = 0x7F
FUNCTION_MASK = 0x780  # for ``cantools decode -m`` and python-can filters
LINK_FIELDS = ("crc", "counter", "mac")


def frame_id(function_code: int, node_id: int) -> int:
    """The 11-bit identifier of a message from ``node_id``."""
    return (function_code << FUNCTION_SHIFT) | node_id


def split_frame_id(can_id: int) -> tuple[int, int]:
    """(function code, node id) of an 11-bit identifier."""
    return can_id >> FUNCTION_SHIFT, can_id & NODE_MASK


@dataclasses.dataclass(frozen=True, slots=True)
class BitField:
    """An unsigned little-endian signal as a bit field of the frame read as one integer."""

    start: int
    length: int

    @property
    def mask(self) -> int:
        return ((1 << self.length) - 1) << self.start

    def get(self, frame: int) -> int:
        return (frame >> self.start) & ((1 << self.length) - 1)

    def put(self, frame: int, value: int) -> int:
        return (frame & ~self.mask) | ((value & ((1 << self.length) - 1)) << self.start)


@dataclasses.dataclass(frozen=True, slots=True)
class SignalCheck:
    """What a received value of one signal must satisfy (physical units, DBC range)."""

    name: str
    minimum: float
    maximum: float
    tolerance: float  # half a step, so decoding 16.383 as 16.383000000000003 is in range
    choices: frozenset[int] | None
    is_float: bool


@dataclasses.dataclass(frozen=True, slots=True)
class MessageSpec:
    """One DBC message as the link layer uses it."""

    name: str
    function_code: int
    length: int
    cycle_time: float | None  # s; None for event messages
    e2e_data_id: int
    dbc: Message
    cls: type
    fields: tuple[str, ...]  # the typed message's fields, in DBC signal order
    enums: tuple[tuple[str, type], ...]
    converters: tuple[tuple[str, type | None], ...]  # the typed message's fields in order, enum or None
    checks: tuple[SignalCheck, ...]
    crc: BitField | None
    counter: BitField | None
    mac: BitField | None
    field_checks: tuple[SignalCheck, ...]  # ``checks`` in the typed message's field order
    #: the typed message's field values, as a tuple in field order
    values: typing.Callable[[object], tuple]
    #: the payload (an integer, little-endian) of the field values in order, then the counter
    #: if the message has one; crc and mac zero; ``codec.OutOfLimits`` for a value out of its
    #: DBC range or value table (NaN included)
    encode: typing.Callable[..., int]
    #: the field values in order from the payload (an integer, little-endian);
    #: ``codec.OutOfLimits`` for one out of its range (within half a step) or table, or NaN
    decode: typing.Callable[[int], tuple]
    decode_unchecked: typing.Callable[[int], tuple]  # ``decode`` without the checks
    #: the typed message from the decoded field values (value tables as their enums)
    typed: typing.Callable[[tuple], object]

    def data_id(self, node_id: int) -> int:
        return (self.e2e_data_id << FUNCTION_SHIFT) | node_id

    @property
    def authenticated(self) -> bool:
        return self.mac is not None


class MessageCatalog:
    """Every message of the DBC, by name, function code and typed-message class."""

    def __init__(self, database: cantools.database.can.Database, source: str):
        specs = [_spec(message, source) for message in database.messages]
        self.database = database
        self.by_name = {spec.name: spec for spec in specs}
        self.by_class = {spec.cls: spec for spec in specs}
        self.by_function_code: list[MessageSpec | None] = [None] * (1 << 4)
        for spec in specs:
            if self.by_function_code[spec.function_code] is not None:
                raise ConfigError(f"{source}: {spec.name}: function code {spec.function_code} used twice")
            self.by_function_code[spec.function_code] = spec
        missing = set(messages.BY_NAME) - set(self.by_name)
        if missing:
            raise ConfigError(f"{source}: messages missing: {', '.join(sorted(missing))}")

    def __iter__(self):
        return iter(self.by_name.values())


def _spec(message: Message, source: str) -> MessageSpec:
    where = f"{source}: {message.name}"
    if message.is_extended_frame or message.frame_id & NODE_MASK or message.frame_id >> 11:
        raise ConfigError(f"{where}: must be defined at node id 0 (a multiple of 0x80 below 0x800)")
    if message.length != 8 or message.is_fd:
        raise ConfigError(f"{where}: classic 8-byte frames only")
    cls = messages.BY_NAME.get(message.name)
    if cls is None:
        raise ConfigError(f"{where}: no typed message in wheelchair_sim.protocol.messages")
    signals = {signal.name: signal for signal in message.signals}
    link = {name: _bit_field(signals[name], where) for name in LINK_FIELDS if name in signals}
    if "crc" in link and link["crc"] != BitField(0, 8):
        raise ConfigError(f"{where}: crc must be byte 0 (as E2E profile 1 places it)")
    if "counter" in link and link["counter"].length != 4:
        raise ConfigError(f"{where}: counter must be 4 bits")
    payload = [signal for signal in message.signals if signal.name not in LINK_FIELDS]
    fields = tuple(field.name for field in dataclasses.fields(cls))
    if set(fields) != {signal.name for signal in payload}:
        raise ConfigError(f"{where}: signals {sorted(s.name for s in payload)} but {cls.__name__} has {sorted(fields)}")
    hints = typing.get_type_hints(cls)
    enums = tuple((name, hints[name]) for name in fields if issubclass(hints[name], enum.IntEnum))
    attributes = message.dbc.attributes if message.dbc else {}
    data_id = attributes["E2EDataID"].value if "E2EDataID" in attributes else 0
    try:
        codec = MessageCodec(message)
    except ValueError as error:
        raise ConfigError(f"{where}: {error}") from None
    checks = {signal.name: _check(signal, where) for signal in payload}
    return MessageSpec(
        name=message.name,
        function_code=message.frame_id >> FUNCTION_SHIFT,
        length=message.length,
        cycle_time=message.cycle_time / 1000 if message.cycle_time else None,
        e2e_data_id=int(data_id),
        dbc=message,
        cls=cls,
        fields=tuple(signal.name for signal in payload),
        enums=enums,
        converters=tuple((name, dict(enums).get(name)) for name in (field.name for field in dataclasses.fields(cls))),
        checks=tuple(checks.values()),
        crc=link.get("crc"),
        counter=link.get("counter"),
        mac=link.get("mac"),
        field_checks=tuple(checks[name] for name in fields),
        values=operator.attrgetter(*fields) if len(fields) > 1 else lambda message: (getattr(message, fields[0]),),
        encode=codec.encoder(fields + (("counter",) if "counter" in link else ()),
                             [(checks[name].minimum, checks[name].maximum, checks[name].choices)
                              for name in fields]),
        decode=codec.decoder(fields, [(checks[name].minimum - checks[name].tolerance,
                                       checks[name].maximum + checks[name].tolerance, checks[name].choices)
                                      for name in fields]),
        decode_unchecked=codec.decoder(fields),
        typed=_typed(cls, [dict(enums).get(name) for name in fields]),
    )


def _typed(cls: type, enums: list[type | None]) -> typing.Callable[[tuple], object]:
    """``cls`` from its field values; a value of a value table becomes its enum member by a
    lookup (a value the enum lacks raises KeyError)."""
    if not any(enums):
        return lambda values: cls(*values)
    members = [None if kind is None else kind._value2member_map_.__getitem__ for kind in enums]

    def typed(values: tuple) -> object:
        return cls(*[value if member is None else member(value) for value, member in zip(values, members)])
    return typed


def _bit_field(signal: Signal, where: str) -> BitField:
    if signal.byte_order != "little_endian" or signal.is_signed or signal.is_float:
        raise ConfigError(f"{where}: {signal.name} must be an unsigned little-endian integer")
    return BitField(signal.start, signal.length)


def _check(signal: Signal, where: str) -> SignalCheck:
    if signal.minimum is None or signal.maximum is None:
        raise ConfigError(f"{where}: {signal.name} needs a range [min|max]")
    choices = frozenset(int(value) for value in signal.choices) if signal.choices else None
    tolerance = 0.0 if signal.is_float else abs(signal.scale) / 2
    return SignalCheck(signal.name, float(signal.minimum), float(signal.maximum), tolerance, choices, signal.is_float)


def load(path: str | Path | None = None) -> MessageCatalog:
    """The catalogue from a DBC file (default: the shipped ``configs/wheelchair.dbc``)."""
    path = Path(path) if path is not None else config_path("wheelchair.dbc")
    try:
        database = cantools.database.load_file(str(path), database_format="dbc")
    except FileNotFoundError:
        raise ConfigError(f"{path}: file not found") from None
    except Exception as error:  # cantools raises its own parse errors
        raise ConfigError(f"{path}: not a valid DBC file: {error}") from None
    return MessageCatalog(database, str(path))


@functools.lru_cache(maxsize=1)
def default_catalog() -> MessageCatalog:
    """The shipped catalogue, loaded once."""
    return load()
