"""The wheelchair's body: dimensions, masses and motor limits, and the URDF made from them.

A rear-wheel-drive indoor power chair: a frame with its batteries, a seat, an occupant, two drive
wheels on continuous joints and two front swivel casters (a vertical swivel joint, a fork and a
wheel joint each). Every number is a field of :class:`ChairSpec`; ``urdf/wheelchair.urdf`` is
:func:`urdf_text` of the defaults (``wheelchair-sim urdf`` writes it, a test checks the committed
file matches), so dimensions and masses are stated in one place.

Frames follow REP 103/105: ``base_link`` sits on the drive-wheel axle midway between the wheels,
x forward, y left, z up; the chair's pose is the pose of ``base_link``. Lengths in metres,
masses in kilograms, torques in newton metres, speeds in radians per second.
"""
from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass

import pydantic

from ..config import StrictConfig
from .range_sensors import (LIDAR_LINK, SONAR_LINK, Beam, Mount, RangeSensorsConfig, SensorMounts,
                            lidar_beams, sonar_beams)
from .sensors import EncoderConfig

Positive = pydantic.PositiveFloat


class ChairSpec(StrictConfig):
    """Geometry and masses of the chair (defaults: a typical indoor power chair, 130 kg in all)."""

    drive_wheel_radius: Positive = 0.17
    drive_wheel_width: Positive = 0.08
    track: Positive = pydantic.Field(0.56, description="distance between drive-wheel centres")
    drive_wheel_mass: Positive = 3.0

    caster_x: Positive = pydantic.Field(0.62, description="swivel axis, ahead of the drive axle")
    caster_y: Positive = pydantic.Field(0.20, description="swivel axis, off the centre line")
    caster_trail: Positive = pydantic.Field(0.05, description="wheel axle behind the swivel axis")
    caster_wheel_radius: Positive = 0.10
    caster_wheel_width: Positive = 0.05
    caster_wheel_mass: Positive = 0.5
    caster_fork_mass: Positive = 0.5

    frame_rear: Positive = pydantic.Field(0.25, description="frame end behind the drive axle")
    frame_front: Positive = pydantic.Field(0.80, description="footrest end ahead of the axle")
    frame_width: Positive = 0.44
    frame_height: Positive = 0.12
    ground_clearance: Positive = 0.07
    frame_mass: Positive = pydantic.Field(26.0, description="frame, electronics and batteries")
    drive_unit_mass: Positive = pydantic.Field(12.0, description="both motors and gearboxes")

    seat_width: Positive = pydantic.Field(0.65, description="seat with armrests")
    seat_depth: Positive = 0.50
    seat_x: float = pydantic.Field(0.12, description="seat centre ahead of the drive axle")
    seat_height: Positive = pydantic.Field(0.50, description="seat surface above the ground")
    seat_mass: Positive = 8.0

    occupant_mass: Positive = 75.0
    occupant_x: float = pydantic.Field(0.15, description="occupant centre of mass ahead of axle")
    occupant_com_height: Positive = pydantic.Field(0.72, description="above the ground")

    wheel_torque_limit: Positive = pydantic.Field(40.0, description="per drive wheel, N·m")
    wheel_speed_limit: Positive = pydantic.Field(11.0, description="per drive wheel, rad/s")
    tyre_friction: Positive = 1.0
    caster_swivel_damping: pydantic.NonNegativeFloat = 0.02

    sensors: SensorMounts = pydantic.Field(
        SensorMounts(), description="where the sonar ring and the lidar sit (one URDF link each)")

    @pydantic.model_validator(mode="after")
    def _fits_together(self) -> "ChairSpec":
        inner = self.track / 2 - self.drive_wheel_width / 2
        if self.frame_width / 2 >= inner:
            raise ValueError(
                f"frame_width {self.frame_width} m does not fit between the drive wheels "
                f"(inner gap {2 * inner:.3f} m)"
            )
        if self.ground_clearance + self.frame_height >= self.seat_height:
            raise ValueError("seat_height must be above the frame (ground_clearance + frame_height)")
        if self.caster_x - self.caster_trail + self.caster_wheel_radius > self.frame_front:
            raise ValueError("the casters reach beyond frame_front")
        if self.caster_wheel_radius >= self.drive_wheel_radius:
            raise ValueError("caster_wheel_radius must be smaller than drive_wheel_radius")
        bodies = self.body_boxes()
        for field, mount in self.sensor_mounts().items():
            for name, (low, high) in bodies.items():
                if all(lo < v < hi for v, lo, hi in zip((mount.x, mount.y, mount.z), low, high)):
                    raise ValueError(f"{field} at ({mount.x:g}, {mount.y:g}, {mount.z:g}) m is inside "
                                     f"the chair's {name}: a range sensor must sit on its outside")
        return self

    def body_boxes(self) -> dict[str, tuple[tuple[float, float, float], tuple[float, float, float]]]:
        """The boxes (low, high corners in ``base_link``, m) of the chair's solid parts that a
        sensor may not sit inside: the frame, the seat, the occupant and the drive wheels."""
        r = self.drive_wheel_radius
        frame_low = (-self.frame_rear, -self.frame_width / 2, self.ground_clearance - r)
        frame_high = (self.frame_front, self.frame_width / 2, self.ground_clearance + self.frame_height - r)
        seat = (self.seat_depth / 2, self.seat_width / 2, 0.04)
        seat_z = self.seat_height - 0.04 - r
        body = (0.20, 0.21, self.occupant_com_height - self.seat_height)
        occupant_z = self.occupant_com_height - r
        boxes = {
            "frame": (frame_low, frame_high),
            "seat": ((self.seat_x - seat[0], -seat[1], seat_z - seat[2]),
                     (self.seat_x + seat[0], seat[1], seat_z + seat[2])),
            "occupant": ((self.occupant_x - body[0], -body[1], occupant_z - body[2]),
                         (self.occupant_x + body[0], body[1], occupant_z + body[2])),
        }
        for side, sign in (("left", 1), ("right", -1)):
            inner, outer = self.track / 2 - self.drive_wheel_width / 2, self.track / 2 + self.drive_wheel_width / 2
            y = (inner, outer) if sign > 0 else (-outer, -inner)
            boxes[f"{side} wheel"] = ((-r, y[0], -r), (r, y[1], r))
        return boxes

    def sensor_mounts(self) -> dict[str, Mount]:
        """Every range-sensor mount by its field (``sensors.sonars.3``, ``sensors.lidar``), the
        defaults resolved (see :class:`~wheelchair_sim.plant.range_sensors.SensorMounts`)."""
        if not self.sensors.enabled:
            return {}
        mounts = {f"sensors.sonars.{k}": mount for k, mount in enumerate(self.sonar_mounts())}
        lidar = self.sensors.lidar or Mount(
            x=self.frame_front - 0.06, y=0.0,
            z=self.ground_clearance + self.frame_height + 0.03 - self.drive_wheel_radius, yaw=0.0)
        mounts["sensors.lidar"] = lidar
        return mounts

    def sonar_mounts(self) -> tuple[Mount, ...]:
        """The sonar mounts, the default ring worked out when none are given."""
        if self.sensors.sonars is not None:
            return self.sensors.sonars
        centre = (self.frame_front - self.frame_rear) / 2
        a, b = (self.frame_front + self.frame_rear) / 2 + 0.01, self.frame_width / 2 + 0.01
        z = self.ground_clearance + self.frame_height / 2 - self.drive_wheel_radius
        mounts = []
        for k in range(self.sensors.ring_count):
            bearing = 2 * math.pi * k / self.sensors.ring_count
            c, s = math.cos(bearing), math.sin(bearing)
            reach = min(a / abs(c) if abs(c) > 1e-12 else math.inf, b / abs(s) if abs(s) > 1e-12 else math.inf)
            yaw = math.atan2(s, c)
            mounts.append(Mount(x=round(centre + reach * c, 6), y=round(reach * s, 6), z=round(z, 6),
                                yaw=round(yaw, 6)))
        return tuple(mounts)

    @property
    def total_mass(self) -> float:
        return (
            self.frame_mass + self.drive_unit_mass + self.seat_mass + self.occupant_mass + 2 * self.drive_wheel_mass
            + 2 * (self.caster_wheel_mass + self.caster_fork_mass)
        )

    @property
    def footprint(self) -> tuple[float, float]:
        """(length, width) of the chair seen from above, metres."""
        length = self.frame_rear + self.frame_front
        width = max(self.track + self.drive_wheel_width, self.seat_width)
        return length, width


