"""The human's command as a chair's controller holds it, and the failsafes that override it.

A power chair obeys one joystick and stops when it cannot trust it. :class:`HumanCommand` is
that rule once, for every node that turns a stick into WHEEL_CMD (the manual drive, the
navigation controller):

- **whom it obeys**: the JOYSTICK of ``joystick_node_id``, or, unset, the first joystick heard
  (noted); any other joystick is ignored;
- **the stick**: the latest deflection, the human's demand ``(v, ω)`` through the drive profile
  (m/s, rad/s, :func:`~wheelchair_sim.drive.profile.stick_to_velocity`), and whether the stick
  is at **neutral** (released, within the dead band); whether the joystick's own HEARTBEAT
  reports a fault (``FAULT``: a driver whose device is gone);
- **the failsafe** (:class:`~wheelchair_sim.protocol.messages.FailsafeCause`), judged on every
  control tick (:meth:`HumanCommand.update`) from its **causes**: an ESTOP heard (it holds until
  the chair stands with the stick released), the JOYSTICK link not ``ok`` (stale, lost or never
  heard), the joystick's HEARTBEAT health ERROR (``FAULT``), and whatever the node raises
  itself: checks it hands over (the navigation's POSE and WHEEL_ODOM links, a required peer
  offline) and causes it latches (:meth:`HumanCommand.latch`,
  the navigation's BLOCKED, which holds until the chair stands with the stick released).
  When several hold, the cause is the first of :data:`PRIORITY`;
- **the latch**: the failsafe holds from the node's start (the ``hold`` it is built with: no
  stick yet, no pose yet) and from the tick a cause appears; it clears only once every cause is
  gone, the chair stands and the stick is at neutral: "neutral, then push", as real chairs
  require, so a stick held through a failsafe does not drive until it has been released;
- **the stop**: while the failsafe holds the chair brakes at the profile's ``deceleration``,
  for ESTOP at its ``emergency_deceleration`` (:attr:`HumanCommand.deceleration`).

Each failsafe is noted (the node's events) and kept in ``failsafe_events`` as
``(time s, cause name, what happened)``: ``braking``, ``cleared``, the hold's reason, or what
the node records itself (:meth:`HumanCommand.record`).
"""
from __future__ import annotations

from collections.abc import Callable, Mapping

from ..protocol import LinkState, Received, Receiver
from ..protocol.heartbeat import NodeTable
from ..protocol.messages import EmergencyStop, Failsafe, FailsafeCause, Health, Joystick
from .profile import DriveProfile, stick_is_neutral, stick_to_velocity

#: which cause a failsafe reports when several hold: the stop first (it brakes hardest), then
#: what the chair cannot drive without knowing (where it is, that its wheels turn), then the
#: human's own link, then the peers
PRIORITY = (FailsafeCause.ESTOP, FailsafeCause.POSE_LINK, FailsafeCause.ODOM_LINK,
            FailsafeCause.BLOCKED, FailsafeCause.JOYSTICK_LINK, FailsafeCause.NODE_OFFLINE,
            FailsafeCause.FAULT, FailsafeCause.NO_PATH)

#: the words a note uses for each cause
DESCRIPTION = {
    FailsafeCause.ESTOP: "ESTOP",
    FailsafeCause.POSE_LINK: "no fresh pose",
    FailsafeCause.ODOM_LINK: "WHEEL_ODOM link stale",
    FailsafeCause.BLOCKED: "wheels blocked",
    FailsafeCause.JOYSTICK_LINK: "JOYSTICK link stale",
    FailsafeCause.NODE_OFFLINE: "a required node offline",
    FailsafeCause.FAULT: "the joystick reports a fault",
    FailsafeCause.NO_PATH: "no way for the chair",
}


