"""The plant: the wheelchair in its world, in pybullet, with its motors and sensors.

The plant is what a node owns to stand in for the real chair (no CAN in here). It holds one
pybullet physics client with a floor, the static obstacles of a :class:`~wheelchair_sim.plant.world.World`
and the chair's URDF, and advances it in fixed steps (240 Hz by default, headless ``DIRECT``
unless a GUI is asked for).

- **Motors**: one :class:`~wheelchair_sim.plant.motor.MotorController` per drive wheel (speed
  set-point, the URDF's speed and torque limits, an acceleration ramp), applied through
  pybullet's velocity motor with the torque limit as its maximum force. The casters' joints
  have their default motors switched off, so they swivel and roll freely.
- **Sensors**: wheel encoders and an IMU (:mod:`wheelchair_sim.plant.sensors`), seeded; with
  ``range_sensors`` set, a sonar ring and a planar lidar cast as rays from the URDF's sensor
  links (:mod:`wheelchair_sim.plant.range_sensors`): :meth:`Plant.sonar_scan` fires one group
  of the ring, :meth:`Plant.lidar_scan` sweeps the lidar; the caller keeps their rates.
- **Moving obstacles**: the world's ``movers`` (people crossing), static bodies put where their
  path says at every physics step (:meth:`~wheelchair_sim.plant.world.Mover.position`).
- **Ground truth**: the pose and body-frame velocity of ``base_link``, for metrics only.
- **Obstacles**: the contacts between the chair and each obstacle, and the clearance (closest
  distance) to each, from pybullet's contact and closest-point queries.

Drive geometry (wheel radius, track, motor limits, mass) is what pybullet reads of the loaded
URDF (:mod:`wheelchair_sim.plant.urdf`), so a user's own URDF with the same joint names
(:mod:`wheelchair_sim.plant.chair`) works unchanged, and is simulated as it is read.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pybullet as pb
import pydantic

from .chair import CASTER_SWIVEL_JOINTS, CASTER_WHEEL_JOINTS, DRIVE_JOINTS
from ..config import ConfigError, StrictConfig
from .motor import MotorConfig, MotorController, SetPointRejected
from ..resources import urdf_path
from .range_sensors import (LIDAR_LINK, SONAR_LINK, Beam, RangeNoise, RangeScan, RangeSensorsConfig,
                            lidar_beams, sonar_beams, sonar_groups)
from .rays import CHAIR_RAY_GROUP, lidar_caster, sonar_caster
from .sensors import EncoderConfig, Imu, ImuConfig, ImuSample, encoder_ticks
from .urdf import joint_indices, link_names, load_chair, read_drive_geometry
from .world import Box, Cylinder, Mover, Wall, World

GRAVITY = 9.81
#: m; how much nearer than its bounding box an obstacle is taken to be, so that pybullet's
#: closest-point tolerance (well under a micrometre at these distances) can never leave out
#: a nearer one (:meth:`Plant.min_clearance`)
_BOX_SLACK = 1e-3
#: m; how much nearer than its last figure :meth:`Plant.min_clearance` first looks for the
#: nearest obstacle (the chair at 2 m/s between 20 Hz reads, twice over; a miss costs a
#: second search out to the clearance range, never a different figure)
_CLEARANCE_GUESS = 0.2


class PlantConfig(StrictConfig):
    """Physics and sensor settings of a plant."""

    urdf: Path | None = pydantic.Field(None, description="chair URDF; None: the shipped one")
    physics_rate_hz: pydantic.PositiveFloat = 240.0
    gui: bool = False
    seed: int = 0
    settle_time: pydantic.NonNegativeFloat = pydantic.Field(
        0.5, description="s the chair settles on its wheels before time zero")
    clearance_range: pydantic.PositiveFloat = pydantic.Field(
        5.0, description="m; obstacles further away report an infinite clearance")
    motor: MotorConfig = MotorConfig()
    encoder: EncoderConfig = EncoderConfig()
    imu: ImuConfig = ImuConfig()
    range_sensors: RangeSensorsConfig | None = pydantic.Field(
        None, description="the sonar ring and lidar simulated ({} : the default set); None: none")

    @pydantic.field_validator("range_sensors")
    @classmethod
    def _sensor_rates(cls, sensors: RangeSensorsConfig | None, info: pydantic.ValidationInfo):
        if sensors is not None and "physics_rate_hz" in info.data:
            sensors.check_rates(info.data["physics_rate_hz"])
        return sensors


@dataclass(frozen=True)
class GroundTruth:
    """The chair's true state: ``base_link`` pose in the world frame, velocity in its own.

    ``x``, ``y`` in metres, ``theta`` in radians in (−π, π]; ``v`` forward and ``v_lateral``
    leftward speed in m/s, ``omega`` yaw rate in rad/s; ``time`` in seconds of simulated time;
    ``roll`` and ``pitch`` in radians (pitch negative when the front lifts).
    """

    time: float
    x: float
    y: float
    theta: float
    v: float
    v_lateral: float
    omega: float
    roll: float = 0.0
    pitch: float = 0.0


@dataclass(frozen=True)
class Contact:
    """A point where the chair touches an obstacle; ``normal_force`` in newtons."""

    obstacle: str
    link: str
    position: tuple[float, float, float]
    normal_force: float


class PlantError(RuntimeError):
    """The plant could not be built: pybullet could not start a physics client (a URDF it
    cannot load, or one without what the plant needs, is a ``ConfigError`` naming the file)."""


class Plant:
    """The wheelchair in a world. Build it, command wheel speeds, :meth:`step`, read sensors."""

    def __init__(self, world: World | None = None, config: PlantConfig | None = None,
                 rng: np.random.Generator | None = None, imu_rate_hz: float | None = None,
                 range_rng: np.random.Generator | None = None) -> None:
        """``rng`` draws the IMU's noise, ``range_rng`` the range sensors'; None: generators
        seeded with ``config.seed`` (a node passes its run's streams, see
        :mod:`wheelchair_sim.seeds`). ``imu_rate_hz`` is how often :meth:`imu_sample` is
        called, which sets the noise of one sample (Hz); None: the rate the bus carries the IMU
        frame at, the DBC's cycle time, as the plant node samples it."""
        self.world = world or World()
        self.config = config or PlantConfig()
        self.dt = 1.0 / self.config.physics_rate_hz
        self.urdf = Path(self.config.urdf) if self.config.urdf else urdf_path()
        self.geometry = read_drive_geometry(self.urdf, self.config.encoder.ticks_per_rev)
        rng = rng if rng is not None else np.random.default_rng(self.config.seed)
        self._range_rng = range_rng if range_rng is not None else \
            np.random.default_rng([self.config.seed, 1])
        self._client = pb.connect(pb.GUI if self.config.gui else pb.DIRECT)
        if self._client < 0:
            raise PlantError("pybullet could not start a physics client")
        try:
            self._build()
        except BaseException:
            self.close()
            raise
        self.steps = 0
        self._settle()
        if imu_rate_hz is None:
            from ..protocol import dbc  # the bus contract states the rate; no CAN is done here
            imu_rate_hz = 1.0 / dbc.default_catalog().by_name["IMU"].cycle_time
        self.imu = Imu(self.config.imu, rng, imu_rate_hz)

    # -- building ---------------------------------------------------------------------------

    def _build(self) -> None:
        c = self._client
        pb.resetSimulation(physicsClientId=c)
        pb.setGravity(0, 0, -GRAVITY, physicsClientId=c)
        pb.setTimeStep(self.dt, physicsClientId=c)
        floor_shape = pb.createCollisionShape(pb.GEOM_PLANE, physicsClientId=c)
        floor_visual = pb.createVisualShape(pb.GEOM_BOX, halfExtents=[50, 50, 0.001],
                                            rgbaColor=[0.82, 0.8, 0.75, 1], physicsClientId=c)
        self.floor = pb.createMultiBody(0, floor_shape, floor_visual, physicsClientId=c)
        pb.changeDynamics(self.floor, -1, lateralFriction=self.world.floor.friction,
                          physicsClientId=c)
        self.obstacles: dict[int, str] = {}
        for obstacle in self.world.obstacles:
            self.obstacles[self._add_obstacle(obstacle)] = obstacle.name
        self._movers: list[tuple[int, Mover]] = []
        for mover in self.world.movers:
            body = self._add_obstacle(Cylinder(type="cylinder", name=mover.name, x=mover.path[0][0],
                                               y=mover.path[0][1], radius=mover.radius,
                                               height=mover.height))
            self.obstacles[body] = mover.name
            self._movers.append((body, mover))

        start = self.world.start
        position = [start.x, start.y, self.geometry.wheel_radius + 0.002]
        orientation = pb.getQuaternionFromEuler([0, 0, start.theta])
        self.chair = load_chair(self.urdf, c, position, orientation)
        self._joints = joint_indices(self.chair, c)
        self._link_names = link_names(self.chair, c)
        self._drive = [self._joints[name] for name in DRIVE_JOINTS]
        # the links that can touch anything, whose boxes bound the chair (min_clearance)
        self._solid_links = [link for link in self._link_names
                             if pb.getCollisionShapeData(self.chair, link, physicsClientId=c)]
        moving = {body for body, _ in self._movers}
        self._still_boxes = {body: pb.getAABB(body, physicsClientId=c)
                             for body in self.obstacles if body not in moving}
        passive = [self._joints[name] for name in (*CASTER_SWIVEL_JOINTS, *CASTER_WHEEL_JOINTS)]
        pb.setJointMotorControlArray(self.chair, passive, pb.VELOCITY_CONTROL,
                                     targetVelocities=[0.0] * len(passive),
                                     forces=[0.0] * len(passive), physicsClientId=c)
        g = self.geometry
        ramp = self.config.motor.acceleration_ramp
        self.motors = tuple(MotorController(side, g.wheel_speed_limit, g.wheel_torque_limit, ramp)
                            for side in ("left", "right"))
        self._applied = (math.nan, math.nan)
        self._last_clearance = math.inf  # where min_clearance looks first
        inside = {name: gap for name, gap in self.clearances().items() if gap < 0.0}
        if inside:
            name, gap = min(inside.items(), key=lambda item: item[1])
            raise ConfigError(f"world start ({start.x:g}, {start.y:g}, {start.theta:g}) puts the chair "
                              f"inside obstacle {name!r} (by {-gap:.2f} m)")
        self._build_range_sensors()

    def _build_range_sensors(self) -> None:
        """The ray casters of the configured range sensors, at the URDF's sensor links."""
        self.sonar_mounts: list[tuple[float, float, float, float]] = []
        self.lidar_mount: tuple[float, float, float, float] | None = None
        self.sonar_groups: tuple[tuple[int, ...], ...] = ()
        self._sonar_casters, self._lidar_caster = [], None
        sensors = self.config.range_sensors
        if sensors is None:
            return
        c = self._client
        by_name = {name: link for link, name in self._link_names.items()}
        base = pb.invertTransform(*pb.getBasePositionAndOrientation(self.chair, physicsClientId=c))

        def mount(link: int) -> tuple[float, float, float, float]:
            state = pb.getLinkState(self.chair, link, computeForwardKinematics=True, physicsClientId=c)
            position, orientation = pb.multiplyTransforms(*base, state[4], state[5])
            return (*position, pb.getEulerFromQuaternion(orientation)[2])

        if sensors.sonar is not None:
            k = 0
            while SONAR_LINK.format(index=k) in by_name:
                self.sonar_mounts.append(mount(by_name[SONAR_LINK.format(index=k)]))
                k += 1
            if not self.sonar_mounts:
                raise ConfigError(f"range_sensors.sonar: {self.urdf} has no sonar links ('sonar_0', …; "
                                  "`wheelchair-sim urdf` makes them from ChairSpec.sensors)")
            groups = sonar_groups(len(self.sonar_mounts), sensors.sonar.groups)
            if max(len(group) for group in groups) > 3:
                raise ConfigError(f"range_sensors.sonar.groups: {len(self.sonar_mounts)} sonars in "
                                  f"{sensors.sonar.groups} groups puts more than 3 in a group (a "
                                  "RANGE frame carries 3)")
            self.sonar_groups = groups
            self._sonar_casters = [sonar_caster(self.sonar_mounts, group, sensors.sonar, c)
                                   for group in groups]
            sonar = sensors.sonar
            self._sonar_noise = RangeNoise(len(self.sonar_mounts), sonar.min_range, sonar.max_range,
                                           sonar.range_sigma, sonar.dropout, self._range_rng)
        if sensors.lidar is not None:
            if LIDAR_LINK not in by_name:
                raise ConfigError(f"range_sensors.lidar: {self.urdf} has no 'lidar' link "
                                  "(`wheelchair-sim urdf` makes it from ChairSpec.sensors)")
            self.lidar_mount = mount(by_name[LIDAR_LINK])
            lidar = sensors.lidar
            self._lidar_caster = lidar_caster(self.lidar_mount, lidar, c)
            # a stream of its own, so the sonars' noise does not depend on whether (or how
            # often) anything sweeps the lidar
            self._lidar_noise = RangeNoise(lidar.beam_count, lidar.min_range, lidar.max_range,
                                           lidar.range_sigma, lidar.dropout, self._range_rng.spawn(1)[0])
        # the chair's own links never echo: a collision group of their own, left out of the rays
        for link in self._link_names:
            pb.setCollisionFilterGroupMask(self.chair, link, CHAIR_RAY_GROUP, -1, physicsClientId=c)

    def _add_obstacle(self, obstacle: Box | Cylinder | Wall) -> int:
        c = self._client
        if isinstance(obstacle, Wall):
            obstacle = obstacle.as_box()
        if isinstance(obstacle, Box):
            half = [s / 2 for s in obstacle.size]
            shape = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half, physicsClientId=c)
            visual = pb.createVisualShape(pb.GEOM_BOX, halfExtents=half,
                                          rgbaColor=[0.75, 0.45, 0.2, 1], physicsClientId=c)
            height, yaw = obstacle.size[2], obstacle.yaw
        else:
            shape = pb.createCollisionShape(pb.GEOM_CYLINDER, radius=obstacle.radius,
                                            height=obstacle.height, physicsClientId=c)
            visual = pb.createVisualShape(pb.GEOM_CYLINDER, radius=obstacle.radius,
                                          length=obstacle.height,
                                          rgbaColor=[0.6, 0.2, 0.2, 1], physicsClientId=c)
            height, yaw = obstacle.height, 0.0
        return pb.createMultiBody(0, shape, visual, [obstacle.x, obstacle.y, height / 2],
                                  pb.getQuaternionFromEuler([0, 0, yaw]), physicsClientId=c)

    def _settle(self) -> None:
        """Let the chair come to rest on its wheels, then start the clock and the encoders."""
        for _ in range(round(self.config.settle_time / self.dt)):
            self._apply_motors()
            pb.stepSimulation(physicsClientId=self._client)
        self._encoder_zero = self._wheel_angles()
        self._base = self._read_base()

    # -- commanding and stepping -----------------------------------------------------------

    def set_wheel_speeds(self, left: float, right: float) -> tuple[float, float]:
        """New wheel-speed set-points (rad/s, forward positive); returns those in force.

        A set-point that is not finite raises :class:`~wheelchair_sim.plant.motor.SetPointRejected`
        and neither wheel's set-point changes; one beyond the speed limit is clamped.
        """
        for value, motor in zip((left, right), self.motors):
            try:
                if not math.isfinite(float(value)):
                    raise ValueError
            except (TypeError, ValueError):
                motor.rejected += 1
                raise SetPointRejected(
                    f"wheel speed set-point {value!r} for the {motor.name} wheel is not a finite "
                    "number; both set-points left unchanged") from None
        return tuple(motor.command(value) for value, motor in zip((left, right), self.motors))

    def stop(self) -> None:
        """Both set-points to zero: the motors ramp down and hold the chair."""
        for motor in self.motors:
            motor.stop()

    def set_tyre_grip(self, left: float | None = None, right: float | None = None) -> None:
        """Change the friction coefficient of a drive tyre, e.g. to make a wheel slip on demand
        (a wet floor under one wheel: 0.05). ``None`` leaves that tyre as it is; the floor's
        own friction multiplies in, as Bullet combines the two."""
        for value, joint in zip((left, right), self._drive):
            if value is None:
                continue
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
                raise ValueError(f"tyre grip must be a finite number ≥ 0, not {value!r}")
            pb.changeDynamics(self.chair, joint, lateralFriction=float(value),
                              physicsClientId=self._client)

    @property
    def time(self) -> float:
        """Simulated seconds since the plant was built (after settling)."""
        return self.steps * self.dt

    def step(self, count: int = 1) -> None:
        """Advance the physics by ``count`` fixed steps.

        After each step the base's state is read once (:meth:`_read_base`): the IMU
        integrates it, and :attr:`truth` and the range sensors read it until the next step."""
        # pybullet's calls take the client positionally (a keyword costs 0.1 µs a call more)
        c, chair, dt, imu, movers = self._client, self.chair, self.dt, self.imu, self._movers
        step_simulation, base_pose = pb.stepSimulation, pb.getBasePositionAndOrientation
        base_velocity, rotation = pb.getBaseVelocity, pb.getMatrixFromQuaternion
        left, right = self.motors
        for _ in range(count):
            # the held speeds move only in _apply_motors, which applies every change: with
            # both at their set-points, there is nothing to move or apply
            if left.target != left.set_point or right.target != right.set_point:
                self._apply_motors()
            step_simulation(c)
            self.steps += 1
            if movers:
                self._move_movers()
            position, orientation = base_pose(chair, c)
            velocity, rate = base_velocity(chair, c)
            r = rotation(orientation)  # row-major world-from-body rotation
            previous = self._base[2]
            self._base = (position, orientation, velocity, rate, r)
            ax = (velocity[0] - previous[0]) / dt
            ay = (velocity[1] - previous[1]) / dt
            az = (velocity[2] - previous[2]) / dt + GRAVITY
            imu.accumulate(
                r[2] * rate[0] + r[5] * rate[1] + r[8] * rate[2],
                r[0] * ax + r[3] * ay + r[6] * az,
                r[1] * ax + r[4] * ay + r[7] * az,
            )

    def _read_base(self) -> tuple:
        """The base's state now: position and orientation (quaternion) in the world frame,
        linear and angular velocity in the world frame, and the rotation matrix (row-major,
        world from body)."""
        c = self._client
        position, orientation = pb.getBasePositionAndOrientation(self.chair, physicsClientId=c)
        velocity, rate = pb.getBaseVelocity(self.chair, physicsClientId=c)
        return position, orientation, velocity, rate, pb.getMatrixFromQuaternion(orientation)

    def _move_movers(self) -> None:
        time = self.time
        for body, mover in self._movers:
            x, y = mover.position(time)
            pb.resetBasePositionAndOrientation(body, [x, y, mover.height / 2], [0, 0, 0, 1],
                                               physicsClientId=self._client)

    def _apply_motors(self) -> None:
        left, right = self.motors
        targets = (left.advance(self.dt), right.advance(self.dt))
        if targets != self._applied:
            self._applied = targets
            torque = [motor.torque_limit for motor in self.motors]
            pb.setJointMotorControlArray(self.chair, self._drive, pb.VELOCITY_CONTROL,
                                         targetVelocities=list(targets), forces=torque,
                                         physicsClientId=self._client)

    # -- sensors and truth -------------------------------------------------------------------

    def _wheel_angles(self) -> tuple[float, float]:
        states = pb.getJointStates(self.chair, self._drive, physicsClientId=self._client)
        return states[0][0], states[1][0]

    def wheel_angles(self) -> tuple[float, float]:
        """True wheel angles since power-on (rad, forward positive)."""
        (left, right), (l0, r0) = self._wheel_angles(), self._encoder_zero
        return left - l0, right - r0

    def wheel_speeds(self) -> tuple[float, float]:
        """True wheel angular speeds (rad/s, forward positive)."""
        states = pb.getJointStates(self.chair, self._drive, physicsClientId=self._client)
        return states[0][1], states[1][1]

    def encoder_ticks(self, at: float | None = None) -> tuple[int, int]:
        """Left and right encoder counts, quantised to whole ticks.

        ``at``: the time (s) the encoders are latched, up to one physics step after the last
        step; the wheel angles are carried forward from that step at the wheels' speeds, so a
        100 Hz encoder read on a 240 Hz physics clock is a read at its own instant, not at the
        step before it (which would make its intervals 8.3 and 12.5 ms instead of 10)."""
        ticks, now = self.config.encoder.ticks_per_rev, self.steps * self.dt
        ahead = min(at - now, self.dt) if at is not None and at > now else 0.0
        left, right = pb.getJointStates(self.chair, self._drive, self._client)
        left_zero, right_zero = self._encoder_zero  # each state: angle (rad), speed (rad/s), …
        return (encoder_ticks(left[0] - left_zero + left[1] * ahead, ticks),
                encoder_ticks(right[0] - right_zero + right[1] * ahead, ticks))

    def imu_sample(self) -> ImuSample:
        """The IMU reading: the mean over the steps since the last call, with noise and bias."""
        return self.imu.sample(self.time)

    @property
    def truth(self) -> GroundTruth:
        """Ground-truth pose and velocity of ``base_link`` after the last step (for metrics,
        never for the bus)."""
        position, _, velocity, rate, r = self._base
        return GroundTruth(
            time=self.time, x=position[0], y=position[1],
            theta=math.atan2(r[3], r[0]),
            v=r[0] * velocity[0] + r[3] * velocity[1] + r[6] * velocity[2],
            v_lateral=r[1] * velocity[0] + r[4] * velocity[1] + r[7] * velocity[2],
            omega=r[2] * rate[0] + r[5] * rate[1] + r[8] * rate[2],
            roll=math.atan2(r[7], r[8]), pitch=math.asin(max(-1.0, min(1.0, -r[6]))),
        )

    # -- range sensors -----------------------------------------------------------------------

    def sonar_scan(self, group: int) -> RangeScan:
        """Fire sonar group ``group`` (0…len(sonar_groups)−1) now: its sonars' readings."""
        if not self._sonar_casters:
            raise RuntimeError("the plant has no sonar ring (PlantConfig.range_sensors.sonar)")
        indices = self.sonar_groups[group]
        position, orientation, *_ = self._base
        true = self._sonar_casters[group].cast(position, orientation)
        readings = self._sonar_noise.apply(true, np.asarray(indices))
        return RangeScan(self.time, indices, tuple(float(r) for r in readings))

    def lidar_scan(self) -> RangeScan:
        """Sweep the lidar now: every beam's reading, right to left."""
        if self._lidar_caster is None:
            raise RuntimeError("the plant has no lidar (PlantConfig.range_sensors.lidar)")
        position, orientation, *_ = self._base
        readings = self._lidar_noise.apply(self._lidar_caster.cast(position, orientation))
        return RangeScan(self.time, tuple(range(len(readings))), tuple(float(r) for r in readings))

    def sonar_beams(self) -> list[Beam]:
        """The sonars as beams in ``base_link``, by sonar number (for a sensed map)."""
        return sonar_beams(self.sonar_mounts, self.config.range_sensors.sonar) if self.sonar_mounts else []

    def lidar_beams(self) -> list[Beam]:
        """The lidar's beams in ``base_link``, right to left (for a sensed map)."""
        if self.lidar_mount is None:
            return []
        return lidar_beams(self.lidar_mount, self.config.range_sensors.lidar)

    # -- obstacles ---------------------------------------------------------------------------

    def contacts(self) -> list[Contact]:
        """Every point where the chair touches an obstacle now."""
        found = []
        for body, name in self.obstacles.items():
            for point in pb.getContactPoints(self.chair, body, physicsClientId=self._client):
                found.append(Contact(obstacle=name, link=self._link_names[point[3]],
                                     position=tuple(point[5]), normal_force=point[9]))
        return found

    def clearances(self) -> dict[str, float]:
        """Closest distance from the chair to each obstacle, metres (negative: penetrating;
        ``inf``: further than ``clearance_range``)."""
        result = {}
        for body, name in self.obstacles.items():
            points = pb.getClosestPoints(self.chair, body, self.config.clearance_range,
                                         physicsClientId=self._client)
            result[name] = min((point[8] for point in points), default=math.inf)
        return result

    def min_clearance(self) -> float:
        """Distance to the nearest obstacle, metres (``inf`` with none in range): the least
        of :meth:`clearances`, found by asking pybullet about the obstacles nearest first.

        Where an obstacle's bounding box and the chair's (pybullet's AABBs, which hold each
        shape and its collision margin) are apart, their gap is never more than the
        obstacle's distance; so once a box is farther off than the nearest distance found
        (or the clearance range), by more than :data:`_BOX_SLACK`, neither it nor any beyond
        it can be nearer. Obstacles whose boxes overlap the chair's are always asked (they may
        be interpenetrating it). The obstacles are first asked only for what lies within
        :data:`_CLEARANCE_GUESS` of the last figure (:meth:`_nearest_within`), and again out
        to the clearance range if nothing does. The same figure as the least of every
        obstacle's, for fewer and shorter closest-point queries."""
        c, chair, reach, get_aabb = self._client, self.chair, self.config.clearance_range, pb.getAABB
        # the chair's box, from its links' (an AABB: lower and upper corners, m)
        boxes = [get_aabb(chair, link, c) for link in self._solid_links]
        (lx, ly, lz), (hx, hy, hz) = boxes[0]
        for (ax, ay, az), (bx, by, bz) in boxes:
            lx, ly, lz = (ax if ax < lx else lx), (ay if ay < ly else ly), (az if az < lz else lz)
            hx, hy, hz = (bx if bx > hx else hx), (by if by > hy else hy), (bz if bz > hz else hz)
        gaps = []  # (squared gap between the obstacle's box and the chair's, m²; body)
        for body, ((ax, ay, az), (bx, by, bz)) in (*self._still_boxes.items(), *(
                (body, get_aabb(body, -1, c)) for body, _ in self._movers)):
            # along each axis, the boxes are apart on one side at most (else they overlap: 0)
            dx = ax - hx if ax > hx else (lx - bx if lx > bx else 0.0)
            dy = ay - hy if ay > hy else (ly - by if ly > by else 0.0)
            dz = az - hz if az > hz else (lz - bz if lz > bz else 0.0)
            gaps.append((dx * dx + dy * dy + dz * dz, body))
        gaps.sort()
        guess = max(self._last_clearance, 0.0) + _CLEARANCE_GUESS
        nearest = self._nearest_within(gaps, guess) if guess < reach else math.inf
        if nearest == math.inf:
            nearest = self._nearest_within(gaps, reach)
        self._last_clearance = nearest
        return nearest

    def _nearest_within(self, gaps: list[tuple[float, int]], limit: float) -> float:
        """The least distance from the chair to the obstacles of ``gaps`` (squared gap
        between their boxes and the chair's, m², and body, nearest first) if it is at most
        ``limit`` (m), else ``inf``.

        Each query asks only as far as it needs (``limit``, then the nearest distance found):
        pybullet reports each pair of shapes at the same distance whatever the query's, and a
        shorter one leaves out the pairs further off, whose points are most of its cost."""
        c, chair = self._client, self.chair
        closest_points = pb.getClosestPoints
        nearest = math.inf
        for squared_gap, body in gaps:
            beyond = min(nearest, limit) + _BOX_SLACK
            if squared_gap > 0.0 and (beyond <= 0.0 or squared_gap > beyond * beyond):
                break
            for point in closest_points(chair, body, min(nearest + _BOX_SLACK, limit),
                                        physicsClientId=c):
                if point[8] < nearest:
                    nearest = point[8]
        return nearest

    # -- lifetime ----------------------------------------------------------------------------

    @property
    def client(self) -> int:
        """The pybullet physics client id (for rendering and debugging)."""
        return self._client

    def close(self) -> None:
        if self._client is not None and self._client >= 0 and pb.isConnected(self._client):
            pb.disconnect(self._client)
        self._client = -1

    def __enter__(self) -> "Plant":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
