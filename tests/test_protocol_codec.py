"""The compiled codec is cantools, bit for bit: every message of the shipped DBC, and a DBC of
every layout the bus does not use yet (Motorola byte order, offsets, integer scales, 64-bit
floats, value tables), at random in-range values, at the edges, and on random payloads."""
import math
import struct

import cantools
import pytest
from hypothesis import given, settings, strategies as st

from wheelchair_sim.protocol import dbc
from wheelchair_sim.protocol.codec import MessageCodec

LAYOUTS = """VERSION ""
BS_:
BU_: A
BO_ 1 MOTOROLA: 8 A
 SG_ wide : 7|24@0- (0.01,-5) [-83891.08|83881.07] "" A
 SG_ flag : 31|1@0+ (1,0) [0|1] "" A
 SG_ odd : 30|11@0- (1,0) [-1024|1023] "" A
 SG_ nibble : 35|4@0+ (2,1) [1|31] "" A
 SG_ tail : 56|8@1+ (0.5,10) [10|137.5] "" A
BO_ 2 DOUBLE: 8 A
 SG_ value : 0|64@1- (1,0) [-1e300|1e300] "" A
BO_ 3 MIXED: 8 A
 SG_ gear : 0|3@1+ (1,0) [0|5] "" A
 SG_ speed : 3|13@1- (0.25,0) [-1024|1023.75] "" A
 SG_ heading : 23|16@0+ (0.01,0) [0|655.35] "" A
 SG_ level : 32|32@1+ (1,0) [-1e6|1e6] "" A
BO_ 4 OVERWIDE: 8 A
 SG_ small : 0|4@1+ (1,0) [0|100] "" A
VAL_ 3 gear 0 "P" 1 "R" 2 "N" 3 "D" 4 "S" 5 "L" ;
SIG_VALTYPE_ 3 level : 1;
"""
SHIPPED = dbc.default_catalog().database.messages
EXTRA = cantools.database.load_string(LAYOUTS, database_format="dbc").messages
MESSAGES = {message.name: message for message in [*SHIPPED, *EXTRA]}


def same(ours, reference) -> bool:
    """Equal values of equal type (an int where cantools gives an int), NaN equal to NaN."""
    if type(ours) is not type(reference):
        return False
    if isinstance(ours, float) and math.isnan(ours):
        return math.isnan(reference)
    return ours == reference


def physical(signal):
    """Values cantools encodes without complaint: the DBC range, steps and ties, edges."""
    low, high = signal.minimum, signal.maximum
    if signal.is_float:
        width = 3.4e38 if signal.length == 32 else 1e300
        low, high = max(low, -width), min(high, width)
        return st.one_of(st.sampled_from([low, high, 0.0, -0.0]),
                         st.floats(low, high, allow_nan=False))
    steps = st.integers(round((low - signal.offset) / signal.scale), round((high - signal.offset) / signal.scale))
    exact = steps.map(lambda raw: raw * signal.scale + signal.offset)
    ties = steps.map(lambda raw: (raw + 0.5) * signal.scale + signal.offset).filter(lambda v: low <= v <= high)
    return st.one_of(st.sampled_from([low, high]), exact, ties, st.floats(low, high, allow_nan=False))


def raw_fits(message, values) -> bool:
    try:
        message.encode(values, strict=False)
        return True
    except Exception:
        return False


@pytest.mark.parametrize("name", sorted(MESSAGES))
@settings(max_examples=150, deadline=None, derandomize=True)
@given(data=st.data())
def test_encoding_is_cantools_bit_for_bit(name, data):
    message = MESSAGES[name]
    values = {signal.name: data.draw(physical(signal), label=signal.name) for signal in message.signals}
    codec = MessageCodec(message)
    if raw_fits(message, values):
        assert codec.encode(values) == message.encode(values, scaling=True, strict=False)
    else:  # a value in the DBC range whose raw value the signal's bits cannot hold
        with pytest.raises(OverflowError):
            codec.encode(values)


@pytest.mark.parametrize("name", sorted(MESSAGES))
@settings(max_examples=150, deadline=None, derandomize=True)
@given(payload=st.binary(min_size=8, max_size=8))
def test_decoding_is_cantools_value_for_value(name, payload):
    message = MESSAGES[name]
    ours = MessageCodec(message).decode(payload)
    reference = message.decode(payload, decode_choices=False, scaling=True)
    assert list(ours) == list(reference)
    assert all(same(ours[key], reference[key]) for key in reference), (ours, reference)