def sensor_beams(spec: ChairSpec, sensors: RangeSensorsConfig) -> tuple[list[Beam], list[Beam]]:
    """The sonar ring's beams (by sonar number) and the lidar's (right to left) of a chair built
    to ``spec`` with ``sensors``, in ``base_link``: what ``Plant.sonar_beams()`` and
    ``Plant.lidar_beams()`` read off the URDF made from ``spec``, for a node that has the spec
    and not the plant (a sensed map's beams)."""
    mounts = spec.sensor_mounts()
    sonars = [(m.x, m.y, m.z, m.yaw) for field, m in mounts.items() if field.startswith("sensors.sonars.")]
    lidar = mounts.get("sensors.lidar")
    return (sonar_beams(sonars, sensors.sonar) if sensors.sonar is not None and sonars else [],
            lidar_beams((lidar.x, lidar.y, lidar.z, lidar.yaw), sensors.lidar)
            if sensors.lidar is not None and lidar is not None else [])


@dataclass(frozen=True)
class DriveGeometry:
    """What the drive and the planner need to know of the chair (metres, rad/s, N·m, kg,
    counts): the plant reads it off its URDF through pybullet (:mod:`wheelchair_sim.plant.urdf`) with its
    encoders' resolution, every other node gets the scenario's from the run (``RunContext.chair``).
    """

    wheel_radius: float
    track: float
    wheel_speed_limit: float
    wheel_torque_limit: float
    mass: float
    ticks_per_rev: int  # encoder counts per drive-wheel revolution
    # The footprint seen from above, about base_link (the axle's midpoint) in its own frame:
    footprint_front: float  # how far the chair reaches ahead of the axle
    footprint_rear: float  # how far it reaches behind the axle
    footprint_half_width: float  # how far it reaches to either side of the centre line

    @property
    def circumscribed_radius(self) -> float:
        """The smallest circle about ``base_link`` holding the footprint, m: what the chair
        sweeps turning on the spot."""
        return math.hypot(max(self.footprint_front, self.footprint_rear), self.footprint_half_width)

    def footprint_discs(self, count: int = 3) -> tuple[tuple[float, ...], float]:
        """The footprint rectangle covered by ``count`` equal discs along the centre line:
        their centres (m ahead of the axle) and their common radius (m).

        Each disc circumscribes one of ``count`` equal slices of the rectangle, so a pose whose
        disc centres all lie farther than the radius from every obstacle is collision-free; more
        discs hug the rectangle closer (the radius tends to the half-width).
        """
        if isinstance(count, bool) or not isinstance(count, int) or count < 1:
            raise ValueError(f"count must be an integer >= 1, got {count!r}")
        length = self.footprint_front + self.footprint_rear
        half_slice = length / (2 * count)
        centres = tuple(-self.footprint_rear + half_slice * (2 * i + 1) for i in range(count))
        return centres, math.hypot(half_slice, self.footprint_half_width)

    @property
    def top_speed(self) -> float:
        """The fastest the chair can drive straight, m/s: the wheels at their speed limit."""
        return self.wheel_speed_limit * self.wheel_radius

    @property
    def top_turn_rate(self) -> float:
        """The fastest the chair can turn on the spot, rad/s: the wheels at their speed limit."""
        return 2 * self.wheel_speed_limit * self.wheel_radius / self.track

    @classmethod
    def of(cls, spec: ChairSpec, ticks_per_rev: int | None = None) -> "DriveGeometry":
        """The geometry of a chair built from ``spec`` (its URDF states the same numbers), with
        encoders of ``ticks_per_rev`` (None: the plant's default encoder's)."""
        # The links of urdf_text that reach farthest: the frame and the seat ahead and behind,
        # the drive wheels behind, the seat or the drive wheels' outer faces to the sides (the
        # casters stay inside the frame's front, ChairSpec checks it).
        return cls(wheel_radius=spec.drive_wheel_radius, track=spec.track,
                   wheel_speed_limit=spec.wheel_speed_limit,
                   wheel_torque_limit=spec.wheel_torque_limit, mass=spec.total_mass,
                   ticks_per_rev=ticks_per_rev or EncoderConfig().ticks_per_rev,
                   footprint_front=max(spec.frame_front, spec.seat_x + spec.seat_depth / 2),
                   footprint_rear=max(spec.frame_rear, spec.drive_wheel_radius,
                                      spec.seat_depth / 2 - spec.seat_x),
                   footprint_half_width=spec.footprint[1] / 2)