class HumanCommand:
    """The stick a chair's controller obeys and the failsafe in front of it (see module doc).

    ``checks``: the node's own causes, each a callable that says whether it holds now (called
    on every :meth:`update`, in :data:`PRIORITY` order, until one holds)."""

    def __init__(self, profile: DriveProfile, receiver: Receiver, clock: Callable[[], float],
                 note: Callable[[str], None], joystick_node_id: int | None = None,
                 hold: tuple[FailsafeCause, str] = (FailsafeCause.JOYSTICK_LINK,
                                                    "waiting for the joystick"),
                 checks: Mapping[FailsafeCause, Callable[[], bool]] | None = None,
                 peers: NodeTable | None = None) -> None:
        self.profile = profile
        self.receiver = receiver
        self.clock = clock
        self.note = note
        self.joystick_id = joystick_node_id
        self.stick: Joystick | None = None
        self.cause, self._hold = hold
        self._ready = False  # the start-up hold has been cleared once
        self._told_to_release = False  # noted that only the pushed stick holds the chair
        self.estop = False  # an ESTOP heard, not yet acknowledged (chair standing, stick released)
        self._latched: set[FailsafeCause] = set()
        checks = dict(checks or {})
        own = {FailsafeCause.ESTOP, FailsafeCause.JOYSTICK_LINK, FailsafeCause.FAULT}  # judged here
        unknown = (set(checks) - set(PRIORITY)) | (set(checks) & own)
        if unknown:
            raise ValueError(f"a node cannot check {sorted(c.name for c in unknown)} itself")
        self._checks = checks
        self.peers = peers  # the node's table of peers: the obeyed joystick's HEARTBEAT health
        self.failsafe_events: list[tuple[float, str, str]] = []  # (time s, cause, what happened)

    def start(self) -> None:
        """The node starts: the chair holds until the hold's cause is gone (noted)."""
        self.note(f"the chair holds: {self._hold} ({self.cause.name})")
        self.record(self.cause, self._hold)

    # -- input -------------------------------------------------------------------------------

    def hear(self, received: Received) -> bool:
        """Take an ESTOP or a JOYSTICK; False for any other message (the node's to handle)."""
        message = received.message
        if isinstance(message, EmergencyStop):
            if not self.estop:
                self.note(f"ESTOP ({message.reason.name}) from node {received.node_id}")
            self.estop = True
        elif isinstance(message, Joystick):
            if self.joystick_id is None:
                self.joystick_id = received.node_id
                self.note(f"following the joystick of node {received.node_id} (the first heard)")
            if received.node_id == self.joystick_id:
                self.stick = message
        else:
            return False
        return True

    @property
    def joystick_ok(self) -> bool:
        """Whether the obeyed joystick's JOYSTICK link is ``ok`` (False before one is heard)."""
        return (self.joystick_id is not None
                and self.receiver.link(self.joystick_id, "JOYSTICK").state is LinkState.OK)

    @property
    def joystick_faulty(self) -> bool:
        """Whether the obeyed joystick's HEARTBEAT reports ERROR or worse (a driver whose
        device is gone: it still sends a neutral stick, but no hand holds it)."""
        if self.peers is None or self.joystick_id is None:
            return False
        peer = self.peers.peers.get(self.joystick_id)
        return peer is not None and peer.health >= Health.ERROR

    @property
    def neutral(self) -> bool:
        """Whether the stick is released (False before any stick)."""
        return self.stick is not None and stick_is_neutral(self.stick.forward, self.stick.turn)

    @property
    def demand(self) -> tuple[float, float]:
        """The human's body-frame demand ``(v, ω)`` (m/s, rad/s); zero before any stick."""
        if self.stick is None:
            return 0.0, 0.0
        return stick_to_velocity(self.stick.forward, self.stick.turn, self.profile)

    # -- the failsafe ------------------------------------------------------------------------

    def latch(self, cause: FailsafeCause) -> None:
        """Raise ``cause`` until the chair stands with the stick released while it is the cause."""
        self._latched.add(cause)

    def latched(self, cause: FailsafeCause) -> bool:
        return cause in self._latched

    def record(self, cause: FailsafeCause, what: str) -> None:
        """Keep a failsafe event (the node's own, such as why a cause holds)."""
        self.failsafe_events.append((self.clock(), cause.name, what))

    def update(self, stopped: bool) -> FailsafeCause:
        """Judge the failsafe on one control tick; ``stopped``: whether the chair stands now."""
        acknowledged = stopped and self.neutral
        if self.estop and acknowledged:
            self.estop = False
        if self.cause in self._latched and acknowledged:
            self._latched.discard(self.cause)  # the human may drive on (away from the cause)
        hazard = self._hazard()
        if hazard is not FailsafeCause.NONE and hazard is not self.cause:
            if self.cause is FailsafeCause.NONE:
                self.note(f"failsafe: {DESCRIPTION[hazard]}; braking")
                self.record(hazard, "braking")
            self.cause = hazard
            self._told_to_release = False
        elif (hazard is FailsafeCause.NONE and self.cause is not FailsafeCause.NONE and stopped
              and not self.neutral and self.stick is not None and not self._told_to_release):
            # nothing holds the chair but the stick pushed before it was released: say so once,
            # so that a person wondering why the chair does not drive knows what to do
            self.note(f"the chair holds ({self.cause.name} over): the stick is pushed; release it "
                      "to drive (neutral, then push)")
            self._told_to_release = True
        elif hazard is FailsafeCause.NONE and self.cause is not FailsafeCause.NONE and acknowledged:
            self.note("ready: joystick at neutral" if not self._ready
                      else f"failsafe cleared ({DESCRIPTION[self.cause]}): stick back at neutral")
            self.record(self.cause, "cleared")
            self.cause = FailsafeCause.NONE
            self._ready = True
        return self.cause

    def _hazard(self) -> FailsafeCause:
        """The first cause in :data:`PRIORITY` that holds now (NONE if none)."""
        for cause in PRIORITY:
            if cause is FailsafeCause.ESTOP:
                holds = self.estop
            elif cause is FailsafeCause.JOYSTICK_LINK:
                holds = not self.joystick_ok
            elif cause is FailsafeCause.FAULT:
                holds = self.joystick_faulty
            elif cause in self._latched:
                holds = True
            else:
                check = self._checks.get(cause)
                holds = check is not None and check()
            if holds:
                return cause
        return FailsafeCause.NONE

    @property
    def holding(self) -> bool:
        """Whether the failsafe holds the chair (it must brake rather than obey the stick)."""
        return self.cause is not FailsafeCause.NONE

    @property
    def emergency(self) -> bool:
        """Whether the stop is an ESTOP's (at the emergency deceleration)."""
        return self.cause is FailsafeCause.ESTOP

    @property
    def deceleration(self) -> float:
        """m/s² the chair brakes at while the failsafe holds: emergency for ESTOP."""
        p = self.profile
        return p.emergency_deceleration if self.emergency else p.deceleration

    def state(self, stopped: bool) -> Failsafe:
        """The failsafe as STATUS reports it, the chair standing (``stopped``) or not."""
        if self.cause is FailsafeCause.NONE:
            return Failsafe.NONE
        if self.cause is FailsafeCause.ESTOP:
            return Failsafe.ESTOP
        return Failsafe.STOPPED if stopped else Failsafe.BRAKING
