"""The gateway's MAVLink inbox under attack and garbage: with a key, unsigned, badly signed and
replayed control messages are never accepted, each counted (10⁴ and more, in a bounded loop);
garbage datagrams, MAVLink 1 frames, other system ids and axes out of range are dropped and
counted, the gateway stays up, and the chair's stick stays neutral throughout. The signing
timestamp survives a restart on a host whose clock was never set."""
import numpy as np
import pytest

from wheelchair_sim.nodes.base import RunContext
from wheelchair_sim.nodes.mavlink_gateway import MavlinkGateway, MavlinkGatewayConfig
from wheelchair_sim.protocol import Receiver
from wheelchair_sim.protocol.messages import Joystick
from wheelchair_sim.teleoperation.inbox import Drop
from wheelchair_sim.teleoperation.mavlink import dialect, endpoint, sign
from wheelchair_sim.teleoperation.signing import key_from_text

KEY = key_from_text("correct horse battery staple")
WRONG_KEY = key_from_text("Tr0ub4dor&3")
ATTACKS_EACH = 3400  # × 3 kinds > 10⁴


class InjectedLink:
    """A GCS link a test feeds: the datagrams it queues arrive at the gateway's next period."""

    def __init__(self, wall_time=0.0):
        self.queued, self.sent, self.wall = [], [], wall_time

    def receive(self, now):
        out, self.queued = [(now, d) for d in self.queued], []
        return out

    def send(self, data, now):
        self.sent.append(data)

    def signing_time(self):
        return self.wall

    def close(self):
        pass


class Clock:
    now = 0.0

    def __call__(self):
        return self.now


def client(key=None, system=255, timestamp=1):
    packets = []
    mav = endpoint(system, 190, packets.append)
    if key is not None:
        sign(mav, key, timestamp=timestamp)
    return mav, packets


def gateway_with(monkeypatch, tmp_path, key=KEY, link=None):
    if key is None:
        monkeypatch.delenv("WHEELCHAIR_MAVLINK_KEY", raising=False)
    else:
        monkeypatch.setenv("WHEELCHAIR_MAVLINK_KEY", key.hex())
    clock = Clock()
    link = link or InjectedLink()
    config = MavlinkGatewayConfig(signing={"timestamp_file": str(tmp_path / "timestamp")})
    gateway = MavlinkGateway("gateway", 10, RunContext(clock), config, link=link)
    gateway.start()
    return gateway, link, clock


def sticks_sent(gateway):
    receiver, out = Receiver(lambda: 0.0), []
    for frame in gateway.take_outbox():
        result = receiver.receive(frame)
        if result.accepted and isinstance(result.message, Joystick):
            out.append((result.message.forward, result.message.turn))
    return out


def tick(gateway, clock, dt=0.01):
    clock.now += dt
    gateway.run_due()


def arm_with_a_neutral_stream(gateway, link, clock, genuine, packets):
    genuine.manual_control_send(1, 32767, 0, 0, 32767, 0)
    genuine.command_long_send(1, 1, dialect.MAV_CMD_COMPONENT_ARM_DISARM, 0, 1, 0, 0, 0, 0, 0, 0)
    link.queued += packets
    packets.clear()
    tick(gateway, clock)
    assert gateway.armed
    gateway.take_outbox()


