"""The human-command path on its own: whom the chair obeys, when it stops, and when it drives again.

Each test drives a :class:`HumanCommand` in front of a motion limiter, as the manual drive does,
with JOYSTICK and ESTOP frames through a real receiver on a clock the test moves (10 ms ticks)."""
import pytest
from hypothesis import given, settings, strategies as st

from wheelchair_sim.drive.command import HumanCommand
from wheelchair_sim.drive.profile import DriveProfile, MotionLimiter
from wheelchair_sim.protocol import Receiver, Transmitter, dbc
from wheelchair_sim.protocol.messages import EmergencyStop, Failsafe, FailsafeCause, Joystick

PROFILE = DriveProfile()
DT = 0.01  # s, the control tick
STICK, STRANGER = 2, 9  # node ids of the chair's joystick and another one
PUSH, NEUTRAL = (600, 0), (0, 0)


class Chair:
    """A chair's controller: its human command, its motion limiter and the bus it listens on."""

    def __init__(self, joystick_node_id=None, checks=None) -> None:
        self.now = 0.0
        self.receiver = Receiver(lambda: self.now)
        self.notes: list[str] = []
        self.command = HumanCommand(PROFILE, self.receiver, lambda: self.now, self.notes.append,
                                    joystick_node_id, checks=checks)
        self.limiter = MotionLimiter(PROFILE)
        self.senders = {node_id: Transmitter(node_id) for node_id in (STICK, STRANGER)}
        self.speeds: list[float] = []  # m/s after each tick
        self.command.start()

    def hear(self, message, node_id=STICK) -> None:
        frame = self.senders[node_id].encode(message, self.now)
        assert self.command.hear(self.receiver.receive(frame))

    def tick(self) -> float:
        command = self.command
        command.update(stopped=self.limiter.stopped)
        if command.holding:
            v, _ = self.limiter.stop(DT, command.deceleration)
        else:
            v, _ = self.limiter.step(*command.demand, DT)
        self.now += DT
        self.speeds.append(v)
        return v

    def drive(self, seconds: float, stick=PUSH, node_id=STICK) -> float:
        """The stick held at ``stick`` (sent every tick) for ``seconds``; the speed at the end."""
        for _ in range(round(seconds / DT)):
            self.hear(Joystick(*stick), node_id)
            self.tick()
        return self.speeds[-1]

    def silent(self, seconds: float) -> float:
        """No JOYSTICK frame for ``seconds`` (a cut cable); the speed at the end."""
        for _ in range(round(seconds / DT)):
            self.tick()
        return self.speeds[-1]

    def events(self) -> list[tuple[str, str]]:
        return [(cause, what) for _, cause, what in self.command.failsafe_events]


def driving() -> Chair:
    """A chair that has been readied (stick at neutral) and driven for a second."""
    chair = Chair()
    chair.drive(0.1, NEUTRAL)
    assert chair.drive(1.0) > 0.5
    return chair


def stale_after() -> float:
    return Receiver(lambda: 0.0).timeouts(dbc.default_catalog().by_name["JOYSTICK"]).stale_after


def test_the_chair_holds_until_the_stick_has_been_at_neutral():
    chair = Chair()
    assert chair.command.cause is FailsafeCause.JOYSTICK_LINK  # nothing heard yet
    assert chair.drive(0.5) == 0.0  # pushed from the start: not a human who let go first
    chair.drive(0.05, NEUTRAL)
    assert not chair.command.holding and "ready: joystick at neutral" in chair.notes
    assert chair.drive(0.5) > 0.0
    assert chair.events() == [("JOYSTICK_LINK", "waiting for the joystick"),
                              ("JOYSTICK_LINK", "cleared")]


def test_a_stale_joystick_link_brakes_the_chair_at_the_profiles_deceleration():
    chair = driving()
    silence = 0.0
    while not chair.command.holding:  # the chair drives on the last stick until the link is stale
        chair.silent(DT)
        silence += DT
    assert silence == pytest.approx(stale_after(), abs=DT + 1e-9)
    assert chair.command.cause is FailsafeCause.JOYSTICK_LINK
    assert "failsafe: JOYSTICK link stale; braking" in chair.notes
    assert chair.speeds[-1] == pytest.approx(chair.speeds[-2] - PROFILE.deceleration * DT)
    assert chair.silent(1.0) == 0.0 and chair.command.state(chair.limiter.stopped) is Failsafe.STOPPED


