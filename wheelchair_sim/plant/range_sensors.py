"""The chair's range sensors: a ring of ultrasonic sonars and a planar lidar, as data.

Where the sensors sit is part of the chair's body (:class:`SensorMounts` on
:class:`~wheelchair_sim.plant.chair.ChairSpec`; the URDF gets one fixed link per mount,
``sonar_<k>`` and ``lidar``); what they are (rates, beam width, range limits, noise) is the
plant's setting (:class:`RangeSensorsConfig` on ``PlantConfig.range_sensors``), as a robot's
URDF holds its sensor frames and its drivers their parameters. Angles in configuration are in
degrees, everything else SI; a mount is a position in ``base_link`` (m, REP 103) and a yaw
(rad, counter-clockwise from x), the beam horizontal.

**Sonar ring.** Each transducer is a cone of ``beam_width_deg`` sampled by ``rays_per_beam``
rays fanned across it in the horizontal plane; the nearest return of its rays is its echo (a
sonar reports the first echo in its cone). The ring fires in ``groups``: sonars ``g, g + G,
g + 2G`` together (G = ``groups``; default 4 groups of 3 sonars 120° apart, so that no two
neighbours fire at once: cross-talk avoidance), one group every ``1 / (rate_hz · G)`` s, each
sonar ``rate_hz`` times a second.

**Planar lidar.** ``fov_deg`` centred on its mount's heading, one ray every
``resolution_deg``, the whole scan at once ``rate_hz`` times a second.

**A reading** is the true range along the ray plus Gaussian noise (``range_sigma``, m),
clipped to ``[min_range, max_range]`` (an object inside the blind zone reads ``min_range``,
as ultrasonic rangers report it); no hit within ``max_range`` is *no echo* (``inf``), and so
is a dropout (``dropout``: the probability that a beam returns nothing, a soft or oblique
surface). Each beam draws one normal and one uniform number per scan whatever it hits, so the
random stream does not depend on the world (seeded: :mod:`wheelchair_sim.seeds`, ``RANGE``).

**Casting** is :mod:`wheelchair_sim.plant.rays` (pybullet's ``rayTestBatch``); this module
holds what needs no physics engine (configuration, beams, noise), which the sensed map uses too.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pydantic

from ..config import StrictConfig

#: rayTestBatch's limit in this pybullet: 16,384 rays in one call return one result short
MAX_RAYS_PER_CALL = 16_383

SONAR_LINK = "sonar_{index}"
LIDAR_LINK = "lidar"


class Mount(StrictConfig):
    """Where a range sensor sits: ``x``, ``y``, ``z`` in ``base_link`` (m), facing ``yaw``
    (rad, counter-clockwise from the chair's x); the beam is horizontal."""

    x: float
    y: float
    z: float
    yaw: float = 0.0


class SensorMounts(StrictConfig):
    """The mounting poses of the chair's range sensors.

    ``sonars``: one mount per transducer, or None for the default ring: ``ring_count``
    transducers evenly in bearing round the frame, each where its bearing from the frame's
    centre leaves the frame's outline, 1 cm out, at the frame's mid-height, facing outward.
    ``lidar``: its mount, or None for the default: on top of the frame's front, facing forward.
    ``enabled``: False gives a chair with no sensor links at all.
    """

    enabled: bool = True
    sonars: tuple[Mount, ...] | None = None
    ring_count: pydantic.conint(ge=1, le=48) = 12
    lidar: Mount | None = None


Degrees = pydantic.confloat(gt=0.0, lt=180.0)


class SonarRingConfig(StrictConfig):
    """An ultrasonic ring (figures of a typical 40 kHz ranger: 30° beam, 5 cm … 3 m)."""

    rate_hz: pydantic.PositiveFloat = pydantic.Field(10.0, description="readings a second per sonar")
    groups: pydantic.conint(ge=1, le=16) = pydantic.Field(
        4, description="firing groups: sonars g, g+G, g+2G… fire together (at most 3 a group)")
    beam_width_deg: Degrees = 30.0
    rays_per_beam: pydantic.conint(ge=1, le=64) = 5
    min_range: pydantic.PositiveFloat = 0.05
    max_range: pydantic.PositiveFloat = 3.0
    range_sigma: pydantic.NonNegativeFloat = pydantic.Field(0.01, description="m, one reading")
    dropout: pydantic.confloat(ge=0.0, le=1.0) = pydantic.Field(
        0.02, description="probability that a reading has no echo")

    @pydantic.model_validator(mode="after")
    def _ranges(self) -> "SonarRingConfig":
        if self.min_range >= self.max_range:
            raise ValueError(f"min_range {self.min_range} m must be below max_range {self.max_range} m")
        return self


class LidarConfig(StrictConfig):
    """A planar scanning lidar (figures of a typical indoor scanner: 270° at 1°, 10 Hz; at 0.5°
    a sweep costs twice the rays, see ``benchmarks/range_speed.py``)."""

    rate_hz: pydantic.PositiveFloat = pydantic.Field(10.0, description="scans a second")
    fov_deg: pydantic.confloat(gt=0.0, le=360.0) = 270.0
    resolution_deg: pydantic.confloat(gt=0.0, le=45.0) = 1.0
    min_range: pydantic.PositiveFloat = 0.1
    max_range: pydantic.PositiveFloat = 10.0
    range_sigma: pydantic.NonNegativeFloat = pydantic.Field(0.01, description="m, one beam")
    dropout: pydantic.confloat(ge=0.0, le=1.0) = 0.0

    @pydantic.model_validator(mode="after")
    def _ranges(self) -> "LidarConfig":
        if self.min_range >= self.max_range:
            raise ValueError(f"min_range {self.min_range} m must be below max_range {self.max_range} m")
        if self.beam_count > MAX_RAYS_PER_CALL:
            raise ValueError(f"fov_deg / resolution_deg gives {self.beam_count} beams, more than "
                             f"one ray cast takes ({MAX_RAYS_PER_CALL})")
        return self

    @property
    def beam_count(self) -> int:
        return int(math.floor(self.fov_deg / self.resolution_deg + 1e-9)) + 1

    def bearings(self) -> np.ndarray:
        """The beams' bearings in the lidar's own frame, rad, right to left."""
        half = math.radians(self.resolution_deg) * (self.beam_count - 1) / 2
        return np.linspace(-half, half, self.beam_count)


class RangeSensorsConfig(StrictConfig):
    """Which range sensors the plant simulates, and their parameters (None: not fitted)."""

    sonar: SonarRingConfig | None = SonarRingConfig()
    lidar: LidarConfig | None = LidarConfig()

    def check_rates(self, physics_rate_hz: float) -> None:
        """A ValueError naming the field when a sensor would scan faster than the physics."""
        if self.sonar is not None:
            if self.sonar.rate_hz > physics_rate_hz:
                raise ValueError(f"sonar.rate_hz {self.sonar.rate_hz:g} Hz is above the "
                                 f"physics rate ({physics_rate_hz:g} Hz)")
            if self.sonar.rate_hz * self.sonar.groups > physics_rate_hz:
                raise ValueError(f"sonar.rate_hz × groups ({self.sonar.rate_hz:g} × "
                                 f"{self.sonar.groups}) fires groups faster than the physics rate "
                                 f"({physics_rate_hz:g} Hz)")
        if self.lidar is not None and self.lidar.rate_hz > physics_rate_hz:
            raise ValueError(f"lidar.rate_hz {self.lidar.rate_hz:g} Hz is above the "
                             f"physics rate ({physics_rate_hz:g} Hz)")


@dataclass(frozen=True)
class Beam:
    """One range beam in ``base_link``: its origin ``x``, ``y`` (m), heading ``yaw`` (rad),
    angular width ``width`` (rad, 0 for a lidar beam) and range limits (m). What the sensed
    map needs to know of a sensor, with no pybullet in it."""

    x: float
    y: float
    yaw: float
    width: float
    min_range: float
    max_range: float


@dataclass(frozen=True)
class RangeScan:
    """One scan: ``time`` (s, simulated), the indices of the beams read (sonar numbers, or
    lidar beams 0…n−1) and their ranges (m; ``inf``: no echo)."""

    time: float
    beams: tuple[int, ...]
    ranges: tuple[float, ...]


def sonar_groups(count: int, groups: int) -> tuple[tuple[int, ...], ...]:
    """The sonars that fire together: group ``g`` holds ``g, g + groups, g + 2·groups, …``."""
    return tuple(tuple(range(g, count, groups)) for g in range(min(groups, count)))


def sonar_beams(mounts: list[tuple[float, float, float, float]], config: SonarRingConfig) -> list[Beam]:
    return [Beam(x, y, yaw, math.radians(config.beam_width_deg), config.min_range, config.max_range)
            for x, y, _, yaw in mounts]


def lidar_beams(mount: tuple[float, float, float, float], config: LidarConfig) -> list[Beam]:
    x, y, _, yaw = mount
    return [Beam(x, y, yaw + float(b), 0.0, config.min_range, config.max_range)
            for b in config.bearings()]


class RangeNoise:
    """A reading as the part reports it: noise, dropouts, the blind zone and the range limit."""

    _BLOCK = 64  # scans' worth of random numbers drawn at once

    def __init__(self, beams: int, min_range: float, max_range: float, sigma: float,
                 dropout: float, rng: np.random.Generator) -> None:
        self.beams = beams
        self.min_range, self.max_range = min_range, max_range
        self.sigma, self.dropout = sigma, dropout
        self._rng = rng
        self._normals = np.empty((0, beams))
        self._uniforms = np.empty((0, beams))

    def apply(self, true_ranges: np.ndarray, beams: slice | np.ndarray | None = None) -> np.ndarray:
        """Readings (m, ``inf``: no echo) of the true ranges of ``beams`` (default: all)."""
        if not len(self._normals):
            self._normals = self._rng.standard_normal((self._BLOCK, self.beams))
            self._uniforms = self._rng.random((self._BLOCK, self.beams))
        normal, uniform = self._normals[0], self._uniforms[0]
        self._normals, self._uniforms = self._normals[1:], self._uniforms[1:]
        if beams is not None:
            normal, uniform = normal[beams], uniform[beams]
        with np.errstate(invalid="ignore"):
            noisy = np.clip(true_ranges + self.sigma * normal, self.min_range, self.max_range)
        echo = np.isfinite(true_ranges) & (uniform >= self.dropout)
        return np.where(echo, noisy, math.inf)
