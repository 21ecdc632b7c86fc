"""People and other movers tracked from the lidar: discs with a velocity.

The occupancy grid (:mod:`~wheelchair_sim.navigation.occupancy`) holds what stands still; a
person walking across the chair's way is no cell of it, they are a *track*. Each lidar sweep
(its end points in the world frame, from the estimator's pose) goes through four steps:

1. **What the map does not explain**: end points farther than ``explained_within`` m from the
   map's own obstacles (the grid's map layer, never the sensed one, which a standing person is
   written into).
2. **Clusters** by breakpoint segmentation along the sweep (Premebida and Nunes, "Segmentation
   and geometric primitives extraction from 2D laser range data for mobile robot
   applications", Robótica 2005): consecutive unexplained points (in bearing order) less than
   ``join`` m apart are one object. A cluster of at least ``min_points`` and at most
   ``max_extent`` m across is a candidate mover (a wall the map lacks is longer). Its position
   is the centre of the disc it shows: a cylinder of radius ``ρ`` seen from one side shows
   half its circle, whose points' centroid lies ``2ρ/π`` nearer the sensor than the centre, so
   the centroid is moved that far along the line of sight, with ``ρ`` half the cluster's extent.
3. **Association**: global nearest neighbour (the assignment of least total distance,
   ``scipy.optimize.linear_sum_assignment``) between the clusters and the tracks' predicted
   positions, each pair within ``gate`` m; a cluster left over starts a tentative track.
4. **Filtering**: each track is a constant-velocity Kalman filter (``filterpy.kalman.KalmanFilter``)
   on ``[x, vx, y, vy]`` with the discrete white-noise acceleration model (Bar-Shalom, Li and
   Kirubarajan, *Estimation with Applications to Tracking and Navigation*, Wiley 2001, §6.3.3;
   ``filterpy.common.Q_discrete_white_noise``, σ_a = ``acceleration_sigma``), measuring the
   disc's centre with σ = ``measurement_sigma``. A track seen in ``confirm`` sweeps is
   confirmed; one unseen for ``coast`` s is dropped.

A confirmed track faster than ``moving_speed`` m/s is a **mover**, and stays one until it has
stood (below half that speed) for ``settle`` s, when it is part of the floor again: :meth:`MoverTracker.movers` predicts it to a time as a :class:`MovingDisc`,
the deliberative layer's guard stops the chair short of its swept band, and its echoes are kept
out of the sensed map (:meth:`MoverTracker.observe` says which beams hit one), so the planner
lays no detour round where a person *was*. Units: m, s, m/s; positions in the world frame.
"""
from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field

import numpy as np
import pydantic

from ..config import StrictConfig


class TrackerConfig(StrictConfig):
    """The mover tracker's settings (lengths in m, times in s)."""

    explained_within: pydantic.PositiveFloat = pydantic.Field(
        0.15, description="m from the map's obstacles within which an echo is the map's")
    join: pydantic.PositiveFloat = pydantic.Field(
        0.3, description="m between consecutive echoes of one object at the most")
    min_points: pydantic.conint(ge=1) = pydantic.Field(3, description="echoes a cluster needs")
    max_extent: pydantic.PositiveFloat = pydantic.Field(
        1.2, description="m across a cluster at the most to be a mover (a person, a trolley)")
    gate: pydantic.PositiveFloat = pydantic.Field(
        0.8, description="m between a track's prediction and a cluster it may take")
    confirm: pydantic.conint(ge=1) = pydantic.Field(3, description="sweeps that confirm a track")
    coast: pydantic.PositiveFloat = pydantic.Field(0.5, description="s a track lives unseen")
    moving_speed: pydantic.PositiveFloat = pydantic.Field(
        0.4, description="m/s above which a confirmed track is a mover")
    settle: pydantic.PositiveFloat = pydantic.Field(
        1.0, description="s a mover stands (below half moving_speed) before it is part of the floor")
    measurement_sigma: pydantic.PositiveFloat = pydantic.Field(
        0.05, description="m, the noise of a cluster's centre")
    acceleration_sigma: pydantic.PositiveFloat = pydantic.Field(
        1.0, description="m/s², the white-noise acceleration of a walking person")


