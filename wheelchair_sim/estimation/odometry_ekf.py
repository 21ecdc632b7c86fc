"""filterpy's EKF with the odometry motion model as its state prediction.

filterpy's documented way of a non-linear prediction: subclass ``ExtendedKalmanFilter`` and
override ``predict_x``; ``F`` and ``Q`` are set per step by the caller
(:class:`~wheelchair_sim.estimation.pose_filter.PoseFilter`). A module of its own because
importing filterpy imports all of it (scipy.stats among it, a good part of a second): the pose
filter imports this one when a filter is built, so that reading a scenario, or running one
without an estimator, does not pay for it.
"""
from __future__ import annotations

from filterpy.kalman import ExtendedKalmanFilter

from . import motion_model as model


class OdometryEKF(ExtendedKalmanFilter):
    """The EKF over ``[x, y, θ, v, ω]``; ``predict(u=(distance, turn, dt))`` advances the
    state by :func:`~wheelchair_sim.estimation.motion_model.advance` (m, rad, s)."""

    def predict_x(self, u=0):
        distance, turn, dt = u
        self.x = model.advance(self.x, distance, turn, dt)