def test_a_released_stick_stops_the_chair_without_a_failsafe():
    chair = driving()
    assert chair.drive(2.0, NEUTRAL) == 0.0
    assert not chair.command.holding and chair.command.demand == (0.0, 0.0)
    assert ("JOYSTICK_LINK", "braking") not in chair.events()


def test_a_push_held_through_the_failsafe_does_not_drive_until_the_stick_is_released():
    chair = driving()
    chair.silent(1.0)
    assert chair.drive(1.0) == 0.0  # the link is back, the stick still pushed
    assert chair.command.cause is FailsafeCause.JOYSTICK_LINK and chair.command.joystick_ok


def test_after_a_failsafe_neutral_then_push_drives_again():
    chair = driving()
    chair.silent(1.0)
    chair.drive(0.05, NEUTRAL)
    assert not chair.command.holding
    assert "failsafe cleared (JOYSTICK link stale): stick back at neutral" in chair.notes
    assert chair.drive(0.5) > 0.0
    assert chair.events()[-2:] == [("JOYSTICK_LINK", "braking"), ("JOYSTICK_LINK", "cleared")]


def test_an_estop_brakes_at_the_emergency_deceleration_and_holds_until_neutral():
    chair = driving()
    cruising = chair.speeds[-1]
    chair.hear(EmergencyStop())
    assert chair.drive(DT) == pytest.approx(cruising - PROFILE.emergency_deceleration * DT)
    assert chair.command.state(chair.limiter.stopped) is Failsafe.ESTOP
    assert chair.drive(2.0) == 0.0  # pushed on: it stands
    chair.drive(0.05, NEUTRAL)
    assert not chair.command.holding and chair.drive(0.5) > 0.0


def test_an_estop_outranks_a_stale_link():
    chair = driving()
    chair.silent(stale_after() + DT)
    braking = chair.speeds[-1]
    chair.hear(EmergencyStop(), STRANGER)  # any node may stop the chair
    assert chair.silent(DT) == pytest.approx(braking - PROFILE.emergency_deceleration * DT)
    assert chair.command.cause is FailsafeCause.ESTOP


def test_a_second_joystick_is_ignored():
    chair = Chair()
    chair.drive(0.1, NEUTRAL)
    assert chair.command.joystick_id == STICK
    assert "following the joystick of node 2 (the first heard)" in chair.notes
    for _ in range(100):  # a stranger pushes (heard last) while the chair's own stick is released
        chair.hear(Joystick(*NEUTRAL))
        chair.hear(Joystick(*PUSH), STRANGER)
        chair.tick()
    assert chair.speeds[-1] == 0.0 and chair.command.neutral


def test_a_configured_joystick_is_obeyed_even_when_another_is_heard_first():
    chair = Chair(joystick_node_id=STICK)
    chair.drive(0.5, NEUTRAL, node_id=STRANGER)
    chair.drive(0.5, PUSH, node_id=STRANGER)
    assert chair.command.stick is None and chair.speeds[-1] == 0.0
    assert chair.command.cause is FailsafeCause.JOYSTICK_LINK  # its own joystick is silent


def test_a_nodes_own_causes_go_through_the_same_latch_by_priority():
    pose_lost = False
    chair = Chair(checks={FailsafeCause.POSE_LINK: lambda: pose_lost})
    chair.drive(0.1, NEUTRAL)
    chair.drive(1.0)
    chair.command.latch(FailsafeCause.BLOCKED)  # a node's latched cause (a stalled wheel)
    chair.drive(0.1)
    assert chair.command.cause is FailsafeCause.BLOCKED
    pose_lost = True  # a check of higher priority takes over the report
    chair.drive(DT)
    assert chair.command.cause is FailsafeCause.POSE_LINK
    pose_lost = False
    assert chair.drive(2.0) == 0.0 and chair.command.cause is FailsafeCause.BLOCKED  # still latched
    chair.drive(DT, NEUTRAL)  # standing, released: the latch goes, and with it the failsafe
    assert not chair.command.holding and chair.drive(0.5) > 0.0
    assert chair.events()[-2:] == [("BLOCKED", "braking"), ("BLOCKED", "cleared")]


def test_the_component_keeps_estop_and_the_joystick_link_to_itself():
    with pytest.raises(ValueError, match="ESTOP"):
        Chair(checks={FailsafeCause.ESTOP: lambda: False})


