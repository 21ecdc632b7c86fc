"""Range sensors cast as rays in pybullet: one ``rayTestBatch`` call per scan.

A :class:`RayCaster` holds the rays of a scan (a sonar group's cones, sampled by a few rays
each, or a lidar's sweep) in the chair's frame and casts them from the chair's pose, the
nearest hit of a beam's rays being the beam's range. ``rayTestBatch``'s pitfalls are guarded:

- at most :data:`~wheelchair_sim.plant.range_sensors.MAX_RAYS_PER_CALL` rays in a call
  (16,384 return one result short in this pybullet), checked when the caster is built;
- positions passed as lists, not numpy arrays (which not every pybullet build reads as
  sequences of vectors: some return nothing);
- the number of results asserted on every call;
- the chair's own links never echo: the plant puts them in a collision group of their own
  (:data:`CHAIR_RAY_GROUP`; Bullet's static bodies are group 2, dynamic ones group 1) that
  the rays' ``collisionFilterMask`` leaves out, so a ray that grazes a wheel sees past it.
"""
from __future__ import annotations

import math

import numpy as np
import pybullet as pb

from .range_sensors import MAX_RAYS_PER_CALL, LidarConfig, SonarRingConfig

CHAIR_RAY_GROUP = 4
RAY_MASK = 0xFFFF & ~CHAIR_RAY_GROUP


class RayCaster:
    """Casts the rays of a set of beams from a body's pose in one ``rayTestBatch`` call.

    ``origins`` (n × 3) and ``directions`` (n × 3, unit) are in the body's frame; ``beam_of``
    (n) says which beam each ray samples; ``count`` beams, the nearest ray's hit is a beam's.
    """

    def __init__(self, origins: np.ndarray, directions: np.ndarray, beam_of: np.ndarray,
                 count: int, max_range: float, client: int) -> None:
        if len(origins) > MAX_RAYS_PER_CALL:
            raise ValueError(f"{len(origins)} rays in one scan, more than one ray cast takes "
                             f"({MAX_RAYS_PER_CALL})")
        self.origins = np.asarray(origins, dtype=float)
        self.ends = self.origins + max_range * np.asarray(directions, dtype=float)
        self.beam_of = np.asarray(beam_of, dtype=int)
        self.count = count
        self.max_range = max_range
        self.client = client

    def cast(self, position, orientation) -> np.ndarray:
        """True range of each beam (m, ``inf``: nothing within max range) with the body at
        ``position`` (m) and ``orientation`` (quaternion) in the world."""
        rotation = np.reshape(pb.getMatrixFromQuaternion(orientation), (3, 3))
        p = np.asarray(position, dtype=float)
        froms = (self.origins @ rotation.T + p).tolist()  # lists: see the module's docstring
        tos = (self.ends @ rotation.T + p).tolist()
        results = pb.rayTestBatch(froms, tos, collisionFilterMask=RAY_MASK,
                                  physicsClientId=self.client)
        if len(results) != len(froms):
            raise RuntimeError(f"rayTestBatch returned {len(results)} results for {len(froms)} rays")
        ray_ranges = np.array([hit[2] * self.max_range if hit[0] >= 0 else math.inf
                               for hit in results])
        ranges = np.full(self.count, math.inf)
        np.minimum.at(ranges, self.beam_of, ray_ranges)
        return ranges


def sonar_caster(mounts: list[tuple[float, float, float, float]], indices: tuple[int, ...],
                 config: SonarRingConfig, client: int) -> RayCaster:
    """The caster of the sonars ``indices`` (one firing group) of ``mounts`` (x, y, z, yaw)."""
    half = math.radians(config.beam_width_deg) / 2
    fan = np.linspace(-half, half, config.rays_per_beam) if config.rays_per_beam > 1 else np.zeros(1)
    origins, directions, beam_of = [], [], []
    for slot, index in enumerate(indices):
        x, y, z, yaw = mounts[index]
        for offset in fan:
            origins.append((x, y, z))
            directions.append((math.cos(yaw + offset), math.sin(yaw + offset), 0.0))
            beam_of.append(slot)
    return RayCaster(np.array(origins), np.array(directions), np.array(beam_of), len(indices),
                     config.max_range, client)


def lidar_caster(mount: tuple[float, float, float, float], config: LidarConfig, client: int) -> RayCaster:
    x, y, z, yaw = mount
    bearings = yaw + config.bearings()
    n = len(bearings)
    directions = np.column_stack([np.cos(bearings), np.sin(bearings), np.zeros(n)])
    return RayCaster(np.tile([x, y, z], (n, 1)), directions, np.arange(n), n, config.max_range, client)
