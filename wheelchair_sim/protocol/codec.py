"""Frame codecs compiled once from the DBC: each message's signals as shifts, masks and scales.

cantools reads the DBC and stays the reference (and the tool users decode logs with), but its
``Message.encode``/``decode`` build signal dictionaries and run bitstruct on every call. Here each
message's encoder and decoder are generated once, as the source of one small Python function,
from cantools' own ``Signal`` definitions: start bit, length, byte order, signedness, IEEE float
or integer, and cantools' conversion of that signal (``cantools.database.conversion``: identity,
linear with integer scale and offset, linear, or the linear conversion under a value table).
A frame is one integer, the payload read little-endian (the link layer's view, see ``dbc``);
a big-endian (Motorola) signal is placed in the payload read big-endian, with cantools' own
start-bit rule (``cantools.database.utils.start_bit``). So a changed DBC (a new signal, a new
message) needs no code change, and ``tests/test_protocol_codec.py`` checks every message against
cantools bit for bit.

Given ``limits`` (each value's bounds and allowed values), an encoder or decoder also checks
every value in one comparison and raises :class:`OutOfLimits` naming the first that fails (a
NaN fails every bound); saying why is left to the caller (the link layer, see ``link``). Value
tables stay numbers; multiplexed messages are refused (the bus has none).

    codec = MessageCodec(database.get_message_by_name("WHEEL_CMD"))
    encode = codec.encoder(("left", "right", "mode", "counter"))  # other signals are zero
    bits = encode(1.2, 1.25, 0, 7)                              # the payload as an integer
    left, right = codec.decoder(("left", "right"))(bits)        # (1.2, 1.25)
"""
from __future__ import annotations

import struct
from collections.abc import Callable, Iterable, Mapping

from cantools.database.can import Message, Signal
from cantools.database.conversion import (BaseConversion, IdentityConversion, LinearConversion,
                                          LinearIntegerConversion, NamedSignalConversion)
from cantools.database.utils import start_bit

_FLOAT_FORMATS = {32: struct.Struct(">f"), 64: struct.Struct(">d")}


def _linear_integer_raw(value, scale: int, offset: int) -> int:
    """cantools' ``LinearIntegerConversion.numeric_scaled_to_raw``: exact when it divides."""
    raw = value - offset
    quotient, remainder = divmod(raw, scale)
    return round(quotient if remainder == 0 else raw / scale)


def _float_bits(value: float, fmt: struct.Struct) -> int:
    return int.from_bytes(fmt.pack(value), "big")


def _bits_float(raw: int, fmt: struct.Struct) -> float:
    return fmt.unpack(raw.to_bytes(fmt.size, "big"))[0]


class OutOfLimits(ValueError):
    """A value outside the limits an encoder or decoder was made with; ``index`` is its place."""

    def __init__(self, index: int) -> None:
        super().__init__(index)
        self.index = index


Limits = tuple[float, float, "frozenset[int] | None"]  # lowest, highest, allowed values or None

_HELPERS = {"OutOfLimits": OutOfLimits, "_linear_integer_raw": _linear_integer_raw, "_float_bits": _float_bits,
            "_bits_float": _bits_float, "_f32": _FLOAT_FORMATS[32], "_f64": _FLOAT_FORMATS[64],
            "_from_bytes": int.from_bytes}


