"""The progress of a lockstep run, on stderr, drawn by tqdm.

In a terminal it is one line that updates in place (about twice a second): how far the run
has got in simulated seconds, how fast it goes against real time, how many frames the wire
has carried. When stderr is not a terminal (a log file, a CI job) the same text is written
as a line of its own, at the start, every :data:`LINE_INTERVAL` seconds of wall time and at
the end, so a log gets a few lines, never a stream of carriage returns. ``--quiet`` (the
runner built without progress) shows nothing.
"""
from __future__ import annotations

import sys
import time
from typing import TextIO

UPDATE_INTERVAL = 0.5  # s of wall time between updates of the line in a terminal
LINE_INTERVAL = 10.0  # s of wall time between lines when stderr is not a terminal


class _Lines:
    """A file for tqdm that turns its in-place updates (``\\r`` + text) into whole lines."""

    def __init__(self, stream: TextIO) -> None:
        self.stream = stream
        self._last = ""

    def write(self, text: str) -> None:
        text = text.replace("\r", "").rstrip()
        if text and text != self._last:  # tqdm's closing redraw repeats the last update
            self.stream.write(text + "\n")
            self._last = text

    def flush(self) -> None:
        self.stream.flush()


class RunProgress:
    """The progress display of one run to ``until`` simulated seconds.

    The runner asks :meth:`due` (cheap: one clock read) and then calls :meth:`show`; it calls
    :meth:`close` once, when the run ends, however it ends.
    """

    def __init__(self, name: str, until: float, stream: TextIO | None = None) -> None:
        from tqdm import tqdm  # imported by a run that shows its progress only (not --quiet)

        stream = sys.stderr if stream is None else stream
        terminal = stream.isatty()
        self.interval = UPDATE_INTERVAL if terminal else LINE_INTERVAL
        self._start = time.perf_counter()
        self.next_at = self._start + self.interval
        layout = "{n:.2f} / {total:.2f} s simulated [{elapsed}<{remaining}{postfix}]"
        self._bar = tqdm(total=until, desc=name, file=stream if terminal else _Lines(stream),
                         bar_format="{desc}: {percentage:3.0f}%|{bar}| " + layout if terminal
                         else "{desc}: " + layout,
                         mininterval=0.0, dynamic_ncols=terminal, leave=True)

    def due(self) -> bool:
        return time.perf_counter() >= self.next_at

    def show(self, now: float, frames: int) -> None:
        """The run is at ``now`` simulated seconds, ``frames`` frames on the wire so far."""
        self._set(now, frames)
        self._bar.refresh()

    def close(self, now: float, frames: int) -> None:
        """The last update; the line is left standing."""
        self._set(now, frames)
        self._bar.close()

    def _set(self, now: float, frames: int) -> None:
        wall = time.perf_counter() - self._start
        self.next_at = self._start + (wall // self.interval + 1) * self.interval
        speed = now / wall if wall > 0 else 0.0
        self._bar.n = now
        self._bar.set_postfix_str(f"{speed:.1f}× real time, {frames} frames", refresh=False)
