"""The world the chair drives in, as data: a flat floor, static obstacles and moving ones.

A world file (YAML, under ``configs/worlds/``) reads like a floor plan::

    floor: {friction: 0.9}
    start: {x: 0.0, y: 0.0, theta: 0.0}
    obstacles:
      - {type: box, name: crate, x: 3.0, y: 0.0, size: [0.5, 0.5, 1.0], yaw: 0.0}
      - {type: cylinder, name: post, x: 5.0, y: 1.0, radius: 0.1, height: 1.2}
      - {type: wall, name: north, start: [0, 2], end: [10, 2], thickness: 0.1, height: 1.0}
    targets:
      - {type: dock, name: table_place, x: 3.05, y: 0.0, theta: 0.0, at: crate}
      - {type: doorway, name: hall_door, x: 8.0, y: 2.0, theta: 1.5708, width: 0.9}

Positions are in the world frame (x forward from the start, y left, metres), yaw in radians
counter-clockwise. Every obstacle stands on the floor and has a unique name, which is how
contacts and clearances are reported. An obstacle with ``mapped: false`` stands in the world
but not in the chair's map (a chair someone left in the hallway): the deliberative layer's grid
leaves it out (``navigation/occupancy.py``), the physics and the range sensors do not.

Moving obstacles (``movers``) are people and things that walk the floor: an upright cylinder
(a person is about 0.25 m in radius, 1.7 m tall) that starts at the first point of its
``path`` at ``start_time`` (s) and walks the polyline at ``speed`` (m/s), then stays at its
end (``repeat: stop``), walks it back (``back_and_forth``) or starts over (``loop``)::

    movers:
      - {name: pedestrian, path: [[4, -3], [4, 3]], speed: 1.0, start_time: 2.0}

Its position is a pure function of the simulated time (:meth:`Mover.position`), so a run
repeats exactly. The plant moves it every physics step; it is no part of the chair's map (the
deliberative layer's grid is built from ``obstacles`` only): only the range sensors see it.

Targets are the places in the map a person drives to on purpose, for the deliberative layer's
maneuver recognition (``navigation/recognition.py``); the physics never reads them. A ``dock``
is where the chair's reference point (``base_link``, on the drive axle) comes to rest facing
``theta``, e.g. at a table, which ``at`` names among the obstacles. A ``doorway`` is the
centre of a door's clear opening, ``width`` metres wide, passed in the direction ``theta``
(across the door line, either way). Target names are unique among the targets.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Literal, Union

import pydantic

from .. import config
from ..config import StrictConfig

Positive = pydantic.PositiveFloat
Length3 = Annotated[tuple[Positive, Positive, Positive], pydantic.Field(description="x, y, z size")]
Point2 = tuple[float, float]


class Pose2D(StrictConfig):
    """A planar pose: position in metres, heading in radians counter-clockwise from x."""

    x: float = 0.0
    y: float = 0.0
    theta: float = 0.0


class Box(StrictConfig):
    type: Literal["box"]
    name: str
    mapped: bool = pydantic.Field(True, description="in the chair's map; False: only sensed")
    x: float
    y: float
    size: Length3
    yaw: float = 0.0


class Cylinder(StrictConfig):
    type: Literal["cylinder"]
    name: str
    mapped: bool = pydantic.Field(True, description="in the chair's map; False: only sensed")
    x: float
    y: float
    radius: Positive
    height: Positive


class Wall(StrictConfig):
    """A straight wall from ``start`` to ``end`` on the floor."""

    type: Literal["wall"]
    name: str
    mapped: bool = pydantic.Field(True, description="in the chair's map; False: only sensed")
    start: Point2
    end: Point2
    thickness: Positive = 0.1
    height: Positive = 1.0

    @pydantic.model_validator(mode="after")
    def _has_length(self) -> "Wall":
        if self.length <= 0:
            raise ValueError("start and end are the same point")
        return self

    @property
    def length(self) -> float:
        return math.dist(self.start, self.end)

    def as_box(self) -> Box:
        """The same wall as a box centred between its ends."""
        (x0, y0), (x1, y1) = self.start, self.end
        return Box(type="box", name=self.name, mapped=self.mapped, x=(x0 + x1) / 2, y=(y0 + y1) / 2,
                   size=(self.length, self.thickness, self.height),
                   yaw=math.atan2(y1 - y0, x1 - x0))


Obstacle = Annotated[Union[Box, Cylinder, Wall], pydantic.Field(discriminator="type")]


class Mover(StrictConfig):
    """An upright cylinder walking a polyline at a constant speed (see the module)."""

    name: str
    path: tuple[Point2, ...] = pydantic.Field(min_length=2)
    speed: Positive = pydantic.Field(description="m/s along the path")
    start_time: pydantic.NonNegativeFloat = pydantic.Field(0.0, description="s it waits at the start")
    repeat: Literal["stop", "back_and_forth", "loop"] = "stop"
    radius: Positive = 0.25
    height: Positive = 1.7

    @pydantic.model_validator(mode="after")
    def _has_length(self) -> "Mover":
        if self.length <= 0:
            raise ValueError("path has no length (all its points are one)")
        return self

    @property
    def length(self) -> float:
        return sum(math.dist(a, b) for a, b in zip(self.path[:-1], self.path[1:]))

    def position(self, time: float) -> Point2:
        """Where it stands at simulated ``time`` (s), m."""
        walked = max(0.0, time - self.start_time) * self.speed
        length = self.length
        if self.repeat == "stop":
            walked = min(walked, length)
        elif self.repeat == "loop":
            walked = math.fmod(walked, length)
        else:
            walked = math.fmod(walked, 2 * length)
            walked = 2 * length - walked if walked > length else walked
        for a, b in zip(self.path[:-1], self.path[1:]):
            piece = math.dist(a, b)
            if walked <= piece or b == self.path[-1]:
                t = min(walked / piece, 1.0) if piece > 0 else 0.0
                return (a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]))
            walked -= piece
        return self.path[-1]


class Dock(StrictConfig):
    """A docking spot: the chair's reference point at rest at ``(x, y)`` facing ``theta`` (rad)."""

    type: Literal["dock"]
    name: str
    x: float
    y: float
    theta: float = 0.0
    at: str | None = pydantic.Field(None, description="the obstacle docked at (a table)")