class MessageCodec:
    """One DBC message's encoder and decoder, generated from its cantools definition."""

    def __init__(self, message: Message) -> None:
        if message.is_multiplexed():
            raise ValueError(f"{message.name}: multiplexed messages are not compiled")
        self.message = message
        self.name = message.name
        self.length = message.length
        self.signals: dict[str, Signal] = {signal.name: signal for signal in message.signals}
        self.big_endian = any(signal.byte_order == "big_endian" for signal in message.signals)
        #: the generated source of each encoder and decoder made, by the names it takes
        self.sources: dict[tuple[str, tuple[str, ...]], str] = {}

    # -- layout --------------------------------------------------------------------------------

    def _shift(self, signal: Signal) -> int:
        """Position of the signal's least significant bit in the payload integer: read
        little-endian for an Intel signal, big-endian for a Motorola one."""
        if signal.byte_order == "little_endian":
            return signal.start
        return 8 * self.length - start_bit(signal) - signal.length

    @staticmethod
    def _raw_limits(signal: Signal) -> tuple[int, int]:
        if signal.is_signed:
            return -(1 << (signal.length - 1)), (1 << (signal.length - 1)) - 1
        return 0, (1 << signal.length) - 1

    # -- physical value -> raw -----------------------------------------------------------------

    @staticmethod
    def _linear(conversion: BaseConversion) -> BaseConversion:
        if isinstance(conversion, NamedSignalConversion):  # as cantools: the table's own scale
            return BaseConversion.factory(conversion.scale, conversion.offset, None, conversion.is_float)
        return conversion

    def _to_raw(self, signal: Signal, value: str) -> str:
        """An expression of the raw value of ``signal`` at physical ``value``, as cantools'
        ``numeric_scaled_to_raw`` computes it (then IEEE bits for a float signal)."""
        conversion = self._linear(signal.conversion)
        if isinstance(conversion, IdentityConversion):
            raw = value if conversion.is_float else f"round({value})"
        elif isinstance(conversion, LinearIntegerConversion):
            raw = f"_linear_integer_raw({value}, {conversion.scale!r}, {conversion.offset!r})"
        elif isinstance(conversion, LinearConversion):
            raw = f"(({value} - {conversion.offset!r}) / {conversion.scale!r})"
            if not conversion.is_float:
                raw = f"round({raw})"
        else:
            raise ValueError(f"{self.name}.{signal.name}: conversion {conversion!r} is not compiled")
        if signal.is_float:
            return f"_float_bits({raw}, _f{signal.length})"
        return raw

    def _from_raw(self, signal: Signal, raw: str) -> str:
        """An expression of the physical value of ``signal`` from its raw bits, as cantools'
        ``raw_to_scaled`` computes it without value tables."""
        conversion = self._linear(signal.conversion)
        if signal.is_float:
            raw = f"_bits_float({raw}, _f{signal.length})"
        if isinstance(conversion, IdentityConversion):
            return raw
        if isinstance(conversion, (LinearIntegerConversion, LinearConversion)):
            return f"{raw} * {conversion.scale!r} + {conversion.offset!r}"
        raise ValueError(f"{self.name}.{signal.name}: conversion {conversion!r} is not compiled")

    # -- the generated functions ---------------------------------------------------------------

    def _check_names(self, names: Iterable[str]) -> tuple[str, ...]:
        names = tuple(names)
        unknown = [name for name in names if name not in self.signals]
        if unknown:
            raise KeyError(f"{self.name}: no signal {', '.join(unknown)}")
        return names

    def encoder(self, names: Iterable[str], limits: Iterable[Limits | None] = ()) -> Callable[..., int]:
        """A function of the physical values of ``names`` (in that order) returning the payload
        as an integer (little-endian); signals not named are zero. It raises OverflowError for a
        raw value that does not fit its bits (as cantools' bitstruct refuses one); a value in the
        DBC range always fits when the DBC's range does. With ``limits`` (one per name, or
        None), it first checks each value (:class:`OutOfLimits`)."""
        names = self._check_names(names)
        lines = [f"def encode({', '.join(f'v{i}' for i in range(len(names)))}):"]
        constants = self._limit_lines(lines, [f"v{i}" for i in range(len(names))], tuple(limits))
        little, big = [], []
        for index, name in enumerate(names):
            signal = self.signals[name]
            lines.append(f"    r{index} = {self._to_raw(signal, f'v{index}')}")
            low, high = self._raw_limits(signal)
            if not signal.is_float and not self._range_fits(signal, low, high):
                lines.append(f"    if not {low} <= r{index} <= {high}:")
                lines.append(f"        raise OverflowError('{self.name}.{name}: raw value %r does not fit "
                             f"{signal.length} bits' % (r{index},))")
            term = f"((r{index} & {(1 << signal.length) - 1:#x}) << {self._shift(signal)})"
            (big if signal.byte_order == "big_endian" else little).append(term)
        little = little or ["0"]
        if big:
            lines.append(f"    big = {' | '.join(big)}")
            little.append(f"_from_bytes(big.to_bytes({self.length}, 'big'), 'little')")
        lines.append(f"    return {' | '.join(little)}")
        return self._compile("encode", names, lines, constants)

    def decoder(self, names: Iterable[str], limits: Iterable[Limits | None] = ()) -> Callable[[int], tuple]:
        """A function of the payload as an integer (little-endian) returning the physical values
        of ``names``, in that order, as ``cantools`` decodes them (``decode_choices=False``).
        With ``limits`` (one per name, or None), it checks each value (:class:`OutOfLimits`)."""
        names = self._check_names(names)
        limits = tuple(limits)
        lines = ["def decode(bits):"]
        if self.big_endian:
            lines.append(f"    big = _from_bytes(bits.to_bytes({self.length}, 'little'), 'big')")
        for index, name in enumerate(names):
            signal = self.signals[name]
            source = "big" if signal.byte_order == "big_endian" else "bits"
            lines.append(f"    r{index} = ({source} >> {self._shift(signal)}) & {(1 << signal.length) - 1:#x}")
            if signal.is_signed and not signal.is_float:
                lines.append(f"    if r{index} >= {1 << (signal.length - 1)}:")
                lines.append(f"        r{index} -= {1 << signal.length}")
        for index, name in enumerate(names):
            lines.append(f"    p{index} = {self._from_raw(self.signals[name], f'r{index}')}")
        constants = self._limit_lines(lines, [f"p{i}" for i in range(len(names))], limits)
        values = ", ".join(f"p{i}" for i in range(len(names)))
        lines.append(f"    return ({values}{',' if len(names) == 1 else ''})")
        return self._compile("decode", names, lines, constants)

    @staticmethod
    def _limit_lines(lines: list[str], values: list[str], limits: tuple) -> dict:
        """Append a check of each value against its limits; the sets of allowed values."""
        constants = {}
        for index, (value, limit) in enumerate(zip(values, limits)):
            if limit is None:
                continue
            low, high, allowed = limit
            constants[f"low{index}"], constants[f"high{index}"] = float(low), float(high)
            test = f"low{index} <= {value} <= high{index}"
            if allowed is not None:
                constants[f"allowed{index}"] = frozenset(allowed)
                test += f" and {value} in allowed{index}"
            lines.append(f"    if not ({test}):")
            lines.append(f"        raise OutOfLimits({index})")
        return constants

    def _range_fits(self, signal: Signal, low: int, high: int) -> bool:
        """Whether every physical value in the DBC range maps to a raw value in ``low..high``."""
        if signal.minimum is None or signal.maximum is None:
            return False
        conversion = self._linear(signal.conversion)
        scale, offset = getattr(conversion, "scale", 1), getattr(conversion, "offset", 0)
        ends = [round((limit - offset) / scale) for limit in (signal.minimum, signal.maximum)]
        return low <= min(ends) and max(ends) <= high

    def _compile(self, kind: str, names: tuple[str, ...], lines: list[str], constants: dict) -> Callable:
        source = "\n".join(lines) + "\n"
        self.sources[(kind, names)] = source
        namespace = dict(_HELPERS) | constants
        exec(compile(source, f"<{self.name} {kind} {', '.join(names)}>", "exec"), namespace)
        return namespace[kind]

    # -- cantools-like convenience -------------------------------------------------------------

    def encode(self, values: Mapping[str, float]) -> bytes:
        """The payload of ``values`` (signal name -> physical value; missing ones zero)."""
        bits = self.encoder(values)(*values.values())
        return bits.to_bytes(self.length, "little")

    def decode(self, data: bytes) -> dict[str, float]:
        """Every signal's physical value in ``data``, by name."""
        names = tuple(self.signals)
        return dict(zip(names, self.decoder(names)(int.from_bytes(data, "little"))))
