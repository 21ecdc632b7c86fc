"""What the navigation node senses beside the pose: the range sensors into the deliberative
layer's grid (``docs/range_sensors.md``) and the measured wheel speeds (for ``BLOCKED``)."""
from __future__ import annotations

import math

import numpy as np

from ...config import ConfigError
from ...estimation.motion_model import tick_delta
from ...navigation.sensed import SensedMap
from ...plant.chair import ChairSpec, sensor_beams
from ...protocol.messages import WheelOdometry
from ..base import RunContext


class Perception:
    """The node's senses (a part of :class:`~.node.NavigationNode`)."""

    def _build_sensed_maps(self, context: RunContext) -> None:
        """The sensed maps of the plant's range sensors into the DL's grid: its lidar from the
        lidar's own link when the run has one in this process (a lockstep run), else its sonar
        ring from RANGE (``docs/range_sensors.md``)."""
        sensors = context.range_sensors
        if sensors is None:
            raise ConfigError(f"{self.name}: deliberative.obstacles: "
                              f"{self.config.deliberative.obstacles!r} needs range sensors on the "
                              "plant (plant.range_sensors)")
        sonar_beams, lidar_beams = sensor_beams(ChairSpec(), sensors)
        grid = self.deliberative.grid
        self._sonar_groups = sensors.sonar.groups if sensors.sonar is not None else 1
        self.sonars = SensedMap(grid, sonar_beams) if sonar_beams else None
        self.lidar = SensedMap(grid, lidar_beams) if lidar_beams else None
        self._mapped_at: float | None = None  # when the last sweep went into the sensed map

    def _hear_lidar(self, scan) -> None:
        """A sweep: its echoes the map does not explain to the mover tracker, the rest (and the
        way to every echo) into the sensed map; a mover's echoes and the cells it stood on stay
        out of the grid (the guard keeps the chair out of its way; the planner lays no detour
        round where it was). The map takes a sweep every ``deliberative.map_period`` at the
        most, as a costmap updates at its own rate, slower than its sensors: its log-odds move
        by one reading a sweep, and each write to the grid costs the planner a new clearance
        field, where the tracker needs every sweep to keep its movers' velocities."""
        if self.pose is None:
            return
        pose = tuple(self.pose)
        ranges = np.asarray(scan.ranges, dtype=float)
        lidar = self.lidar.beams[0]
        c, s = math.cos(pose[2]), math.sin(pose[2])
        sensor = (pose[0] + c * lidar.x - s * lidar.y, pose[1] + s * lidar.x + c * lidar.y)
        movers = self.movers.observe(self.clock(), self.lidar.end_points(ranges, pose), sensor)
        for track in self.movers.tracks:
            if track.moving and track.number not in self._forgotten:
                self._forgotten.add(track.number)
                for centre in track.history:
                    self.lidar.forget(centre, track.radius + self.lidar.grid.resolution)
        now = self.clock()
        if self._mapped_at is None or now - self._mapped_at >= self.config.deliberative.map_period - 1e-9:
            self._mapped_at = now
            self.lidar.integrate(np.where(movers, np.nan, ranges), pose)

    def _measure_wheels(self, odometry: WheelOdometry) -> None:
        """Wheel speeds (rad/s) from two encoder readings, differences modulo 2**24."""
        now, modulus = self.clock(), WheelOdometry.TICK_MODULUS
        if self._odometry is not None:
            then, left, right = self._odometry
            dt = now - then
            if dt > 0:
                radians = 2 * math.pi / self.context.chair.ticks_per_rev / dt
                self.wheel_speeds = tuple(
                    tick_delta(new, old, modulus) * radians
                    for new, old in ((odometry.left_ticks, left), (odometry.right_ticks, right)))
        self._odometry = (now, odometry.left_ticks, odometry.right_ticks)