class Doorway(StrictConfig):
    """A doorway: the centre ``(x, y)`` of its clear opening, ``width`` m, crossed along ``theta``."""

    type: Literal["doorway"]
    name: str
    x: float
    y: float
    theta: float = pydantic.Field(description="direction of passage, rad (across the door line)")
    width: Positive = pydantic.Field(description="clear opening between the jambs, m")


Target = Annotated[Union[Dock, Doorway], pydantic.Field(discriminator="type")]


class Floor(StrictConfig):
    friction: Positive = 0.9


class World(StrictConfig):
    """A floor, the chair's start pose, the obstacles and the targets marked among them."""

    floor: Floor = Floor()
    start: Pose2D = Pose2D()
    obstacles: tuple[Obstacle, ...] = ()
    movers: tuple[Mover, ...] = ()
    targets: tuple[Target, ...] = ()

    @pydantic.field_validator("obstacles")
    @classmethod
    def _unique_names(cls, obstacles: tuple[Obstacle, ...]) -> tuple[Obstacle, ...]:
        seen: set[str] = set()
        for obstacle in obstacles:
            if obstacle.name in seen:
                raise ValueError(f"obstacle name {obstacle.name!r} is used twice")
            seen.add(obstacle.name)
        return obstacles

    @pydantic.model_validator(mode="after")
    def _unique_mover_names(self) -> "World":
        seen = {obstacle.name for obstacle in self.obstacles}
        for mover in self.movers:
            if mover.name in seen:
                raise ValueError(f"mover name {mover.name!r} is used twice (obstacles and movers share names)")
            seen.add(mover.name)
        return self

    @pydantic.field_validator("targets")
    @classmethod
    def _unique_target_names(cls, targets: tuple[Target, ...]) -> tuple[Target, ...]:
        seen: set[str] = set()
        for target in targets:
            if target.name in seen:
                raise ValueError(f"target name {target.name!r} is used twice")
            seen.add(target.name)
        return targets

    @pydantic.model_validator(mode="after")
    def _docks_at_known_obstacles(self) -> "World":
        names = {obstacle.name for obstacle in self.obstacles}
        for target in self.targets:
            if isinstance(target, Dock) and target.at is not None and target.at not in names:
                raise ValueError(f"target {target.name!r} is at {target.at!r}, which is no obstacle")
        return self


def load_world(path: str | Path) -> World:
    """A world read from a YAML file; errors name the file and the field."""
    return config.load(World, path)