@pytest.mark.parametrize("name", sorted(MESSAGES))
def test_the_edges_of_every_signal(name):
    """All bits set, none set, each signal alone at its raw extremes (sign bits, top bits)."""
    message = MESSAGES[name]
    codec = MessageCodec(message)
    payloads = [bytes(8), b"\xff" * 8, bytes(range(1, 9)), bytes(range(0xF8, 0x100))]
    for signal in message.signals:
        for raw in (0, 1, (1 << signal.length) - 1, 1 << (signal.length - 1), (1 << (signal.length - 1)) - 1):
            alone = {other.name: 0 for other in message.signals}
            payload = bytearray(message.encode(alone, scaling=False, strict=False))
            bits = int.from_bytes(payload, "little")
            if signal.byte_order == "little_endian":
                bits |= raw << signal.start
                payloads.append(bits.to_bytes(8, "little"))
            else:  # let cantools place it, as a raw value of its signed or unsigned range
                value = raw - (1 << signal.length) if signal.is_signed and raw >> (signal.length - 1) else raw
                if signal.is_float:
                    continue
                payloads.append(message.encode({**alone, signal.name: value}, scaling=False, strict=False))
    for payload in payloads:
        reference = message.decode(payload, decode_choices=False, scaling=True)
        ours = codec.decode(payload)
        assert all(same(ours[key], reference[key]) for key in reference), (payload.hex(), ours, reference)
        if not any(isinstance(v, float) and math.isnan(v) for v in reference.values()):
            # what decodes encodes back to the same payload
            assert codec.encode(reference) == message.encode(reference, scaling=True, strict=False)


def test_a_float_signal_carries_ieee_bits():
    codec = MessageCodec(MESSAGES["STATUS"])
    bits = codec.encoder(("r_a",))(2.5e-3)
    assert (bits >> 32).to_bytes(4, "little") == struct.pack("<f", 2.5e-3)


def test_a_value_too_wide_for_its_bits_is_refused_as_cantools_refuses_it():
    overwide = MESSAGES["OVERWIDE"]
    with pytest.raises(Exception):
        overwide.encode({"small": 16}, strict=False)
    with pytest.raises(OverflowError):
        MessageCodec(overwide).encode({"small": 16})


def test_the_generated_source_reads_as_the_layout():
    codec = MessageCodec(MESSAGES["WHEEL_CMD"])
    codec.encoder(("left", "counter"))
    source = codec.sources[("encode", ("left", "counter"))]
    assert "round(((v0 - 0) / 0.001))" in source and "<< 14" in source and "<< 8" in source


def test_a_multiplexed_message_is_refused():
    database = cantools.database.load_string(
        'VERSION ""\nBS_:\nBU_: A\nBO_ 5 MUX: 8 A\n SG_ which M : 0|8@1+ (1,0) [0|1] "" A\n'
        ' SG_ first m0 : 8|8@1+ (1,0) [0|255] "" A\n SG_ second m1 : 8|8@1+ (1,0) [0|255] "" A\n',
        database_format="dbc")
    with pytest.raises(ValueError, match="multiplexed"):
        MessageCodec(database.messages[0])


def test_limits_are_checked_in_the_generated_function():
    from wheelchair_sim.protocol.codec import OutOfLimits
    codec = MessageCodec(MESSAGES["STATUS"])
    limits = [(0, 2, frozenset({0, 1, 2})), None, (0.0, 1e12, None)]
    encode = codec.encoder(("mode", "counter", "r_a"), limits)
    assert encode(2, 3, 1.0) == codec.encoder(("mode", "counter", "r_a"))(2, 3, 1.0)
    for values, index in [((3, 0, 1.0), 0), ((1, 0, -1.0), 2), ((1, 0, math.nan), 2)]:
        with pytest.raises(OutOfLimits) as raised:
            encode(*values)
        assert raised.value.index == index
    decode = codec.decoder(("r_a",), [(0.0, 1e12, None)])
    nan = int.from_bytes(struct.pack("<f", math.nan), "little") << 32
    with pytest.raises(OutOfLimits):
        decode(nan)
    assert decode(int.from_bytes(struct.pack("<f", 0.5), "little") << 32) == (0.5,)
