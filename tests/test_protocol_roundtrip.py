"""Every message survives encode -> frame -> decode at its minimum, maximum and typical values."""
import dataclasses
import math

import pytest

from wheelchair_sim.protocol import EncodeError, Receiver, Transmitter, dbc
from wheelchair_sim.protocol import messages as m
from protocol_support import ManualClock

CATALOG = dbc.default_catalog()
TYPICAL = [
    m.EmergencyStop(m.StopReason.OBSTACLE),
    m.WheelCommand(left=4.321, right=-0.857, mode=m.WheelMode.DRIVE),
    m.Joystick(forward=640, turn=-125, buttons=0b101),
    m.WheelOdometry(left_ticks=123_456, right_ticks=16_000_001),
    m.Imu(yaw_rate=0.5236, forward_accel=0.981, lateral_accel=-0.25),
    m.Pose(x=12.345, y=-6.789),
    m.PoseHeading(theta=-2.7183, std_x=0.012, std_y=0.034, std_theta=0.005),
    m.Status(m.DriveMode.SHARED, m.Maneuver.AVOID_LEFT, m.Failsafe.NONE, m.FailsafeCause.NONE, r_a=2.5e-3),
    m.Heartbeat(m.NodeType.ESTIMATOR, m.NodeState.OPERATIONAL, m.Health.WARNING, uptime=3600.25),
    m.FreshnessSync(m.CommandLink.WHEEL_CMD, freshness_high=0x0123456789),
]


def extreme(spec: dbc.MessageSpec, pick) -> object:
    """The message with every field at its minimum (pick=min) or maximum (pick=max)."""
    hints = dict(spec.enums)
    values = {}
    for check in spec.checks:
        if check.name in hints:
            values[check.name] = hints[check.name](pick(check.choices))
        else:
            value = pick((check.minimum, check.maximum))
            values[check.name] = int(value) if spec.dbc.get_signal_by_name(check.name).scale == 1 and not check.is_float else value
    return spec.cls(**values)


def cases():
    for spec in CATALOG:
        yield pytest.param(extreme(spec, min), id=f"{spec.name}-min")
        yield pytest.param(extreme(spec, max), id=f"{spec.name}-max")
    for message in TYPICAL:
        yield pytest.param(message, id=f"{message.MESSAGE}-typical")


def close(sent, got, spec: dbc.MessageSpec) -> bool:
    for field in dataclasses.fields(sent):
        a, b = getattr(sent, field.name), getattr(got, field.name)
        signal = spec.dbc.get_signal_by_name(field.name)
        if signal.is_float:
            if not math.isclose(a, b, rel_tol=1e-7, abs_tol=1e-30):
                return False
        elif abs(a - b) > signal.scale / 2 + 1e-12:
            return False
        if type(a) is not type(b) and not (isinstance(a, float) or isinstance(b, float)):
            return False
    return True


@pytest.mark.parametrize("message", list(cases()))
def test_round_trip(message):
    spec = CATALOG.by_class[type(message)]
    frame = Transmitter(node_id=7).encode(message)
    assert frame.arbitration_id == spec.dbc.frame_id | 7 and len(frame.data) == 8 and not frame.is_extended_id
    result = Receiver(ManualClock()).receive(frame)
    assert result.accepted, result
    assert result.node_id == 7
    assert close(message, result.message, spec), (message, result.message)


def test_values_are_rounded_to_the_nearest_step_not_truncated():
    received = Receiver(ManualClock()).receive(Transmitter(1).encode(m.WheelCommand(0.0016, -0.0016)))
    assert received.message.left == pytest.approx(0.002) and received.message.right == pytest.approx(-0.002)


@pytest.mark.parametrize("message, complaint", [
    (m.WheelCommand(16.5, 0.0), "left"),
    (m.Joystick(1001, 0), "forward"),
    (m.WheelCommand(float("nan"), 0.0), "only finite values"),
    (m.Status(m.DriveMode.HUMAN, m.Maneuver.NONE, m.Failsafe.NONE, m.FailsafeCause.NONE, float("inf")), "finite"),
    (m.Heartbeat(m.NodeType.PLANT, 5, m.Health.OK, 1.0), "none of the DBC's values"),  # state 5 is undefined
    (m.Joystick("full", 0), "not a number"),
])
def test_a_message_out_of_its_dbc_range_is_refused_when_sent(message, complaint):
    with pytest.raises(EncodeError, match=complaint):
        Transmitter(1).encode(message)


def test_a_transmitter_refuses_to_authenticate_what_is_not_a_command():
    with pytest.raises(ValueError, match="POSE not authenticated"):
        Transmitter(1, sends=("POSE",))


def test_covariance_saturates_when_made_from_variances():
    heading = m.PoseHeading.from_variances(0.1, var_x=1e-4, var_y=100.0, var_theta=-1e-12)
    assert heading.std_x == pytest.approx(0.01) and heading.std_y == 4.095 and heading.std_theta == 0.0
    assert Receiver(ManualClock()).receive(Transmitter(4).encode(heading)).accepted
