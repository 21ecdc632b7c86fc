"""Helpers for the protocol tests: a clock the test moves, and frames made on purpose."""
from __future__ import annotations

import can

from wheelchair_sim.protocol import dbc, e2e, secoc


class ManualClock:
    """A clock (seconds) that only moves when the test says so."""

    def __init__(self, start: float = 0.0):
        self.now = start

    def __call__(self) -> float:
        return self.now

    def advance(self, seconds: float) -> None:
        self.now += seconds


def craft(name: str, node_id: int, values: dict, *, key: secoc.SecretKey | None = None,
          freshness: int | None = None, good_crc: bool = True) -> can.Message:
    """A frame with any raw content the DBC can hold (even out of range), CRC made right.

    Signals not given are 0; with ``key`` and ``freshness`` the MAC is made right as well.
    """
    spec = dbc.default_catalog().by_name[name]
    signals = {signal.name: 0 for signal in spec.dbc.signals}
    signals.update(values)
    data = spec.dbc.encode(signals, scaling=True, strict=False)
    bits = int.from_bytes(data, "little")
    can_id = dbc.frame_id(spec.function_code, node_id)
    if key is not None and spec.mac is not None:
        bits = spec.mac.put(bits, key.mac(secoc.mac_input(can_id, freshness, bits.to_bytes(8, "little")),
                                          spec.mac.length))
    data = bytearray(bits.to_bytes(8, "little"))
    if spec.crc is not None and good_crc:
        data[0] = e2e.frame_crc(spec.data_id(node_id), bytes(data[1:]))
    return can.Message(arbitration_id=can_id, data=bytes(data), is_extended_id=False)


def with_byte(frame: can.Message, index: int, value: int) -> can.Message:
    data = bytearray(frame.data)
    data[index] = value
    return can.Message(arbitration_id=frame.arbitration_id, data=bytes(data), is_extended_id=frame.is_extended_id,
                       timestamp=frame.timestamp)