# Link and joint names the plant looks up; a user's own URDF must use the same ones.
BASE_LINK = "base_link"
DRIVE_JOINTS = ("left_wheel_joint", "right_wheel_joint")
CASTER_SWIVEL_JOINTS = ("left_caster_swivel_joint", "right_caster_swivel_joint")
CASTER_WHEEL_JOINTS = ("left_caster_wheel_joint", "right_caster_wheel_joint")

TREAD_CROWN_WIDTH = 0.01  # m, the part of a drive tyre that touches a flat floor
TREAD_CROWN_DEPTH = 0.01  # m, how far the crown stands out of the sidewall


def _box_inertia(mass: float, x: float, y: float, z: float) -> tuple[float, float, float]:
    return (mass * (y * y + z * z) / 12, mass * (x * x + z * z) / 12, mass * (x * x + y * y) / 12)


def _wheel_inertia(mass: float, radius: float, width: float) -> tuple[float, float, float]:
    """A solid disc spinning about its own y axis (the wheel's axle)."""
    across = mass * (3 * radius * radius + width * width) / 12
    return (across, mass * radius * radius / 2, across)


def _vec(*values: float) -> str:
    return " ".join(f"{v:.6g}" for v in values)


class _Builder:
    def __init__(self) -> None:
        self.robot = ET.Element("robot", name="wheelchair")
        ET.SubElement(self.robot, "material", name="frame_grey").append(
            ET.Element("color", rgba="0.25 0.25 0.28 1"))
        ET.SubElement(self.robot, "material", name="seat_blue").append(
            ET.Element("color", rgba="0.15 0.3 0.6 1"))
        ET.SubElement(self.robot, "material", name="tyre_black").append(
            ET.Element("color", rgba="0.05 0.05 0.05 1"))
        ET.SubElement(self.robot, "material", name="occupant_skin").append(
            ET.Element("color", rgba="0.8 0.6 0.45 1"))

    def link(self, name: str, mass: float, inertia: tuple[float, float, float],
             com: tuple[float, float, float] = (0, 0, 0),
             shape: ET.Element | None = None, shape_origin: tuple[float, ...] = (0, 0, 0),
             shape_rpy: tuple[float, ...] = (0, 0, 0), material: str = "frame_grey",
             friction: float | None = None,
             collisions: tuple[ET.Element, ...] | None = None) -> None:
        """A link; ``shape`` is seen and collides, unless ``collisions`` gives other shapes."""
        link = ET.SubElement(self.robot, "link", name=name)
        if friction is not None:  # pybullet's URDF extension for contact properties
            contact = ET.SubElement(link, "contact")
            ET.SubElement(contact, "lateral_friction", value=f"{friction:.6g}")
            ET.SubElement(contact, "rolling_friction", value="0")
            ET.SubElement(contact, "spinning_friction", value="0")
        inertial = ET.SubElement(link, "inertial")
        ET.SubElement(inertial, "origin", xyz=_vec(*com), rpy="0 0 0")
        ET.SubElement(inertial, "mass", value=f"{mass:.6g}")
        ixx, iyy, izz = inertia
        ET.SubElement(inertial, "inertia", ixx=f"{ixx:.6g}", ixy="0", ixz="0",
                      iyy=f"{iyy:.6g}", iyz="0", izz=f"{izz:.6g}")
        if shape is None:
            return
        elements = [("visual", shape)]
        elements += [("collision", part) for part in (collisions if collisions else (shape,))]
        for tag, geometry_shape in elements:
            element = ET.SubElement(link, tag)
            ET.SubElement(element, "origin", xyz=_vec(*shape_origin), rpy=_vec(*shape_rpy))
            geometry = ET.SubElement(element, "geometry")
            geometry.append(geometry_shape)
            if tag == "visual":
                ET.SubElement(element, "material", name=material)

    def joint(self, name: str, kind: str, parent: str, child: str,
              xyz: tuple[float, float, float], axis: tuple[float, float, float] | None = None,
              effort: float | None = None, velocity: float | None = None,
              damping: float | None = None, friction: float = 0.0,
              rpy: tuple[float, float, float] = (0, 0, 0)) -> None:
        joint = ET.SubElement(self.robot, "joint", name=name, type=kind)
        ET.SubElement(joint, "parent", link=parent)
        ET.SubElement(joint, "child", link=child)
        ET.SubElement(joint, "origin", xyz=_vec(*xyz), rpy=_vec(*rpy))
        if axis is not None:
            ET.SubElement(joint, "axis", xyz=_vec(*axis))
        if effort is not None:
            ET.SubElement(joint, "limit", effort=f"{effort:.6g}", velocity=f"{velocity:.6g}")
        if damping is not None:
            ET.SubElement(joint, "dynamics", damping=f"{damping:.6g}", friction=f"{friction:.6g}")


