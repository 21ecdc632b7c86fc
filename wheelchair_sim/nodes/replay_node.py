"""A replay node: puts recorded frames back on the bus at their recorded times.

Re-drive a recorded human against a changed controller: the frames of some messages are read
from a bus log (any format python-can reads: candump ``.log``, ``.asc``, ``.blf``) and sent
unchanged (identifier, data, so counters, CRCs and MACs too) when the node's clock reaches
their timestamps, measured from the log's first frame. The node takes the place, and the
node id, of the node that sent them, and beats its heartbeat as that node did.
"""
from __future__ import annotations

import bisect
import struct
import zlib
from collections.abc import Iterable
from pathlib import Path

import can
import can.io.blf

from ..config import ConfigError
from ..protocol import dbc
from ..protocol.messages import NodeType
from .base import Node, RunContext


def read_frames(path: str | Path, messages: Iterable[str]) -> list[can.Message]:
    """The data frames of ``messages`` in the log at ``path``, timestamps from the log start."""
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"{path}: log file not found")
    catalog = dbc.default_catalog()
    try:
        codes = {catalog.by_name[name].function_code for name in messages}
    except KeyError as error:
        raise ConfigError(f"unknown message {error.args[0]!r}; known: "
                          f"{', '.join(spec.name for spec in catalog)}") from None
    frames, start = [], None
    try:
        for frame in can.LogReader(str(path)):
            start = frame.timestamp if start is None else start
            if frame.is_error_frame or frame.is_remote_frame or frame.is_extended_id:
                continue
            if frame.arbitration_id >> dbc.FUNCTION_SHIFT in codes:
                frame.timestamp -= start
                frames.append(frame)
    except (ValueError, OSError, struct.error, zlib.error, can.io.blf.BLFParseError) as error:
        # python-can's readers raise what their format's parser raises on a damaged file
        raise ConfigError(f"{path}: cannot be read as a bus log "
                          f"({type(error).__name__}: {error})") from None
    return frames


class ReplayNode(Node):
    node_type = NodeType.OTHER

    def __init__(self, name: str, node_id: int, context: RunContext,
                 frames: list[can.Message], node_type: NodeType = NodeType.OTHER) -> None:
        self.node_type = node_type
        super().__init__(name, node_id, context)
        self.frames = sorted(frames, key=lambda frame: frame.timestamp)
        self._times = [frame.timestamp for frame in self.frames]
        self._next = 0
        self._start = self.clock()
        self.replayed = 0

    def next_due(self) -> float:
        due = super().next_due()
        if self._next < len(self.frames):
            due = min(due, self._start + self._times[self._next])
        return due

    def run_due(self) -> None:
        super().run_due()
        now = self.clock() - self._start
        end = bisect.bisect_right(self._times, now + 1e-9)
        for frame in self.frames[self._next:end]:
            self._outbox.append(can.Message(arbitration_id=frame.arbitration_id, data=frame.data,
                                            is_extended_id=False, timestamp=self.clock()))
            self.replayed += 1
        self._next = max(self._next, end)
