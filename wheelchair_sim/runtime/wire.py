"""How long a classic CAN frame occupies the wire: its bits, stuff bits included.

A base-format data frame is SOF, 11 identifier bits, RTR, IDE, r0, 4 DLC bits, the data, a
15-bit CRC (ISO 11898-1, polynomial 0x4599), then CRC delimiter, ACK slot and delimiter, 7 EOF
bits and 3 bits of interframe space. From SOF to the end of the CRC the transmitter inserts a
complementary stuff bit after every five equal bits; the rest is not stuffed. python-can does
not compute this, so it is done here (it runs for every frame of a lockstep run, so it works
on strings of '0' and '1' rather than bit by bit in Python).
"""
from __future__ import annotations

import functools
import re

import can

_UNSTUFFED_TAIL = 1 + 2 + 7 + 3  # CRC delimiter, ACK slot + delimiter, EOF, interframe space
_POLY = 0x4599


def _crc15_table() -> tuple[int, ...]:
    table = []
    for byte in range(256):
        crc = byte << 7
        for _ in range(8):
            crc = ((crc << 1) ^ _POLY) if crc & 0x4000 else crc << 1
        table.append(crc & 0x7FFF)
    return tuple(table)


_TABLE = _crc15_table()
_LONG_RUNS = re.compile("0{4,}|1{4,}")
_BYTE_BITS = tuple(f"{byte:08b}" for byte in range(256))


@functools.lru_cache(maxsize=4096)
def _head_crc(head: str) -> int:
    crc = 0
    for bit in head:
        feedback = (bit == "1") ^ (crc >> 14)
        crc = (crc << 1) & 0x7FFF
        if feedback:
            crc ^= _POLY
    return crc


def _crc15(head: str, data: bytes) -> int:
    """CRC-15/CAN of ``head`` (a string of bits) followed by the bytes of ``data``."""
    crc = _head_crc(head)
    for byte in data:
        crc = ((crc << 8) & 0x7FFF) ^ _TABLE[((crc >> 7) ^ byte) & 0xFF]
    return crc


def _stuff_bits(bits: str) -> int:
    """Stuff bits a transmitter inserts into ``bits``: one after every five equal bits. The
    inserted bit has the opposite value, so when a run ends on one it counts as the first bit
    of the next run; only runs of four or more can then reach five."""
    count, carry_at = 0, -1
    for run in _LONG_RUNS.finditer(bits):
        equal = run.end() - run.start() + (run.start() == carry_at)
        count += equal // 5
        carry_at = run.end() if equal % 5 == 0 else -1
    return count


@functools.lru_cache(maxsize=4096)
def frame_bits(arbitration_id: int, data: bytes, is_extended_id: bool = False) -> int:
    """Bits on the wire for one classic data frame, stuffing and interframe space included."""
    if is_extended_id:
        head = (f"0{arbitration_id >> 18:011b}11{arbitration_id & 0x3FFFF:018b}000")
    else:
        head = f"0{arbitration_id:011b}000"
    head += f"{len(data):04b}"
    bits = head + "".join(_BYTE_BITS[byte] for byte in data) + f"{_crc15(head, data):015b}"
    return len(bits) + _stuff_bits(bits) + _UNSTUFFED_TAIL


def forget() -> None:
    """The frames' bit counts forgotten. A process that runs one scenario after another (a
    sweep's worker) calls it between runs: a run's cached frames, made while it ran, would
    otherwise stay scattered through the heap it leaves, which then cannot shrink."""
    frame_bits.cache_clear()
    _head_crc.cache_clear()


def wire_time(frame: can.Message, bitrate: int) -> float:
    """Seconds ``frame`` holds a bus at ``bitrate`` bit/s."""
    return frame_bits(frame.arbitration_id, bytes(frame.data), frame.is_extended_id) / bitrate