def _box(x: float, y: float, z: float) -> ET.Element:
    return ET.Element("box", size=_vec(x, y, z))


def _cylinder(radius: float, length: float) -> ET.Element:
    return ET.Element("cylinder", radius=f"{radius:.6g}", length=f"{length:.6g}")


def urdf_text(spec: ChairSpec | None = None) -> str:
    """The URDF of a chair built to ``spec`` (defaults when None), as XML text."""
    s = spec or ChairSpec()
    b = _Builder()
    r = s.drive_wheel_radius
    axle_height = r  # base_link sits on the axle, the axle sits r above flat ground
    upright = (math.pi / 2, 0, 0)  # URDF cylinders run along z; a wheel's axle is y

    # base_link is the drive unit (motors and gearboxes on the axle) with its centre of mass on
    # its origin, so pybullet's base pose (the base's centre of mass) is the chair's pose.
    motor_size = (0.16, s.track - s.drive_wheel_width - 0.02, 0.12)
    b.link(BASE_LINK, s.drive_unit_mass, _box_inertia(s.drive_unit_mass, *motor_size))

    # Frame: a box from the rear bumper to the footrest, ground_clearance above the floor.
    length = s.frame_rear + s.frame_front
    frame_centre = ((s.frame_front - s.frame_rear) / 2, 0,
                    s.ground_clearance + s.frame_height / 2 - axle_height)
    b.link("frame", s.frame_mass, _box_inertia(s.frame_mass, length, s.frame_width, s.frame_height),
           shape=_box(length, s.frame_width, s.frame_height))
    b.joint("frame_joint", "fixed", BASE_LINK, "frame", frame_centre)

    seat_thickness = 0.08
    seat_centre = (s.seat_x, 0, s.seat_height - seat_thickness / 2 - axle_height)
    b.link("seat", s.seat_mass, _box_inertia(s.seat_mass, s.seat_depth, s.seat_width, seat_thickness),
           com=(0, 0, 0), shape=_box(s.seat_depth, s.seat_width, seat_thickness),
           material="seat_blue")
    b.joint("seat_joint", "fixed", BASE_LINK, "seat", seat_centre)

    # Occupant: a seated adult as one box from the seat up to the shoulders, mass at its centre.
    body = (0.40, 0.42, 2 * (s.occupant_com_height - s.seat_height))
    occupant_centre = (s.occupant_x, 0, s.occupant_com_height - axle_height)
    b.link("occupant", s.occupant_mass, _box_inertia(s.occupant_mass, *body),
           shape=_box(*body), material="occupant_skin")
    b.joint("occupant_joint", "fixed", BASE_LINK, "occupant", occupant_centre)

    for side, sign, joint in (("left", 1, DRIVE_JOINTS[0]), ("right", -1, DRIVE_JOINTS[1])):
        wheel = f"{side}_wheel"
        b.link(wheel, s.drive_wheel_mass, _wheel_inertia(s.drive_wheel_mass, r, s.drive_wheel_width),
               shape=_cylinder(r, s.drive_wheel_width), shape_rpy=upright, material="tyre_black",
               friction=s.tyre_friction,
               # The tread's crown meets the floor on the wheel's mid-plane, as a round-profile
               # tyre does; a flat cylinder would stand on one edge, shifting the track by half
               # a tyre width. The full-width sidewall, a little smaller, meets obstacles.
               collisions=(_cylinder(r, TREAD_CROWN_WIDTH),
                           _cylinder(r - TREAD_CROWN_DEPTH, s.drive_wheel_width)))
        b.joint(joint, "continuous", BASE_LINK, wheel, (0, sign * s.track / 2, 0), axis=(0, 1, 0),
                effort=s.wheel_torque_limit, velocity=s.wheel_speed_limit, damping=0.0)

    caster_r = s.caster_wheel_radius
    swivel_height = 0.5 * (axle_height - caster_r)  # bearing above the drive axle, relative to it
    for index, (side, sign) in enumerate((("left", 1), ("right", -1))):
        fork, wheel = f"{side}_caster_fork", f"{side}_caster_wheel"
        b.link(fork, s.caster_fork_mass, _box_inertia(s.caster_fork_mass, 0.06, 0.06, 0.1),
               com=(-s.caster_trail / 2, 0, -swivel_height / 2))
        b.joint(CASTER_SWIVEL_JOINTS[index], "continuous", BASE_LINK, fork,
                (s.caster_x, sign * s.caster_y, swivel_height), axis=(0, 0, 1),
                damping=s.caster_swivel_damping)
        b.link(wheel, s.caster_wheel_mass,
               _wheel_inertia(s.caster_wheel_mass, caster_r, s.caster_wheel_width),
               shape=_cylinder(caster_r, s.caster_wheel_width), shape_rpy=upright,
               material="tyre_black", friction=s.tyre_friction,
               # A caster's tyre has a round profile: one contact point, so it swivels freely
               # (a flat cylinder's line contact would resist the swivel like a brake).
               collisions=(ET.Element("sphere", radius=f"{caster_r:.6g}"),))
        b.joint(CASTER_WHEEL_JOINTS[index], "continuous", fork, wheel,
                (-s.caster_trail, 0, caster_r - axle_height - swivel_height), axis=(0, 1, 0),
                damping=0.0)

    # The range sensors' mounts: a frame each, fixed to base_link at its pose. A mount has no
    # mass and no collision shape of its own (a transducer's few grams are in the frame's), so
    # the chair with its sensors moves exactly as it does without them.
    for field, mount in s.sensor_mounts().items():
        name = LIDAR_LINK if field == "sensors.lidar" else SONAR_LINK.format(index=field.rsplit(".", 1)[1])
        b.link(name, 0.0, (0.0, 0.0, 0.0))
        b.joint(f"{name}_joint", "fixed", BASE_LINK, name, (mount.x, mount.y, mount.z), rpy=(0, 0, mount.yaw))

    ET.indent(b.robot, space="  ")
    header = ("<?xml version=\"1.0\"?>\n"
              "<!-- Generated by `wheelchair-sim urdf` from wheelchair_sim.plant.chair.ChairSpec; "
              "edit the spec, not this file. -->\n")
    return header + ET.tostring(b.robot, encoding="unicode") + "\n"
