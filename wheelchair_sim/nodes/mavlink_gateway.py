"""The MAVLink gateway: a ground-control station drives the chair over IP (teleoperation).

On the bus the gateway is a joystick module (node type JOYSTICK, its own node id, HEARTBEAT):
every JOYSTICK period (10 ms, the DBC's) it sends the remote operator's stick as JOYSTICK, so
a controller that obeys its node id (``joystick_node_id``) treats the remote operator as the
human. On the other side it speaks MAVLink 2 (pymavlink; the vehicle is ``system 1 /
component 1``) to one ground station over UDP (real time) or to a scripted stand-in (lockstep;
``wheelchair_sim.teleoperation.links``). docs/teleoperation.md is the whole story; in short:

**In.** MANUAL_CONTROL and RC_CHANNELS_OVERRIDE are the stick (the axis and channel maps:
``teleoperation.sticks``); COMMAND_LONG ``MAV_CMD_COMPONENT_ARM_DISARM`` arms and disarms
(disarmed, the stick sent is neutral; arming is refused while the GCS's stick is pushed),
``MAV_CMD_DO_FLIGHTTERMINATION`` (param1 1) is the emergency stop: one ESTOP (reason
OPERATOR) on the bus and the gateway disarms; each command is answered with COMMAND_ACK.
The parameter protocol shows the gateway's settings, read-only (:func:`gcs_parameters`).
Datagrams that are garbage, MAVLink 1, from another system id, aimed at another vehicle, out
of range or, with a key, unsigned, badly signed or replayed are dropped and counted
(``teleoperation.inbox``); none of them is a control message, so none moves the chair.

**The teleoperation failsafe.** A control stream with no good control message for
``timeout`` seconds is stale: the gateway sends neutral from its next period, its HEARTBEAT
health turns ERROR (the controller's ``FAULT`` failsafe brakes without the jerk limit) and,
when the stream comes back, it sends neutral until the GCS's stick has passed neutral (as the
joystick driver does after a replug); the controller's own "neutral, then push" holds too. The
default 0.5 s does not trip on QGroundControl's resting stick (about 5 Hz); paired with a
teleoperation drive profile of at most 0.8 m/s it stops the chair within 0.8 m of where the
link died (:func:`stopping_distance`).

**Out.** HEARTBEAT at 1 Hz (MAV_TYPE_GROUND_ROVER; base mode: armed, manual input, custom
mode = the controller's STATUS mode, 0 human / 1 shared / 2 autonomous; system status:
STANDBY disarmed, ACTIVE armed, CRITICAL while a failsafe holds or the stream is stale,
EMERGENCY after an ESTOP), LOCAL_POSITION_NED and ATTITUDE from the estimator's POSE +
POSE_HEADING (world x east, y north, so NED north = y, east = x, yaw = π/2 − θ), SYS_STATUS
(the CAN links' loss share as ``drop_rate_comm``, rejected CAN frames as ``errors_comm``) and
the CAN links' health as NAMED_VALUE_FLOAT (``<link><node>.loss|crc|age``), each at its rate.

**Signing** (``signing``): with a key (``teleoperation.signing``: a file or ``$WHEELCHAIR_
MAVLINK_KEY``, 64 hex digits or a passphrase) every packet out is signed and only signed,
fresh packets in are taken; the signing timestamp is saved, so a restarted gateway is not
locked out.
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from typing import ClassVar

import pydantic

from .. import seeds
from ..config import StrictConfig
from ..drive.profile import DriveProfile, MotionLimiter, stick_is_neutral
from ..protocol import dbc
from ..protocol.link import Reason
from ..protocol.messages import (DriveMode, EmergencyStop, Failsafe, Health, Joystick, NodeType,
                                 Pose, PoseHeading, Status, StopReason)
from ..teleoperation import links, signing
from ..teleoperation.inbox import Drop, MavlinkInbox
from ..teleoperation.mavlink import VEHICLE_COMPONENT, VEHICLE_SYSTEM, dialect, endpoint, sign
from ..teleoperation.sticks import OutOfRange, RcChannelMap, RcOverride, Stick, from_manual_control
from .base import Node, RunContext
from .pose_pairing import PosePairing

#: the gateway's node id in the shipped scenarios (free in all of them; docs/teleoperation.md)
DEFAULT_NODE_ID = 10
#: the random stream of a scripted GCS's link impairment
GCS_STREAM = "mavlink gcs"
#: abbreviations of the CAN links in NAMED_VALUE_FLOAT names (10 characters at most)
LINK_NAMES = {"POSE": "PO", "POSE_HEADING": "PH", "STATUS": "ST", "HEARTBEAT": "HB"}


class SigningConfig(StrictConfig):
    """Where the gateway's MAVLink 2 signing key comes from (never the scenario itself)."""

    key_file: str | None = pydantic.Field(None, description="a file holding 64 hex digits or a passphrase")
    key_env: str | None = pydantic.Field(signing.KEY_ENV, description="else this environment variable")
    timestamp_file: str | None = pydantic.Field(
        None, description="where the signing timestamp is kept across restarts (real time); "
                          "None: $XDG_STATE_HOME/wheelchair-sim/mavlink-signing-<node>.timestamp")