def _filterpy():
    """filterpy's KalmanFilter and Q_discrete_white_noise, imported once a track needs them:
    filterpy imports scipy.stats, which loading a scenario, or a run that never sees a mover,
    should not pay for."""
    from filterpy.common import Q_discrete_white_noise
    from filterpy.kalman import KalmanFilter
    return KalmanFilter, Q_discrete_white_noise


@dataclass(frozen=True)
class MovingDisc:
    """A mover at one time: centre ``(x, y)`` (m), velocity ``(vx, vy)`` (m/s), ``radius`` (m),
    and how it last walked: ``heading`` (unit x, y) at ``pace`` (m/s, the fastest it went since
    it last stood ``settle`` s), so a person who slows to turn back is still one who walks."""

    track: int
    x: float
    y: float
    vx: float
    vy: float
    radius: float
    heading: tuple[float, float] = (1.0, 0.0)
    pace: float = 0.0

    @property
    def speed(self) -> float:
        return math.hypot(self.vx, self.vy)


@dataclass
class Track:
    number: int
    filter: "KalmanFilter"  # filterpy.kalman
    time: float  # s of its last update
    radius: float
    hits: int = 1
    seen: float = 0.0  # s, last seen
    moving: bool = False
    heading: tuple[float, float] = (1.0, 0.0)  # unit, the way it last walked
    pace: float = 0.0  # m/s, the fastest since it last stood
    walked: float = -math.inf  # s, when it last walked (at half moving_speed or more)
    history: list = field(default_factory=list)  # (x, y) of the centres it was seen at

    @property
    def position(self) -> np.ndarray:
        return self.filter.x[[0, 2], 0]

    @property
    def velocity(self) -> np.ndarray:
        return self.filter.x[[1, 3], 0]


