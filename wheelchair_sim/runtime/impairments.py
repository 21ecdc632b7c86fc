"""Link impairments for teleoperation studies: latency, jitter, loss, burst loss, corruption,
duplication, per link and seeded.

An impairment sits between one sending node and the bus, like a lossy radio link or gateway
in front of it (``netem`` for one sender): a frame it loses never reaches the bus; a delayed
frame enters the bus later; a corrupted one reaches the bus with a bit flipped (receivers then
reject it, normally on its CRC); a duplicated one reaches it twice. A link is a sending node,
and optionally one message of it.

- ``latency`` (s) and ``jitter`` (s): each frame waits ``max(0, N(latency, jitter²))``, as netem's
  normal distribution; frames keep their order (a gateway is first in, first out), so a frame
  waits at least until the one before it has left.
- ``loss``: each frame is lost with this probability, independently.
- ``burst``: a Gilbert–Elliott channel: from the good state the link turns bad with
  ``p_enter`` per frame and back with ``p_exit``; while bad, frames are lost with
  ``loss_in_burst``. The mean burst is ``1/p_exit`` frames; the long-run share of bad frames
  ``p_enter / (p_enter + p_exit)``.
- ``corruption``: with this probability one data bit, chosen at random, is flipped.
- ``duplication``: with this probability the frame is sent a second time right after.
- ``start`` and ``end`` (s, the sender's clock): the impairment acts on frames sent from
  ``start`` until before ``end`` only (default: the whole run), so ``loss: 1.0`` from a time
  on is a sensor or cable that dies then (and comes back at ``end``).

Every draw comes from the link's own generator, seeded from the run's seed and the link's
position in the scenario, so one scenario and one seed give one bus log.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import can
import numpy as np
import pydantic

from ..config import StrictConfig

Probability = pydantic.confloat(ge=0.0, le=1.0)


class BurstLoss(StrictConfig):
    p_enter: Probability
    p_exit: pydantic.confloat(gt=0.0, le=1.0)
    loss_in_burst: Probability = 1.0


class Impairment(StrictConfig):
    sender: str
    message: str | None = pydantic.Field(None, description="one message of the sender; None: all")
    latency: pydantic.NonNegativeFloat = 0.0
    jitter: pydantic.NonNegativeFloat = 0.0
    loss: Probability = 0.0
    burst: BurstLoss | None = None
    corruption: Probability = 0.0
    duplication: Probability = 0.0
    start: pydantic.NonNegativeFloat = pydantic.Field(0.0, description="s; acts from this time on")
    end: pydantic.PositiveFloat | None = pydantic.Field(None, description="s; acts until before this time")

    @pydantic.model_validator(mode="after")
    def _end_after_start(self):
        if self.end is not None and self.end <= self.start:
            raise ValueError(f"end ({self.end} s) must be after start ({self.start} s)")
        return self

    def active(self, now: float) -> bool:
        """Whether the impairment acts on a frame sent at ``now`` (s)."""
        return self.start <= now and (self.end is None or now < self.end)


@dataclass
class LinkCounts:
    """What an impaired link did to its frames."""

    offered: int = 0
    lost: int = 0
    corrupted: int = 0
    duplicated: int = 0
    delays: list[float] = field(default_factory=list)


class ImpairedLink:
    """One impairment in action: :meth:`apply` a frame, get ``(delay, frame)`` pairs back."""

    def __init__(self, impairment: Impairment, rng: np.random.Generator) -> None:
        self.impairment = impairment
        self._rng = rng
        self._bad = False
        self._last_exit = -np.inf  # FIFO: the time the previous frame left the link
        self.counts = LinkCounts()

    def apply(self, frame: can.Message, now: float) -> list[tuple[float, can.Message]]:
        """The frames that leave the link for ``frame`` sent at ``now``: (time, frame) pairs."""
        imp, rng, counts = self.impairment, self._rng, self.counts
        counts.offered += 1
        # one fixed set of draws per frame, whatever is configured, so changing one figure
        # leaves the other figures' random streams alone
        u_loss, u_burst, u_in_burst, u_corrupt, u_dup, bit_draw, delay_draw = rng.random(7)
        if not imp.active(now):  # outside its window the link passes frames untouched, in order
            leave = max(now, self._last_exit)
            self._last_exit = leave
            return [(leave, frame)]
        lost = u_loss < imp.loss
        if imp.burst is not None:
            b = imp.burst
            self._bad = (u_burst >= b.p_exit) if self._bad else (u_burst < b.p_enter)
            lost = lost or (self._bad and u_in_burst < b.loss_in_burst)
        if lost:
            counts.lost += 1
            return []
        if u_corrupt < imp.corruption and frame.dlc:
            bit = int(bit_draw * frame.dlc * 8)
            data = bytearray(frame.data)
            data[bit // 8] ^= 1 << (bit % 8)
            frame = can.Message(arbitration_id=frame.arbitration_id, data=bytes(data),
                                is_extended_id=frame.is_extended_id, timestamp=frame.timestamp)
            counts.corrupted += 1
        delay = imp.latency
        if imp.jitter:
            delay = max(0.0, imp.latency + imp.jitter * _normal(delay_draw))
        leave = max(now + delay, self._last_exit)
        self._last_exit = leave
        counts.delays.append(leave - now)
        out = [(leave, frame)]
        if u_dup < imp.duplication:
            counts.duplicated += 1
            out.append((leave, frame))
        return out


def _normal(u: float) -> float:
    """A standard normal quantile of a uniform draw (keeps one draw per frame for the delay)."""
    from scipy.special import ndtri  # imported by a link with jitter only, not by every run

    return float(ndtri(min(max(u, 1e-12), 1 - 1e-12)))
