"""The typed messages of the wheelchair bus, one frozen dataclass per DBC message.

Field names are the DBC signal names, minus the link fields (``crc``, ``counter``, ``mac``) that
the link layer fills in; a test checks the two stay in step. Units are SI as stated in the DBC
(rad/s, m, m/s^2, rad, s). Enumerations mirror the DBC value tables.

The sending node is not a field: it travels in the identifier (bits 6..0, see ``dbc``).
"""
from __future__ import annotations

import dataclasses
import enum
import math
from typing import ClassVar


class StopReason(enum.IntEnum):
    BUTTON = 0
    OBSTACLE = 1
    LINK_LOST = 2
    FAULT = 3
    OPERATOR = 4
    TEST = 5


class WheelMode(enum.IntEnum):
    """DRIVE follows the set-points; BRAKE stops within the deceleration limit."""

    DRIVE = 0
    BRAKE = 1


class DriveMode(enum.IntEnum):
    """Who leads: the human alone, shared, or the autonomous navigation module (paper R_a)."""

    HUMAN = 0
    SHARED = 1
    AUTONOMOUS = 2


class Maneuver(enum.IntEnum):
    NONE = 0
    FREE_DRIVE = 1
    APPROACH_OBSTACLE = 2
    AVOID_LEFT = 3
    AVOID_RIGHT = 4
    PASS_DOOR = 5
    STOP = 6  # no way round: a dead end, a wall across the corridor


class Failsafe(enum.IntEnum):
    NONE = 0
    BRAKING = 1
    STOPPED = 2
    ESTOP = 3


class FailsafeCause(enum.IntEnum):
    NONE = 0
    JOYSTICK_LINK = 1
    POSE_LINK = 2
    ODOM_LINK = 3
    ESTOP = 4
    NODE_OFFLINE = 5
    FAULT = 6
    BLOCKED = 7  # wheels commanded, no motion measured (a stalled or blocked chair)
    NO_PATH = 8  # the deliberative layer finds no way: a start or goal in an obstacle, no route


class RangeStatus(enum.IntEnum):
    """A sonar reading's status in a RANGE frame."""

    OK = 0
    NO_ECHO = 1  # nothing within the sonar's maximum range, or a dropout
    FAULT = 2
    ABSENT = 3  # no sonar in this slot of the group


class NodeType(enum.IntEnum):
    OTHER = 0
    NAVIGATION = 1
    JOYSTICK = 2
    PLANT = 3
    ESTIMATOR = 4


class NodeState(enum.IntEnum):
    """As DroneCAN NodeStatus.mode."""

    OPERATIONAL = 0
    INITIALIZATION = 1
    MAINTENANCE = 2
    SOFTWARE_UPDATE = 3
    OFFLINE = 7


class Health(enum.IntEnum):
    """As DroneCAN NodeStatus.health."""

    OK = 0
    WARNING = 1
    ERROR = 2
    CRITICAL = 3


class CommandLink(enum.IntEnum):
    """The authenticated command messages, by function code (SECOC_SYNC.link)."""

    ESTOP = 1
    WHEEL_CMD = 2
    JOYSTICK = 3


_message = dataclasses.dataclass(frozen=True, slots=True)


@_message
class EmergencyStop:
    """ESTOP: stop now. Sent by any node on an event."""

    MESSAGE: ClassVar[str] = "ESTOP"
    reason: StopReason = StopReason.BUTTON


@_message
class WheelCommand:
    """WHEEL_CMD: wheel angular speed set-points [rad/s], positive drives forward."""

    MESSAGE: ClassVar[str] = "WHEEL_CMD"
    left: float
    right: float
    mode: WheelMode = WheelMode.DRIVE


@_message
class Joystick:
    """JOYSTICK: deflection in thousandths of full scale, -1000..1000 (MAVLink MANUAL_CONTROL).

    ``forward`` > 0 drives forward; ``turn`` > 0 turns counter-clockwise (left, REP 103).
    ``buttons`` is a bit mask (bit 0 mode, bit 1 stop, bit 2 horn).
    """

    MESSAGE: ClassVar[str] = "JOYSTICK"
    forward: int
    turn: int
    buttons: int = 0


@_message
class WheelOdometry:
    """WHEEL_ODOM: encoder positions [ticks], each wrapping modulo 2**24."""

    MESSAGE: ClassVar[str] = "WHEEL_ODOM"
    TICK_MODULUS: ClassVar[int] = 1 << 24
    left_ticks: int
    right_ticks: int