class MoverTracker:
    """Tracks of the objects the map does not explain, from lidar sweeps (see the module).

    ``map_clearance``: a function of world ``(x, y)`` arrays giving the distance (m) to the
    map's obstacles. ``log`` keeps ``(time, track, x, y, vx, vy)`` of every mover at every sweep
    (the latest 100,000)."""

    def __init__(self, map_clearance, settings: TrackerConfig = TrackerConfig()) -> None:
        self.config = settings
        self.map_clearance = map_clearance
        self.tracks: list[Track] = []
        self._numbers = 0
        self.log: deque[tuple[float, int, float, float, float, float]] = deque(maxlen=100_000)

    def observe(self, time: float, points: np.ndarray, sensor: tuple[float, float]) -> np.ndarray:
        """Fold one sweep in: ``points`` (n, 2), the world-frame end points in bearing order
        (NaN: no echo), seen from ``sensor`` (x, y). Returns which points belong to a mover."""
        c = self.config
        points = np.asarray(points, dtype=float)
        echo = np.all(np.isfinite(points), axis=1)
        unexplained = np.zeros(len(points), dtype=bool)
        if echo.any():
            unexplained[echo] = self.map_clearance(points[echo, 0], points[echo, 1]) > c.explained_within
        clusters = self._clusters(points, unexplained)
        centres, radii = [], []
        for members in clusters:
            centre, radius = self._disc(points[members], sensor)
            centres.append(centre)
            radii.append(radius)
        for track in self.tracks:
            self._predict(track, time)
        taken = self._associate(centres)
        belongs = np.zeros(len(points), dtype=bool)
        for k, members in enumerate(clusters):
            track = taken.get(k)
            if track is None:
                track = self._start(time, centres[k], radii[k])
            else:
                track.filter.update(centres[k].reshape(2, 1))
                track.hits += 1
                track.radius = max(radii[k], 0.8 * track.radius)  # at times it shows less of itself
            track.seen = time
            track.history.append(tuple(track.position))
            del track.history[:-30]
            speed = float(np.hypot(*track.velocity))
            if track.hits >= c.confirm:
                if speed >= 0.5 * c.moving_speed:
                    track.heading = tuple(float(v) for v in track.velocity / speed)
                    track.pace = max(track.pace, speed) if track.moving else speed
                    track.walked = time
                if speed > c.moving_speed:
                    track.moving = True
                elif time - track.walked > c.settle:
                    track.moving, track.pace = False, 0.0  # it stands: part of the floor now
            if track.moving:
                belongs[members] = True
        self.tracks = [t for t in self.tracks if time - t.seen <= c.coast]
        for disc in self.movers(time):
            self.log.append((round(time, 3), disc.track, disc.x, disc.y, disc.vx, disc.vy))
        return belongs

    def movers(self, time: float) -> list[MovingDisc]:
        """The movers predicted (constant velocity) to ``time`` (s)."""
        discs = []
        for track in self.tracks:
            if track.moving:
                dt = time - track.time
                (x, y), (vx, vy) = track.position, track.velocity
                discs.append(MovingDisc(track.number, float(x + vx * dt), float(y + vy * dt),
                                        float(vx), float(vy), track.radius, track.heading,
                                        track.pace))
        return discs

    # --- the steps ------------------------------------------------------------------------

    def _clusters(self, points: np.ndarray, unexplained: np.ndarray) -> list[np.ndarray]:
        """Breakpoint segmentation of the unexplained points, in sweep order."""
        c = self.config
        index = np.flatnonzero(unexplained)
        if index.size == 0:
            return []
        gaps = np.hypot(*np.diff(points[index], axis=0).T)
        breaks = np.flatnonzero(gaps >= c.join) + 1
        clusters = []
        for members in np.split(index, breaks):
            if members.size < c.min_points:
                continue
            xy = points[members]
            extent = float(np.max(np.hypot(*(xy[:, None, :] - xy[None, :, :]).reshape(-1, 2).T)))
            if extent <= c.max_extent:
                clusters.append(members)
        return clusters

    @staticmethod
    def _disc(xy: np.ndarray, sensor) -> tuple[np.ndarray, float]:
        """The centre and radius of the disc whose near half the points ``xy`` show."""
        centroid = xy.mean(axis=0)
        radius = 0.5 * float(np.max(np.hypot(*(xy[:, None, :] - xy[None, :, :]).reshape(-1, 2).T)))
        sight = centroid - np.asarray(sensor, dtype=float)
        distance = float(np.hypot(*sight))
        if distance > 0:
            centroid = centroid + (2 * radius / math.pi) * sight / distance
        return centroid, radius

    def _associate(self, centres: list[np.ndarray]) -> dict[int, Track]:
        if not centres or not self.tracks:
            return {}
        predicted = np.array([t.position for t in self.tracks])
        cost = np.hypot(*(np.asarray(centres)[:, None, :] - predicted[None, :, :]).transpose(2, 0, 1))
        from scipy.optimize import linear_sum_assignment  # with the first tracks: a run without movers never pays for it

        rows, cols = linear_sum_assignment(np.where(cost <= self.config.gate, cost, 1e6))
        return {int(r): self.tracks[int(k)] for r, k in zip(rows, cols) if cost[r, k] <= self.config.gate}

    def _start(self, time: float, centre: np.ndarray, radius: float) -> Track:
        KalmanFilter, _ = _filterpy()
        c = self.config
        kf = KalmanFilter(dim_x=4, dim_z=2)
        kf.x = np.array([[centre[0]], [0.0], [centre[1]], [0.0]])
        kf.H = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]])
        kf.R = np.eye(2) * c.measurement_sigma ** 2
        kf.P = np.diag([c.measurement_sigma ** 2, 1.5 ** 2, c.measurement_sigma ** 2, 1.5 ** 2])
        self._numbers += 1
        track = Track(self._numbers, kf, time, radius, seen=time)
        self.tracks.append(track)
        return track

    def _predict(self, track: Track, time: float) -> None:
        dt = time - track.time
        if dt <= 0:
            return
        kf = track.filter
        kf.F = np.array([[1.0, dt, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0],
                         [0.0, 0.0, 1.0, dt], [0.0, 0.0, 0.0, 1.0]])
        kf.Q = _filterpy()[1](dim=2, dt=dt, var=self.config.acceleration_sigma ** 2,
                                      block_size=2)
        kf.predict()
        track.time = time
