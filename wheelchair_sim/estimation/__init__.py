"""Pose estimation: wheel odometry, gyro and optional absolute fixes fused into ``[x, y, θ]``.

Pure math on numpy arrays (and filterpy); no bus, no physics engine.

- ``motion_model``: the differential-drive odometry model, its Jacobians and process noise.
- ``pose_filter``: the EKF (``PoseFilter``) with gating, slip allowance, odometry restarts,
  staleness and NaN rejection; its configuration models.
- ``odometry_ekf``: filterpy's EKF with the odometry model as its prediction, imported when
  a ``PoseFilter`` is built (filterpy imports scipy.stats).
- ``fix_source``: a simulated localisation fix from ground truth (rate, noise, outliers).
"""
from wheelchair_sim.estimation.fix_source import PoseFixSource, PoseFixSourceConfig
from wheelchair_sim.estimation.motion_model import wrap_angle
from wheelchair_sim.estimation.pose_filter import (
    Gate,
    GyroNoise,
    InitialUncertainty,
    OdometryGeometry,
    OdometryNoise,
    Outcome,
    PoseEstimate,
    PoseFilter,
    PoseFilterConfig,
    PoseFix,
    SensorLog,
    Staleness,
    Timeouts,
)

__all__ = [
    "Gate",
    "GyroNoise",
    "InitialUncertainty",
    "OdometryGeometry",
    "OdometryNoise",
    "Outcome",
    "PoseEstimate",
    "PoseFilter",
    "PoseFilterConfig",
    "PoseFix",
    "PoseFixSource",
    "PoseFixSourceConfig",
    "SensorLog",
    "Staleness",
    "Timeouts",
    "wrap_angle",
]