def test_a_stick_pushed_at_power_on_is_named_as_what_holds_the_chair_once():
    chair = Chair()
    assert chair.drive(0.5) == 0.0
    told = [n for n in chair.notes if "release it" in n]
    assert told == ["the chair holds (JOYSTICK_LINK over): the stick is pushed; release it to "
                    "drive (neutral, then push)"]
    chair.drive(0.05, NEUTRAL)
    assert chair.drive(1.0) > 0.5  # released, then pushed: drives


def test_a_joystick_that_reports_a_fault_stops_the_chair_until_it_is_well_and_neutral():
    """A driver whose device is gone sends a neutral stick with HEARTBEAT health ERROR: the
    chair is held by FAULT, not driven by the stick, until the joystick is well again; then
    neutral, then push."""
    from wheelchair_sim.protocol.heartbeat import NodeTable
    from wheelchair_sim.protocol.messages import Health, Heartbeat, NodeState, NodeType

    chair = Chair()
    table = NodeTable(lambda: chair.now)
    chair.command.peers = table
    beat = lambda health: table.update(STICK, Heartbeat(NodeType.JOYSTICK, NodeState.OPERATIONAL,  # noqa: E731
                                                        health, chair.now))
    beat(Health.OK)
    chair.drive(0.1, NEUTRAL)
    assert chair.drive(1.0) > 0.5
    beat(Health.ERROR)
    chair.drive(1.0)  # the stick (a replayed push, say) does not count: the joystick is faulty
    assert chair.command.cause is FailsafeCause.FAULT and chair.speeds[-1] == 0.0
    assert ("FAULT", "braking") in chair.events()
    beat(Health.WARNING)  # back, not yet armed: the chair needs neutral first
    assert chair.drive(0.5) == 0.0
    chair.drive(0.05, NEUTRAL)
    assert chair.drive(1.0) > 0.5


@pytest.mark.parametrize("top", [0.8, 1.0, 1.67, 0.37])
def test_a_limiter_let_go_from_top_speed_comes_to_a_stop(top):
    """From the top speed of any profile, a zero demand brings the limiter to ``stopped``: a
    gap its jerk-limited rate cannot close in floating point (0.8 m/s left 4e-20 m/s, rate 0,
    forever) is settled."""
    limiter = MotionLimiter(DriveProfile(max_forward_speed=top))
    while limiter.velocity[0] < top - 1e-9:
        limiter.step(top, 0.0, 0.01)
    steps = 0
    while not limiter.stopped and steps < 1000:
        limiter.step(0.0, 0.0, 0.01)
        steps += 1
    assert limiter.stopped and limiter.velocity == (0.0, 0.0)
    assert steps * 0.01 < 2 * top / DriveProfile(max_forward_speed=top).deceleration + 1.0


def _stepped(limiter: MotionLimiter, v: float, omega: float, hold: int, most: int):
    """What stepping a copy gives: ``hold`` steps of the demand, then stops until at rest."""
    twin = limiter.copy()
    velocities = [twin.step(v, omega, 0.01) for _ in range(hold)]
    for _ in range(most):
        if twin.stopped:
            break
        velocities.append(twin.step(0.0, 0.0, 0.01))
    return velocities


@settings(max_examples=200, deadline=None)
@given(warm=st.lists(st.tuples(st.floats(-1.5, 2.0), st.floats(-2.5, 2.5)), max_size=40),
       demand=st.tuples(st.floats(-1.5, 2.0), st.floats(-2.5, 2.5)),
       hold=st.integers(1, 80), most=st.integers(0, 400))
def test_a_limiters_course_is_its_copys_steps_number_for_number(warm, demand, hold, most):
    """The collision monitor's sweep rolls each channel out by itself (:meth:`course`): the same
    floats as stepping a copy of the limiter, from any state (values and rates) it was driven
    to, a channel's course kept for a second demand that shares its target; the limiter
    itself untouched."""
    limiter = MotionLimiter(DriveProfile())
    for v, omega in warm:
        limiter.step(v, omega, 0.01)
    state = (limiter._v.value, limiter._v.rate, limiter._omega.value, limiter._omega.rate)
    assert limiter.course(*demand, 0.01, hold, most) == _stepped(limiter, *demand, hold, most)
    slower = (demand[0] * 0.5, demand[1])  # shares the turn's course with the first
    assert limiter.course(*slower, 0.01, hold, most) == _stepped(limiter, *slower, hold, most)
    assert (limiter._v.value, limiter._v.rate, limiter._omega.value, limiter._omega.rate) == state