class TelemetryRates(StrictConfig):
    """Hz of each telemetry stream (0: off); HEARTBEAT is always 1 Hz."""

    position: pydantic.confloat(ge=0, le=50) = 10.0
    attitude: pydantic.confloat(ge=0, le=50) = 10.0
    sys_status: pydantic.confloat(ge=0, le=10) = 1.0
    link_health: pydantic.confloat(ge=0, le=10) = 1.0


class MavlinkGatewayConfig(StrictConfig):
    udp: str | None = pydantic.Field(
        None, description="HOST:PORT to listen on for the GCS (real time), e.g. 127.0.0.1:14550")
    gcs: links.ScriptedGcsConfig | None = pydantic.Field(
        None, description="a scripted GCS instead of the socket (lockstep runs)")
    timeout: pydantic.confloat(gt=0.0, le=5.0) = pydantic.Field(
        0.5, description="s without a good control message before the stream is stale")
    gcs_system_id: pydantic.conint(ge=1, le=255) | None = pydantic.Field(
        255, description="the GCS's MAVLink system id (QGroundControl's, MAVProxy's); None: any")
    rc_channels: RcChannelMap = RcChannelMap()
    telemetry: TelemetryRates = TelemetryRates()
    signing: SigningConfig = SigningConfig()
    pose_node_id: pydantic.conint(ge=1, le=127) | None = pydantic.Field(
        None, description="whose POSE + POSE_HEADING the telemetry shows; None: the first heard")
    status_node_id: pydantic.conint(ge=1, le=127) | None = pydantic.Field(
        None, description="the controller whose STATUS gives the mode and failsafe; None: the first heard")

    @pydantic.model_validator(mode="after")
    def _one_gcs(self):
        if self.udp is not None and self.gcs is not None:
            raise ValueError("udp (a real GCS) and gcs (a scripted one) exclude each other")
        if self.udp is not None:
            links.parse_address(self.udp, "udp")
        return self


def gcs_parameters(config: MavlinkGatewayConfig, node_id: int) -> tuple[tuple[str, float], ...]:
    """What a GCS sees as the gateway's parameters (MAVLink's 16-character ids, REAL32 values),
    in index order: its settings, read-only (docs/teleoperation.md)."""
    rc, rates = config.rc_channels, config.telemetry
    return (("TELEOP_TIMEOUT", config.timeout), ("GCS_SYSID", config.gcs_system_id or 0),
            ("CAN_NODE_ID", node_id), ("RC_FWD_CH", rc.forward_channel), ("RC_TURN_CH", rc.turn_channel),
            ("RC_TRIM", rc.trim), ("RC_SPAN", rc.span), ("TELEM_POS_HZ", rates.position),
            ("TELEM_ATT_HZ", rates.attitude), ("TELEM_SYS_HZ", rates.sys_status),
            ("TELEM_LINK_HZ", rates.link_health))


