"""Pictures of a plant's world without a display: pybullet's software renderer to a PNG file.

``wheelchair-sim render WORLD --output world.png`` shows a world and the chair at its start;
:func:`render_png` does the same for any plant at any moment (e.g. at the end of a run).

:func:`top_view` (``wheelchair-sim render WORLD --rays``) draws a plan instead, with PIL: the
obstacles, the chair's footprint, the rays of one sonar ring and one lidar scan, and an
occupancy grid's occupied cells if given; pybullet's camera cannot draw rays.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Literal

import numpy as np
import pybullet as pb
from PIL import Image

from .simulation import Plant

View = Literal["oblique", "top"]


def _scene_bounds(plant: Plant) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper corners of everything in the scene except the floor, metres."""
    bodies = [plant.chair, *plant.obstacles]
    corners = []
    for body in bodies:
        links = range(-1, pb.getNumJoints(body, physicsClientId=plant.client))
        for link in links:
            low, high = pb.getAABB(body, link, physicsClientId=plant.client)
            corners += [low, high]
    corners = np.array(corners)
    return corners.min(axis=0), corners.max(axis=0)


def render(plant: Plant, width: int = 960, height: int = 640, view: View = "oblique") -> np.ndarray:
    """An RGB image (height × width × 3, uint8) of the plant's world as it is now."""
    if width < 16 or height < 16:
        raise ValueError(f"image size {width}×{height} is too small (at least 16×16)")
    low, high = _scene_bounds(plant)
    centre = (low + high) / 2
    centre[2] = 0.0
    extent = max(high[0] - low[0], high[1] - low[1], 2.0)
    aspect = width / height
    if view == "top":
        fov = 40.0
        distance = extent / 2 / math.tan(math.radians(fov / 2)) * 1.1
        view_matrix = pb.computeViewMatrix(cameraEyePosition=centre + [0, 0, distance],
                                           cameraTargetPosition=centre,
                                           cameraUpVector=[1, 0, 0])
    elif view == "oblique":
        fov = 50.0
        distance = extent * 1.05
        truth = plant.truth
        # behind the chair's start heading, raised, looking down at the middle of the scene
        yaw = math.degrees(truth.theta) - 90
        view_matrix = pb.computeViewMatrixFromYawPitchRoll(
            cameraTargetPosition=centre, distance=distance, yaw=yaw, pitch=-40, roll=0,
            upAxisIndex=2)
    else:
        raise ValueError(f"view must be 'oblique' or 'top', not {view!r}")
    projection = pb.computeProjectionMatrixFOV(fov=fov, aspect=aspect, nearVal=0.05,
                                               farVal=distance * 4)
    _, _, rgba, _, _ = pb.getCameraImage(width, height, view_matrix, projection,
                                         renderer=pb.ER_TINY_RENDERER,
                                         lightDirection=[0.4, 0.6, 1.0], shadow=0,
                                         physicsClientId=plant.client)
    return np.reshape(np.asarray(rgba, dtype=np.uint8), (height, width, 4))[:, :, :3]


def render_png(plant: Plant, path: str | Path, width: int = 960, height: int = 640,
               view: View = "oblique") -> Path:
    """Render the plant's world to a PNG file at ``path``; returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    Image.fromarray(render(plant, width, height, view)).save(path)
    return path


# -- a top view drawn with PIL: the world's plan, the chair, its range sensors' rays, a grid ----

_FLOOR = (236, 232, 222)
_OBSTACLE = (190, 115, 50)
_MOVER = (160, 50, 50)
_CHAIR = (60, 60, 70)
_SONAR = (40, 120, 200)
_LIDAR = (150, 215, 150)
_HIT = (200, 20, 20)
_OCCUPIED = (110, 20, 110)


class _TopView:
    """World metres to pixels: ``span`` m across the image's width, centred on ``centre``."""

    def __init__(self, centre: tuple[float, float], span: float, width: int, height: int) -> None:
        self.cx, self.cy = centre
        self.scale = width / span
        self.width, self.height = width, height

    def __call__(self, x: float, y: float) -> tuple[float, float]:
        # x right, y up on the image (REP 103 seen from above)
        return (self.width / 2 + (x - self.cx) * self.scale, self.height / 2 - (y - self.cy) * self.scale)


def _rectangle(x: float, y: float, yaw: float, front: float, rear: float, half_width: float):
    c, s = math.cos(yaw), math.sin(yaw)
    return [(x + c * u - s * v, y + s * u + c * v)
            for u, v in ((front, half_width), (front, -half_width), (-rear, -half_width), (-rear, half_width))]


