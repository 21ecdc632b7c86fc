"""End-to-end protection of a frame: CRC-8 SAE J1850 and a 4-bit rolling counter.

In the style of AUTOSAR E2E profile 1: every payload frame carries a counter that the sender
advances by one per frame (modulo 16) and a CRC-8 computed over a 16-bit data id (low byte
first, "DataIDMode BOTH") followed by every payload byte except the CRC byte. The data id is
not sent; folding it in means a frame copied onto another identifier, or decoded with another
message's layout, fails its CRC.

CRC-8 SAE J1850: polynomial 0x1D, initial value 0xFF, final XOR 0xFF, no reflection. Its
published check value (the CRC of ASCII "123456789") is 0x4B.
"""
from __future__ import annotations

POLYNOMIAL = 0x1D
INITIAL = 0xFF
FINAL_XOR = 0xFF
CHECK_VALUE = 0x4B  # crc8_sae_j1850(b"123456789"), the catalogue's check value

COUNTER_MODULUS = 16


def _table(polynomial: int) -> tuple[int, ...]:
    table = []
    for byte in range(256):
        crc = byte
        for _ in range(8):
            crc = ((crc << 1) ^ polynomial) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
        table.append(crc)
    return tuple(table)


_TABLE = _table(POLYNOMIAL)
TABLE = _TABLE  #: the CRC's byte table, for a caller that runs the loop itself (``link``)


def crc8_sae_j1850(data: bytes, initial: int = INITIAL, final_xor: int = FINAL_XOR) -> int:
    """CRC-8 SAE J1850 of ``data`` (table driven, one lookup per byte)."""
    crc = initial
    table = _TABLE
    for byte in data:
        crc = table[crc ^ byte]
    return crc ^ final_xor


def data_id_crc(data_id: int) -> int:
    """The CRC's state after the data id (low byte, high byte), where the payload's bytes go on."""
    crc = _TABLE[INITIAL ^ (data_id & 0xFF)]
    return _TABLE[crc ^ ((data_id >> 8) & 0xFF)]


def frame_crc(data_id: int, payload_without_crc: bytes) -> int:
    """The CRC a frame carries: J1850 over the data id (low byte, high byte) and the payload."""
    return payload_crc(data_id_crc(data_id), payload_without_crc)


def payload_crc(state: int, payload_without_crc: bytes) -> int:
    """The CRC from ``state`` (``data_id_crc``) over the payload's bytes, final XOR applied."""
    crc = state
    table = _TABLE
    for byte in payload_without_crc:
        crc = table[crc ^ byte]
    return crc ^ FINAL_XOR


def counter_delta(received: int, last: int) -> int:
    """How far the counter moved, 0..15, modulo 16 (so 15 -> 0 is a step of 1)."""
    return (received - last) % COUNTER_MODULUS
