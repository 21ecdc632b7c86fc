"""filterpy's EKF with the odometry motion model as its state prediction.

filterpy's documented way of a non-linear prediction: subclass ``ExtendedKalmanFilter`` and
override ``predict_x``; ``F`` and ``Q`` are set per step by the caller
(:class:`~wheelchair_sim.estimation.pose_filter.PoseFilter`). ``update`` is filterpy's, its
equations in its order, less what this filter never reads (see :meth:`OdometryEKF.update`).
A module of its own because importing filterpy imports all of it (scipy.stats among it, a
good part of a second): the pose filter imports this one when a filter is built, so that
reading a scenario, or running one without an estimator, does not pay for it.
"""
from __future__ import annotations

import math

import numpy as np
from filterpy.kalman import ExtendedKalmanFilter
from numpy import dot
from scipy import linalg

from . import motion_model as model


class OdometryEKF(ExtendedKalmanFilter):
    """The EKF over ``[x, y, θ, v, ω]``; ``predict(u=(distance, turn, dt))`` advances the
    state by :func:`~wheelchair_sim.estimation.motion_model.advance` (m, rad, s)."""

    def predict_x(self, u=0):
        distance, turn, dt = u
        self.x = model.advance(self.x, distance, turn, dt)

    def update(self, z, HJacobian, Hx, R, residual=np.subtract):
        """filterpy's ``ExtendedKalmanFilter.update`` for a measurement ``z`` (an array) with
        its noise ``R`` (an array), the same operations in the same order, the Joseph form
        included, without the copies filterpy keeps for callers that read them (``z``,
        ``x_post``, ``P_post``: the pose filter reads none) and with ``S⁻¹`` of a
        one-dimensional measurement (the gyro's, 100 times a second) as its reciprocal, which is
        what LAPACK's inverse of a 1×1 matrix computes; a zero or non-finite ``S`` still goes
        to scipy's inverse, to fail as filterpy's update does."""
        H = HJacobian(self.x)
        PHT = dot(self.P, H.T)
        self.S = S = dot(H, PHT) + R
        if S.shape == (1, 1) and S[0, 0] != 0.0 and math.isfinite(S[0, 0]):
            self.SI = 1.0 / S
        else:
            self.SI = linalg.inv(S)
        self.K = PHT.dot(self.SI)
        self.y = residual(z, Hx(self.x))
        self.x = self.x + dot(self.K, self.y)
        I_KH = self._I - dot(self.K, H)
        self.P = dot(I_KH, self.P).dot(I_KH.T) + dot(self.K, R).dot(self.K.T)
        # filterpy's lazily computed figures of the last update, computed afresh when read
        self._log_likelihood = self._likelihood = self._mahalanobis = None