def test_unsigned_badly_signed_and_replayed_control_is_never_accepted(monkeypatch, tmp_path):
    gateway, link, clock = gateway_with(monkeypatch, tmp_path)
    genuine, genuine_packets = client(KEY)
    arm_with_a_neutral_stream(gateway, link, clock, genuine, genuine_packets)
    genuine.manual_control_send(1, 32767, 0, 1000, 32767, 0)  # a genuine full-ahead, captured
    captured = genuine_packets.pop()
    genuine.manual_control_send(1, 32767, 0, 0, 32767, 0)
    link.queued += [captured, genuine_packets.pop()]  # heard once, genuinely: from now on a replay
    tick(gateway, clock)
    gateway.take_outbox()
    unsigned, unsigned_packets = client()
    forger, forged_packets = client(WRONG_KEY, timestamp=10**12)  # far ahead: must not lock us out
    accepted_before = gateway.inbox.accepted["MANUAL_CONTROL"]
    sent = []
    for i in range(ATTACKS_EACH):  # bounded: 3 attacks and one genuine neutral message a period
        unsigned.manual_control_send(1, 32767, 0, 1000, 32767, 0)
        forger.manual_control_send(1, 32767, 0, 1000, 32767, 0)
        genuine.manual_control_send(1, 32767, 0, 0, 32767, 0)
        link.queued += [unsigned_packets.pop(), forged_packets.pop(), captured, genuine_packets.pop()]
        tick(gateway, clock)
        sent += sticks_sent(gateway)
    dropped = gateway.inbox.dropped
    counts = {reason.value: n for reason, n in dropped.items()}
    assert counts == {"unsigned": ATTACKS_EACH, "bad_signature": ATTACKS_EACH,
                      "replayed": ATTACKS_EACH}, counts
    # only the genuine neutral stream got through: one message a period
    assert gateway.inbox.accepted["MANUAL_CONTROL"] - accepted_before == ATTACKS_EACH
    assert set(sent) == {(0, 0)} and len(sent) == ATTACKS_EACH
    assert gateway.armed and gateway.fresh
    assert gateway.stats.handler_errors == gateway.stats.task_errors == 0
    print(f"{3 * ATTACKS_EACH} attacks: {counts}; accepted 0")


def test_garbage_mavlink1_other_systems_and_out_of_range_are_dropped_and_never_move_the_chair(
        monkeypatch, tmp_path):
    from pymavlink.dialects.v10 import ardupilotmega as v1
    gateway, link, clock = gateway_with(monkeypatch, tmp_path, key=None)
    genuine, packets = client()
    arm_with_a_neutral_stream(gateway, link, clock, genuine, packets)
    rng = np.random.default_rng(7)
    old_packets = []
    old = v1.MAVLink(type("Sink", (), {"write": staticmethod(old_packets.append)})(), 255, 190)
    stranger, stranger_packets = client(system=42)
    rounds = 2000
    sent = []
    for i in range(rounds):
        garbage = rng.integers(0, 256, int(rng.integers(1, 300)), dtype=np.uint8).tobytes()
        old.manual_control_send(1, 0, 0, 1000, 0, 0)
        stranger.manual_control_send(1, 32767, 0, 1000, 32767, 0)
        genuine.manual_control_send(1, 32767, 0, 1001, 32767, 0)  # out of range
        genuine.rc_channels_override_send(1, 1, 1500, 65535, 2600, *[65535] * 5)  # out of range
        genuine.manual_control_send(7, 32767, 0, 1000, 32767, 0)  # aimed at another vehicle
        genuine.manual_control_send(1, 32767, 0, 0, 32767, 0)  # the genuine neutral stream
        link.queued += [garbage, old_packets.pop(), stranger_packets.pop(), *packets]
        packets.clear()
        tick(gateway, clock)
        sent += sticks_sent(gateway)
    counts = {reason.value: n for reason, n in gateway.inbox.dropped.items()}
    assert counts["mavlink1"] == rounds and counts["wrong_system"] == rounds
    assert counts["out_of_range"] == 2 * rounds and counts["not_for_us"] == rounds
    assert counts.get("garbage", 0) + counts.get("bad_crc", 0) >= rounds  # every garbage datagram
    assert set(sent) == {(0, 0)} and len(sent) == rounds
    assert gateway.armed and gateway.fresh  # up, and still hearing its GCS
    assert gateway.stats.handler_errors == gateway.stats.task_errors == 0
    print(counts)


def test_a_forged_future_timestamp_does_not_lock_the_genuine_gcs_out(monkeypatch, tmp_path):
    gateway, link, clock = gateway_with(monkeypatch, tmp_path)
    forger, forged = client(WRONG_KEY, timestamp=10**13)
    forger.manual_control_send(1, 32767, 0, 1000, 32767, 0)
    genuine, packets = client(KEY, timestamp=1000)
    genuine.manual_control_send(1, 32767, 0, 0, 32767, 0)
    link.queued += [forged.pop(), packets.pop()]
    tick(gateway, clock)
    assert gateway.inbox.accepted["MANUAL_CONTROL"] == 1


