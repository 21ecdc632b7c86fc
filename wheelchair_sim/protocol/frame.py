"""The light frame record of the in-process bus: identifier, payload and time, nothing else.

A ``can.Message`` checks and stores a dozen fields at construction; a lockstep run makes one
for every frame a node sends, hundreds per simulated second, and reads three of them. So a
node's outbox holds :class:`Frame` records, which read like a classic base-format data frame
to everything that takes a ``can.Message`` (the receiver, the wire, the impairments), and
become ``can.Message`` only where python-can needs one: at a real bus (``runtime.realtime``)
and at the bus log's writer (``runtime.recorder``).
"""
from __future__ import annotations

import can


class Frame:
    """A classic CAN data frame with an 11-bit identifier, as a node sent it."""

    __slots__ = ("arbitration_id", "data", "timestamp")
    # what a Frame always is, read as a ``can.Message`` would be
    is_extended_id = False
    is_remote_frame = False
    is_error_frame = False
    is_fd = False
    channel = None

    def __init__(self, arbitration_id: int, data: bytes, timestamp: float = 0.0) -> None:
        self.arbitration_id = arbitration_id
        self.data = data  # bytes: a frame once sent does not change
        self.timestamp = timestamp

    @property
    def dlc(self) -> int:
        return len(self.data)

    def to_message(self, channel: str | None = None) -> can.Message:
        """The same frame as python-can's ``can.Message``."""
        return can.Message(timestamp=self.timestamp, arbitration_id=self.arbitration_id,
                           data=self.data, is_extended_id=False, channel=channel)

    def __eq__(self, other: object) -> bool:
        if isinstance(other, Frame):
            return (self.arbitration_id, self.data, self.timestamp) == (
                other.arbitration_id, other.data, other.timestamp)
        return NotImplemented

    __hash__ = None  # mutable (the runner stamps the time a frame finished)

    def __repr__(self) -> str:
        return f"Frame(0x{self.arbitration_id:03x}, {self.data.hex(' ')}, t={self.timestamp:.6f})"


def as_message(frame, channel: str | None = None) -> can.Message:
    """``frame`` as a ``can.Message`` (a Frame converted, a ``can.Message`` as it is)."""
    if isinstance(frame, Frame):
        return frame.to_message(channel)
    return frame