def stopping_distance(profile: DriveProfile, timeout: float, period: float = 0.01) -> float:
    """m a chair at the profile's top speed covers after its GCS falls silent: at full speed
    for the ``timeout`` plus two periods (the gateway's and the controller's), then slowing
    on a neutral stick within the profile's own limiter (deceleration and jerk). The
    controller's failsafe brakes harder than that, so this bounds the stop from above."""
    limiter = MotionLimiter(profile)
    v = profile.max_forward_speed
    steps = int(60.0 / period)  # a minute of steps bounds every loop below
    for _ in range(steps):
        if limiter.step(v, 0.0, period)[0] >= v:
            break
    distance = v * (timeout + 2 * period)
    for _ in range(steps):
        speed = limiter.step(0.0, 0.0, period)[0]
        if speed < 1e-6:  # the limiter may settle a hair above zero (1e-20 m/s): stood
            break
        distance += speed * period
    return distance


class MavlinkGateway(Node):
    node_type = NodeType.JOYSTICK
    subscribes = ("POSE", "POSE_HEADING", "STATUS")
    sends_commands = ("JOYSTICK", "ESTOP")
    Config = MavlinkGatewayConfig
    #: s between saves of the signing timestamp
    SAVE_PERIOD: ClassVar[float] = signing.SAVE_PERIOD

    def __init__(self, name: str, node_id: int, context: RunContext,
                 config: MavlinkGatewayConfig | None = None, link: links.MavlinkLink | None = None) -> None:
        super().__init__(name, node_id, context)
        self.config = c = config or MavlinkGatewayConfig()
        self.key = signing.load_key(c.signing.key_file, c.signing.key_env)
        self.mav = endpoint(VEHICLE_SYSTEM, VEHICLE_COMPONENT, self._transmit)
        self.inbox = MavlinkInbox(self.mav, c.gcs_system_id)
        self._timestamps: signing.TimestampStore | None = None
        if link is None and c.udp is not None:
            link = links.UdpLink(c.udp)
        elif link is None and c.gcs is not None:
            rng = seeds.generator(context.seed, node_id, GCS_STREAM)
            link = links.ScriptedGcs(c.gcs, rng, self.key, self.clock)
        self.link = link
        if link is not None and not isinstance(link, links.ScriptedGcs):  # a real GCS's link
            self._timestamps = signing.TimestampStore(
                c.signing.timestamp_file or signing.default_timestamp_file(name))
        if self.key is not None:
            start = (self._timestamps.start(link.signing_time()) if self._timestamps is not None
                     else signing.wall_timestamp(link.signing_time()) if link is not None else 0)
            sign(self.mav, self.key, timestamp=start)
        self.rc = RcOverride(c.rc_channels)
        self.period = dbc.default_catalog().by_name["JOYSTICK"].cycle_time
        self.armed = False
        self.gcs_stick = Stick()  # the latest stick of a good control message
        self.last_control: float | None = None  # arrival of the latest good control message
        self.fresh = False  # the control stream is live (a good message within the timeout)
        self.released = False  # the GCS's stick has passed neutral since arming / the stream's return
        self.estop_latched = False
        self.stale_events = 0
        self.held_back = 0  # periods sent neutral while armed, waiting for the GCS's neutral
        self.estops = 0
        self.acks: dict[str, int] = {}
        self.parameters = gcs_parameters(c, node_id)
        self.params = {"listed": 0, "read": 0, "set_refused": 0, "unknown": 0}
        self._now = self.clock()
        self._status: Status | None = None
        self._poses = PosePairing()
        self._pose = None  # (time, x, y, θ) of the latest paired pose
        self._velocity = (0.0, 0.0, 0.0)  # world ẋ, ẏ, θ̇ from the last two poses
        self.heartbeat.health = Health.WARNING
        self._started = self.clock()
        self.every(self.period, self._tick, "stick")
        self.every(1.0, self._mav_heartbeat, "mavlink heartbeat")
        rates = c.telemetry
        for rate, action, task in ((rates.position, self._position, "local position"),
                                   (rates.attitude, self._attitude, "attitude"),
                                   (rates.sys_status, self._sys_status, "sys status"),
                                   (rates.link_health, self._link_health, "link health")):
            if rate > 0:
                self.every(1.0 / rate, action, task)
        if self._timestamps is not None and self.key is not None:
            self.every(self.SAVE_PERIOD, self._save_timestamp, "signing timestamp")
        if link is None:
            self.note("no GCS link configured (udp or gcs): the stick stays neutral")

    # -- the MAVLink side ----------------------------------------------------------------------

    def _transmit(self, data: bytes) -> None:
        if self.link is not None:
            self.link.send(data, self._now)

    def _tick(self) -> None:
        self._now = now = self.clock()
        if self.link is not None:
            if self.key is not None and self._timestamps is not None:
                self.mav.signing.timestamp = max(self.mav.signing.timestamp,
                                                 signing.wall_timestamp(self.link.signing_time()))
            for arrival, datagram in self.link.receive(now):
                for message in self.inbox.parse(datagram):
                    self._act_on(message, arrival)
        self.send(self._joystick(now))

    def _act_on(self, message, arrival: float) -> None:
        kind = message.get_type()
        if kind == "MANUAL_CONTROL":
            if message.target != VEHICLE_SYSTEM:
                self.inbox.drop(Drop.NOT_FOR_US)
                return
            self._control(from_manual_control, message, arrival)
        elif kind == "RC_CHANNELS_OVERRIDE":
            if not self._for_us(message):
                return
            self._control(self.rc.take, message, arrival)
        elif kind == "COMMAND_LONG":
            if self._for_us(message):
                self._command(message)
        elif kind in ("PARAM_REQUEST_LIST", "PARAM_REQUEST_READ", "PARAM_SET"):
            if self._for_us(message):
                self._parameter(kind, message)

    def _for_us(self, message) -> bool:
        if message.target_system == VEHICLE_SYSTEM and message.target_component in (0, VEHICLE_COMPONENT):
            return True
        self.inbox.drop(Drop.NOT_FOR_US)
        return False

    def _control(self, read, message, arrival: float) -> None:
        try:
            stick = read(message)
        except OutOfRange as error:
            self.inbox.drop(Drop.OUT_OF_RANGE)
            self._log_once("out of range", f"refusing a control message: {error}")
            return
        self.gcs_stick = stick
        if self.last_control is None or arrival >= self.last_control:
            self.last_control = arrival

    def _command(self, message) -> None:
        d = dialect
        command = message.command
        if command == d.MAV_CMD_COMPONENT_ARM_DISARM:
            if message.param1 >= 0.5:
                result = self._arm()
            else:
                if self.armed:
                    self.note("disarmed by the GCS")
                self.armed = False
                result = d.MAV_RESULT_ACCEPTED
        elif command == d.MAV_CMD_DO_FLIGHTTERMINATION and message.param1 >= 0.5:
            self.estops += 1
            self.send(EmergencyStop(StopReason.OPERATOR))
            self.note("emergency stop from the GCS: ESTOP sent, disarmed")
            self.armed = False
            self.estop_latched = True
            result = d.MAV_RESULT_ACCEPTED
        else:
            result = d.MAV_RESULT_UNSUPPORTED
        name = d.enums["MAV_RESULT"][result].name
        self.acks[name] = self.acks.get(name, 0) + 1
        self.mav.command_ack_send(command, result, 0, 0, message.get_srcSystem(), message.get_srcComponent())

    def _parameter(self, kind: str, message) -> None:
        """MAVLink's parameter protocol, read-only: PARAM_REQUEST_LIST is answered with every
        parameter as PARAM_VALUE (its index and the count), PARAM_REQUEST_READ with the one
        named (by index, or by id when the index is -1), and PARAM_SET with the value as it
        stays, as the protocol has a component refuse a write. A parameter that does not exist
        is not answered (the protocol's way), only counted. The gateway's settings come from
        the scenario; a GCS cannot change its timeout or its maps under a moving chair."""
        names = [name for name, _ in self.parameters]
        if kind == "PARAM_REQUEST_LIST":
            self.params["listed"] += 1
            indices: Sequence[int] = range(len(names))
        else:
            index = message.param_index if kind == "PARAM_REQUEST_READ" else -1
            if index < 0:
                index = names.index(message.param_id) if message.param_id in names else len(names)
            if index >= len(names):
                self.params["unknown"] += 1
                return
            indices = (index,)
            if kind == "PARAM_SET":
                self.params["set_refused"] += 1
                self._log_once("param set", f"PARAM_SET {message.param_id} refused: the gateway's "
                                            "parameters are read-only (set them in the scenario)")
            else:
                self.params["read"] += 1
        for index in indices:
            name, value = self.parameters[index]
            self.mav.param_value_send(name.encode("ascii"), value, dialect.MAV_PARAM_TYPE_REAL32,
                                      len(names), index)

    def _arm(self) -> int:
        stick = self.gcs_stick
        if self.last_control is not None and self.fresh and not stick_is_neutral(stick.forward, stick.turn):
            self.note("arming refused: the GCS's stick is pushed (release it first)")
            return dialect.MAV_RESULT_TEMPORARILY_REJECTED
        if not self.armed:
            self.note("armed by the GCS")
        self.armed = True
        self.estop_latched = False
        self.released = False
        return dialect.MAV_RESULT_ACCEPTED

    def _joystick(self, now: float) -> Joystick:
        """The stick this period: the GCS's while armed, fresh and released; else neutral."""
        fresh = self.last_control is not None and now - self.last_control < self.config.timeout - 1e-9
        if self.fresh and not fresh:
            self.stale_events += 1
            self.released = False
            self.rc.release()
            self.note(f"GCS control stream stale (nothing for {self.config.timeout:g} s): "
                      "sending neutral")
        elif fresh and not self.fresh and self.last_control is not None and self.stale_events:
            self.note("GCS control stream back: neutral until its stick passes neutral")
        self.fresh = fresh
        stick = Stick()
        if self.armed and fresh:
            if not self.released and stick_is_neutral(self.gcs_stick.forward, self.gcs_stick.turn):
                self.released = True
            if self.released:
                stick = self.gcs_stick
            else:
                self.held_back += 1
        self.heartbeat.health = self._health(fresh)
        return Joystick(stick.forward, stick.turn)

    def _health(self, fresh: bool) -> Health:
        if self.armed and not fresh:
            return Health.ERROR  # armed and no hand on the remote stick: the controller brakes
        if self.armed and self.released:
            return Health.OK
        return Health.WARNING

    # -- the CAN side --------------------------------------------------------------------------

    def on_message(self, received) -> None:
        message, sender = received.message, received.node_id
        if isinstance(message, (Pose, PoseHeading)):
            if self.config.pose_node_id is None:
                self.config = self.config.model_copy(update={"pose_node_id": sender})
                self.note(f"showing the pose of node {sender} (the first heard)")
            if sender == self.config.pose_node_id and (pose := self._poses.add(received)) is not None:
                now = self.clock()
                if self._pose is not None and now > self._pose[0]:
                    dt = now - self._pose[0]
                    dtheta = math.remainder(pose.theta - self._pose[3], math.tau)
                    self._velocity = ((pose.x - self._pose[1]) / dt, (pose.y - self._pose[2]) / dt, dtheta / dt)
                self._pose = (now, pose.x, pose.y, pose.theta)
        elif isinstance(message, Status):
            if self.config.status_node_id is None:
                self.config = self.config.model_copy(update={"status_node_id": sender})
            if sender == self.config.status_node_id:
                self._status = message

    # -- telemetry -----------------------------------------------------------------------------

    def _boot_ms(self) -> int:
        return int(round((self.clock() - self._started) * 1000)) & 0xFFFFFFFF

    def _mav_heartbeat(self) -> None:
        self._now = self.clock()
        d = dialect
        base = d.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | d.MAV_MODE_FLAG_MANUAL_INPUT_ENABLED
        if self.armed:
            base |= d.MAV_MODE_FLAG_SAFETY_ARMED
        status = self._status
        mode = int(status.mode) if status is not None else int(DriveMode.HUMAN)
        if self.estop_latched or (status is not None and status.failsafe is Failsafe.ESTOP):
            state = d.MAV_STATE_EMERGENCY
        elif (status is not None and status.failsafe is not Failsafe.NONE) or (self.armed and not self.fresh):
            state = d.MAV_STATE_CRITICAL
        elif self.armed:
            state = d.MAV_STATE_ACTIVE
        else:
            state = d.MAV_STATE_STANDBY
        self.mav.heartbeat_send(d.MAV_TYPE_GROUND_ROVER, d.MAV_AUTOPILOT_GENERIC, base, mode, state)

    def _position(self) -> None:
        if self._pose is None:
            return
        self._now = self.clock()
        _, x, y, _ = self._pose
        vx, vy, _ = self._velocity
        self.mav.local_position_ned_send(self._boot_ms(), y, x, 0.0, vy, vx, 0.0)

    def _attitude(self) -> None:
        if self._pose is None:
            return
        self._now = self.clock()
        yaw = math.remainder(math.pi / 2 - self._pose[3], math.tau)
        self.mav.attitude_send(self._boot_ms(), 0.0, 0.0, yaw, 0.0, 0.0, -self._velocity[2])

    def _can_links(self) -> list:
        return [monitor for (_, message), monitor in sorted(self.receiver.links.items())
                if message in LINK_NAMES]

    def _sys_status(self) -> None:
        self._now = self.clock()
        monitors = self._can_links()
        received = sum(m.received for m in monitors)
        lost = sum(m.lost for m in monitors)
        drop = round(10000 * lost / (received + lost)) if received + lost else 0
        errors = min(65535, sum(self.receiver.rejections.values()))
        dropped = min(65535, sum(self.inbox.dropped.values()))
        self.mav.sys_status_send(0, 0, 0, 0, 65535, -1, -1, drop, errors, dropped, 0, 0, 0)

    def _link_health(self) -> None:
        self._now = self.clock()
        boot = self._boot_ms()
        for monitor in self._can_links():
            stem = f"{LINK_NAMES[monitor.message]}{monitor.node_id}"
            total = monitor.received + monitor.lost
            age = monitor.age
            for field, value in (("loss", monitor.lost / total if total else 0.0),
                                 ("crc", float(monitor.rejected.get(Reason.BAD_CRC, 0))),
                                 ("age", -1.0 if age is None else age)):
                self.mav.named_value_float_send(boot, f"{stem}.{field}".encode(), value)

    def _save_timestamp(self) -> None:
        if self._timestamps is not None and self.key is not None:
            self._timestamps.save(self.mav.signing.timestamp)

    # -- the runtime's -------------------------------------------------------------------------

    def close(self) -> None:
        self._save_timestamp()
        if self.link is not None:
            self.link.close()
        super().close()

    def summary(self) -> dict:
        gateway = {"armed": self.armed, "signed": self.key is not None,
                   "key_fingerprint": signing.fingerprint(self.key) if self.key else None,
                   "stale_events": self.stale_events, "held_back": self.held_back,
                   "estops": self.estops, "acks": dict(sorted(self.acks.items())),
                   "params": dict(self.params),
                   "mavlink": self.inbox.summary()}
        if isinstance(self.link, links.ScriptedGcs):
            gateway["gcs"] = self.link.summary()
        return super().summary() | {"gateway": gateway}