def top_view(plant: Plant, sonar=None, lidar=None, grid=None, width: int = 800, height: int = 800,
             span: float | None = None) -> Image.Image:
    """A plan of the plant's world now, drawn with PIL: the obstacles and movers, the chair's
    footprint, and, when given, the rays of a sonar ring's readings (``sonar``: a
    :class:`~wheelchair_sim.plant.range_sensors.RangeScan` of every sonar, drawn as cones to
    their echo or their maximum range), of a lidar scan (``lidar``: rays to their hits) and an
    occupancy grid's occupied cells (``grid``). ``span``: metres across the image (None: twice
    the lidar's or the sonar's maximum range, or 10 m), centred on the chair."""
    from PIL import ImageDraw  # noqa: PLC0415 (a picture is drawn on demand)

    if width < 16 or height < 16:
        raise ValueError(f"image size {width}×{height} is too small (at least 16×16)")
    truth = plant.truth
    sensors = plant.config.range_sensors
    if span is None:
        reach = [cfg.max_range for cfg, scan in ((sensors and sensors.lidar, lidar),
                                                 (sensors and sensors.sonar, sonar)) if cfg and scan]
        span = 2.2 * max(reach) if reach else 10.0
    to_pixel = _TopView((truth.x, truth.y), span, width, height)
    image = Image.new("RGB", (width, height), _FLOOR)
    draw = ImageDraw.Draw(image)

    for obstacle in plant.world.obstacles:
        if hasattr(obstacle, "as_box"):
            obstacle = obstacle.as_box()
        if hasattr(obstacle, "size"):
            hx, hy = obstacle.size[0] / 2, obstacle.size[1] / 2
            corners = _rectangle(obstacle.x, obstacle.y, obstacle.yaw, hx, hx, hy)
            draw.polygon([to_pixel(*p) for p in corners], fill=_OBSTACLE)
        else:
            (x0, y0), (x1, y1) = (to_pixel(obstacle.x - obstacle.radius, obstacle.y + obstacle.radius),
                                  to_pixel(obstacle.x + obstacle.radius, obstacle.y - obstacle.radius))
            draw.ellipse([x0, y0, x1, y1], fill=_OBSTACLE)
    for mover in plant.world.movers:
        x, y = mover.position(plant.time)
        (x0, y0), (x1, y1) = to_pixel(x - mover.radius, y + mover.radius), to_pixel(x + mover.radius, y - mover.radius)
        draw.ellipse([x0, y0, x1, y1], fill=_MOVER)

    g = plant.geometry
    chair = _rectangle(truth.x, truth.y, truth.theta, g.footprint_front, g.footprint_rear, g.footprint_half_width)
    draw.polygon([to_pixel(*p) for p in chair], outline=_CHAIR, width=2)
    c, s = math.cos(truth.theta), math.sin(truth.theta)

    def world(bx: float, by: float) -> tuple[float, float]:
        return truth.x + c * bx - s * by, truth.y + s * bx + c * by

    if lidar is not None:
        for beam, reading in zip(plant.lidar_beams(), lidar.ranges):
            origin = world(beam.x, beam.y)
            reach = reading if math.isfinite(reading) else beam.max_range
            end = (origin[0] + reach * math.cos(truth.theta + beam.yaw),
                   origin[1] + reach * math.sin(truth.theta + beam.yaw))
            draw.line([to_pixel(*origin), to_pixel(*end)], fill=_LIDAR, width=1)
            if math.isfinite(reading):
                px, py = to_pixel(*end)
                draw.ellipse([px - 1.5, py - 1.5, px + 1.5, py + 1.5], fill=_HIT)
    if sonar is not None:
        beams = plant.sonar_beams()
        for index, reading in zip(sonar.beams, sonar.ranges):
            beam = beams[index]
            origin = world(beam.x, beam.y)
            reach = reading if math.isfinite(reading) else beam.max_range
            arc = [(origin[0] + reach * math.cos(truth.theta + beam.yaw + a),
                    origin[1] + reach * math.sin(truth.theta + beam.yaw + a))
                   for a in np.linspace(-beam.width / 2, beam.width / 2, 9)]
            draw.line([to_pixel(*p) for p in (origin, *arc, origin)], fill=_SONAR,
                      width=2 if math.isfinite(reading) else 1)
    if grid is not None:
        half = grid.resolution / 2
        for i, j in np.argwhere(grid.occupied):
            x, y = grid.to_world(i, j)
            (x0, y0), (x1, y1) = to_pixel(x - half, y + half), to_pixel(x + half, y - half)
            draw.rectangle([x0, y0, x1, y1], fill=_OCCUPIED)
    return image


def top_view_png(plant: Plant, path: str | Path, **options) -> Path:
    """:func:`top_view` saved as a PNG file at ``path``; returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    top_view(plant, **options).save(path)
    return path