def test_a_restarted_gateway_on_a_clock_never_set_is_not_locked_out(monkeypatch, tmp_path):
    gcs = endpoint(255, 190)
    sign(gcs, KEY, sign_outgoing=False)

    def heard(link):
        good = [m for data in link.sent for m in gcs.parse_buffer(data) or ()
                if not isinstance(m, dialect.MAVLink_bad_data)]
        return len(good)

    first, link, clock = gateway_with(monkeypatch, tmp_path, link=InjectedLink(wall_time=0.0))
    for _ in range(300):
        tick(first, clock)
    assert heard(link) >= 3
    first.close()
    again, link, clock = gateway_with(monkeypatch, tmp_path, link=InjectedLink(wall_time=0.0))
    for _ in range(150):
        tick(again, clock)
    assert heard(link) >= 1  # its timestamps start above the first run's: the GCS accepts them
    (tmp_path / "timestamp").unlink()
    forgetful, link, clock = gateway_with(monkeypatch, tmp_path, link=InjectedLink(wall_time=0.0))
    for _ in range(150):
        tick(forgetful, clock)
    assert heard(link) == 0  # without the saved timestamp it would be locked out


def test_a_key_file_that_cannot_be_read_is_a_config_error_naming_it(tmp_path):
    from wheelchair_sim.config import ConfigError
    config = MavlinkGatewayConfig(signing={"key_file": str(tmp_path / "missing.key")})
    with pytest.raises(ConfigError, match="missing.key"):
        MavlinkGateway("gateway", 10, RunContext(Clock()), config)


def replies(link, kind):
    """The messages of ``kind`` in what the gateway sent its GCS (decoded as a GCS would)."""
    gcs = endpoint(255, 190)
    found = []
    for datagram in link.sent:
        for message in gcs.parse_buffer(datagram) or []:
            if message.get_type() == kind:
                found.append(message)
    link.sent.clear()
    return found


def test_a_gcs_reads_the_gateways_parameters_and_cannot_change_them(monkeypatch, tmp_path):
    """QGroundControl and MAVProxy fetch parameters on connecting: the list comes whole (index
    and count), one reads by id or by index, a write is refused with the value as it stays, an
    unknown one is not answered; the failsafe's timeout is unchanged and the stick neutral."""
    gateway, link, clock = gateway_with(monkeypatch, tmp_path, key=None)
    genuine, packets = client()
    genuine.param_request_list_send(1, 0)
    link.queued += packets
    packets.clear()
    tick(gateway, clock)
    listed = replies(link, "PARAM_VALUE")
    count = len(gateway.parameters)
    assert count >= 8 and [m.param_index for m in listed] == list(range(count))
    assert {m.param_count for m in listed} == {count}
    values = {m.param_id: m.param_value for m in listed}
    assert values["TELEOP_TIMEOUT"] == pytest.approx(0.5) and values["GCS_SYSID"] == 255
    assert values["CAN_NODE_ID"] == 10 and values["RC_FWD_CH"] == 3

    genuine.param_request_read_send(1, 1, b"RC_TURN_CH", -1)
    genuine.param_request_read_send(1, 1, b"", 0)
    genuine.param_set_send(1, 1, b"TELEOP_TIMEOUT", 5.0, dialect.MAV_PARAM_TYPE_REAL32)
    genuine.param_request_read_send(1, 1, b"NO_SUCH_PARAM", -1)
    genuine.param_request_read_send(1, 1, b"", count)
    genuine.param_set_send(1, 1, b"NO_SUCH_PARAM", 1.0, dialect.MAV_PARAM_TYPE_REAL32)
    genuine.param_request_read_send(7, 1, b"RC_TURN_CH", -1)  # another vehicle's
    genuine.manual_control_send(1, 32767, 0, 0, 32767, 0)
    link.queued += packets
    packets.clear()
    tick(gateway, clock)
    answered = [(m.param_id, m.param_index, round(m.param_value, 3)) for m in replies(link, "PARAM_VALUE")]
    assert answered == [("RC_TURN_CH", 4, 1.0), ("TELEOP_TIMEOUT", 0, 0.5), ("TELEOP_TIMEOUT", 0, 0.5)]
    assert gateway.config.timeout == 0.5
    assert gateway.params == {"listed": 1, "read": 2, "set_refused": 1, "unknown": 3}
    assert gateway.inbox.dropped[Drop.NOT_FOR_US] == 1
    assert set(sticks_sent(gateway)) <= {(0, 0)}
    assert gateway.stats.handler_errors == gateway.stats.task_errors == 0
