"""A node notices a burst of BAD_MAC rejections on a link: it notes it once, its HEARTBEAT health
is WARNING while the burst lasts and OK after (docs/protocol.md, "Link monitor")."""
from wheelchair_sim.nodes.base import Node, RunContext
from wheelchair_sim.protocol import Receiver, Transmitter, secoc
from wheelchair_sim.protocol import messages as m
from wheelchair_sim.protocol.settings import ProtocolSettings
from protocol_support import ManualClock

KEY = secoc.parse_key("3e" * 32, "test")
WRONG_KEY = secoc.SecretKey(bytes(range(32)))
NAV = 1


class Listener(Node):
    subscribes = ("WHEEL_CMD",)


def keyed_node(clock):
    node = Listener("plant", 3, RunContext(clock, key=KEY, settings=ProtocolSettings()))
    node.start()
    return node


def healths(node) -> list[m.Health]:
    receiver = Receiver(lambda: 0.0)
    beats = [receiver.receive(frame) for frame in node.take_outbox()]
    return [b.message.health for b in beats if b.accepted and isinstance(b.message, m.Heartbeat)]


def run(node, clock, seconds, each_tick=None):
    for _ in range(round(seconds / 0.01)):
        clock.advance(0.01)
        if each_tick:
            each_tick()
        node.run_due()


def test_a_burst_of_forged_commands_is_noted_once_and_turns_the_heartbeat_to_warning():
    clock = ManualClock()
    node = keyed_node(clock)
    genuine = Transmitter(NAV, key=KEY, sends=("WHEEL_CMD",))
    forger = Transmitter(NAV, key=WRONG_KEY, sends=("WHEEL_CMD",))
    for frame in genuine.sync_frames():
        node.handle(frame)
    run(node, clock, 0.5, lambda: node.handle(genuine.encode(m.WheelCommand(1.0, 1.0))))
    assert set(healths(node)) == {m.Health.OK}

    def attacked_tick():
        node.handle(genuine.encode(m.WheelCommand(1.0, 1.0)))
        node.handle(forger.encode(m.WheelCommand(9.0, 9.0)))  # 100 forgeries a second
    run(node, clock, 2.0, attacked_tick)
    assert set(healths(node)[2:]) == {m.Health.WARNING}  # from the first check after the burst on
    notes = [e.text for e in node.stats.events if "under attack" in e.text]
    assert notes == ["link WHEEL_CMD from node 1 under attack or on a wrong key: 5 or more bad MACs within 1 s"]
    assert node.links_under_attack == {(NAV, "WHEEL_CMD")}

    run(node, clock, 2.0, lambda: node.handle(genuine.encode(m.WheelCommand(1.0, 1.0))))
    assert healths(node)[-5:] == [m.Health.OK] * 5  # a second after the last forgery: over
    assert not node.links_under_attack
    # the genuine link carried on throughout
    link = node.receiver.link(NAV, "WHEEL_CMD")
    assert link.received == 450 and link.rejected and not link.under_attack


def test_a_few_bad_macs_are_not_an_attack():
    clock = ManualClock()
    node = keyed_node(clock)
    genuine = Transmitter(NAV, key=KEY, sends=("WHEEL_CMD",))
    for frame in genuine.sync_frames():
        node.handle(frame)
    forged = Transmitter(NAV, key=WRONG_KEY, sends=("WHEEL_CMD",))
    ticks = iter(range(10_000))

    def tick():
        node.handle(genuine.encode(m.WheelCommand(1.0, 1.0)))
        if next(ticks) % 30 == 0:  # one forgery every 300 ms: 4 in any second, under the alarm's 5
            node.handle(forged.encode(m.WheelCommand(9.0, 9.0)))
    run(node, clock, 3.0, tick)
    assert node.receiver.link(NAV, "WHEEL_CMD").rejected
    assert set(healths(node)) == {m.Health.OK}
    assert not [e for e in node.stats.events if "under attack" in e.text]


def test_a_flapping_alarm_is_noted_at_most_once_per_interval():
    clock = ManualClock()
    node = keyed_node(clock)
    forged = Transmitter(NAV, key=WRONG_KEY, sends=("WHEEL_CMD",))
    for frame in Transmitter(NAV, key=KEY, sends=("WHEEL_CMD",)).sync_frames():
        node.handle(frame)
    for _ in range(8):  # bursts of 0.3 s every 2 s: the alarm rises and clears eight times
        run(node, clock, 0.3, lambda: node.handle(forged.encode(m.WheelCommand(9.0, 9.0))))
        run(node, clock, 1.7)
    notes = [e for e in node.stats.events if "under attack" in e.text]
    assert len(notes) == 2  # at about 0 s and 12 s
    assert notes[1].time - notes[0].time >= Node.ATTACK_NOTE_INTERVAL


def test_secoc_sync_frames_are_counted_as_sent():
    clock = ManualClock()
    node = keyed_node(clock)
    frames = []
    for _ in range(250):  # 2.5 s: heartbeats every 0.1 s, syncs every second
        clock.advance(0.01)
        node.run_due()
        frames += node.take_outbox()
    syncs = [f for f in frames if f.arbitration_id >> 7 == 0]
    assert len(syncs) == 3  # the ESTOP link's sync at 0.01, 1.01 and 2.01 s
    assert node.stats.sent == len(frames)