@_message
class Imu:
    """IMU: yaw rate [rad/s, CCW positive], forward and lateral specific force [m/s^2], body frame."""

    MESSAGE: ClassVar[str] = "IMU"
    yaw_rate: float
    forward_accel: float
    lateral_accel: float


@_message
class Pose:
    """POSE: estimated position in the world frame [m]; paired with PoseHeading by counter."""

    MESSAGE: ClassVar[str] = "POSE"
    x: float
    y: float


@_message
class PoseHeading:
    """POSE_HEADING: heading theta [rad] in (-pi, pi] and standard deviations of x, y [m], theta [rad]."""

    MESSAGE: ClassVar[str] = "POSE_HEADING"
    STD_MAX: ClassVar[float] = 4.095
    theta: float
    std_x: float
    std_y: float
    std_theta: float

    @classmethod
    def from_variances(cls, theta: float, var_x: float, var_y: float, var_theta: float) -> "PoseHeading":
        """From the covariance diagonal [m^2, m^2, rad^2]; standard deviations saturate at 4.095."""

        def std(variance: float) -> float:
            return min(math.sqrt(max(variance, 0.0)), cls.STD_MAX)

        return cls(theta, std(var_x), std(var_y), std(var_theta))


@_message
class Status:
    """STATUS: navigation controller mode, maneuver and the DL's confidence in it (0 … 1),
    failsafe, and R_a (dimensionless penalty)."""

    MESSAGE: ClassVar[str] = "STATUS"
    mode: DriveMode
    maneuver: Maneuver
    failsafe: Failsafe
    failsafe_cause: FailsafeCause
    r_a: float
    confidence: float = 0.0


@_message
class Heartbeat:
    """HEARTBEAT: node type, state, health and uptime [s] on the node's clock."""

    MESSAGE: ClassVar[str] = "HEARTBEAT"
    node_type: NodeType
    state: NodeState
    health: Health
    uptime: float


@_message
class FreshnessSync:
    """SECOC_SYNC: the next freshness value of a command link, high bits (see ``secoc``)."""

    MESSAGE: ClassVar[str] = "SECOC_SYNC"
    link: CommandLink
    freshness_high: int


@_message
class Range:
    """RANGE: one firing group of the sonar ring: sonars ``group + k·G`` in slots k = 0, 1, 2
    (G: the ring's number of groups), ranges [m] valid where their status is OK."""

    MESSAGE: ClassVar[str] = "RANGE"
    SLOTS: ClassVar[int] = 3
    RANGE_MAX: ClassVar[float] = 16.383
    group: int
    range_0: float
    status_0: RangeStatus
    range_1: float
    status_1: RangeStatus
    range_2: float
    status_2: RangeStatus

    @classmethod
    def of(cls, group: int, ranges) -> "Range":
        """The frame of ``group`` with up to three ranges (m; ``inf``: no echo, NaN: a fault)."""
        slots = []
        for slot in range(cls.SLOTS):
            r = ranges[slot] if slot < len(ranges) else None
            if r is None:
                slots += [0.0, RangeStatus.ABSENT]
            elif math.isnan(r):
                slots += [0.0, RangeStatus.FAULT]
            elif math.isinf(r):
                slots += [0.0, RangeStatus.NO_ECHO]
            else:
                slots += [min(max(float(r), 0.0), cls.RANGE_MAX), RangeStatus.OK]
        return cls(group, *slots)

    def readings(self) -> tuple[tuple[int, float], ...]:
        """(slot, range) of the slots that hold a sonar: range in m, ``inf`` no echo, NaN fault."""
        out = []
        for slot in range(self.SLOTS):
            status = getattr(self, f"status_{slot}")
            if status is RangeStatus.ABSENT:
                continue
            value = getattr(self, f"range_{slot}")
            out.append((slot, value if status is RangeStatus.OK else
                        math.inf if status is RangeStatus.NO_ECHO else math.nan))
        return tuple(out)


ALL: tuple[type, ...] = (
    EmergencyStop,
    WheelCommand,
    Joystick,
    WheelOdometry,
    Imu,
    Pose,
    PoseHeading,
    Status,
    Heartbeat,
    FreshnessSync,
    Range,
)
BY_NAME: dict[str, type] = {cls.MESSAGE: cls for cls in ALL}
