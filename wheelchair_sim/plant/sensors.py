"""The chair's sensors as a real chair has them: wheel encoders and a planar IMU.

Both are plain models fed with ground truth by the plant; neither knows pybullet.

Encoder
    An incremental encoder on each drive wheel: ``ticks_per_rev`` counts per wheel revolution,
    counting up when the wheel turns the chair forward. The count is the wheel angle quantised
    down (floor) to whole ticks, an unbounded signed integer.

IMU
    A MEMS IMU on ``base_link`` (the drive axle midpoint) reporting, in the body frame
    (REP 103: x forward, y left, z up):

    - yaw rate ``ω_z`` (rad/s, counter-clockwise positive);
    - forward and lateral specific force ``f_x``, ``f_y`` (m/s²), i.e. ``Rᵀ (a − g)`` with
      ``g = (0, 0, −9.81)``, so a tilted chair sees gravity, as a real accelerometer does.

    Like a real part behind its decimation filter, each sample is the mean of the true values
    over the physics steps since the previous sample (integrate and dump), plus

    - a bias: a constant ``*_bias`` and, optionally, a random walk of ``*_bias_walk``
      (units per √s), both seeded;
    - white noise of spectral density ``*_noise_density`` (units per √Hz); a sample at rate
      ``f`` carries a standard deviation of ``density · √f``. The rate is not the part's
      setting but how often it is read: the plant node reads it at the IMU frame's DBC rate;
    - saturation at the part's full scale (``*_range``: a collision's spike reads full scale)
      and quantisation to its resolution (``*_resolution``, one LSB; 0 = none).
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import pydantic

from ..config import StrictConfig

NonNegative = pydantic.NonNegativeFloat


class EncoderConfig(StrictConfig):
    ticks_per_rev: pydantic.PositiveInt = 4096


class ImuConfig(StrictConfig):
    """A consumer MEMS IMU (figures of a typical 16-bit part set to gyro ±250 °/s, accel ±2 g).

    How often it is sampled is the reader's (:class:`Imu`'s ``rate_hz``), not the part's."""

    gyro_noise_density: NonNegative = pydantic.Field(8.7e-5, description="rad/s/√Hz (0.005 °/s/√Hz)")
    gyro_bias: float = pydantic.Field(1.5e-5, description="rad/s (about 3 °/h)")
    gyro_bias_walk: NonNegative = pydantic.Field(0.0, description="rad/s/√s")
    gyro_resolution: NonNegative = pydantic.Field(1.33e-4, description="rad/s per LSB")
    gyro_range: pydantic.PositiveFloat = pydantic.Field(4.36, description="rad/s full scale (250 °/s)")
    accel_noise_density: NonNegative = pydantic.Field(1.5e-3, description="m/s²/√Hz (150 µg/√Hz)")
    accel_bias: float = pydantic.Field(0.02, description="m/s², both axes")
    accel_bias_walk: NonNegative = pydantic.Field(0.0, description="m/s²/√s")
    accel_resolution: NonNegative = pydantic.Field(6.0e-4, description="m/s² per LSB")
    accel_range: pydantic.PositiveFloat = pydantic.Field(19.6, description="m/s² full scale (2 g)")

    def noiseless(self) -> "ImuConfig":
        """The same part with no noise and no bias (quantisation stays)."""
        return self.model_copy(update=dict(
            gyro_noise_density=0.0, gyro_bias=0.0, gyro_bias_walk=0.0,
            accel_noise_density=0.0, accel_bias=0.0, accel_bias_walk=0.0))

    def gyro_sigma(self, rate_hz: float) -> float:
        """Standard deviation of the gyro's white noise on one sample at ``rate_hz``, rad/s."""
        return self.gyro_noise_density * math.sqrt(rate_hz)

    def accel_sigma(self, rate_hz: float) -> float:
        """Standard deviation of the accelerometer's white noise on one sample at ``rate_hz``, m/s²."""
        return self.accel_noise_density * math.sqrt(rate_hz)


_TURN = 2 * math.pi  # rad in a revolution


def encoder_ticks(wheel_angle: float, ticks_per_rev: int) -> int:
    """The count of an encoder whose wheel has turned ``wheel_angle`` radians since zero."""
    return math.floor(wheel_angle * ticks_per_rev / _TURN)


def quantise(value: float, resolution: float, full_scale: float = math.inf) -> float:
    """``value`` saturated at ±``full_scale`` and rounded to the nearest multiple of
    ``resolution`` (unchanged when 0), as a sensor's converter reports it."""
    # max(-full_scale, min(full_scale, value)), NaN included, without the builtins' calls
    value = value if value < full_scale else full_scale
    value = value if value > -full_scale else -full_scale
    return round(value / resolution) * resolution if resolution > 0 else value


class ImuSample(NamedTuple):
    """One IMU reading in the body frame; ``time`` is the simulated time of the sample, s.

    A named tuple, as cheap to make as a reading is frequent."""

    time: float
    yaw_rate: float
    accel_forward: float
    accel_lateral: float


class Imu:
    """Integrate-and-dump IMU model; the plant calls :meth:`accumulate` once per physics step
    and :meth:`sample` ``rate_hz`` times a second (Hz; it sets the noise of one sample).

    Each sample takes one row of six standard normal draws (gyro noise, two accelerometer
    noises, three bias-walk steps) whatever the configuration, so two runs with one seed and
    different noise figures see the same underlying random numbers.
    """

    _BLOCK = 512  # samples' worth of random numbers drawn at once (numpy is slow one by one)

    def __init__(self, config: ImuConfig, rng: np.random.Generator, rate_hz: float) -> None:
        if not (math.isfinite(rate_hz) and rate_hz > 0):
            raise ValueError(f"IMU sample rate must be a positive number of Hz, not {rate_hz!r}")
        self.config = config
        self.rate_hz = rate_hz
        self._gyro_sigma = config.gyro_sigma(rate_hz)
        self._accel_sigma = config.accel_sigma(rate_hz)
        walk = math.sqrt(1.0 / rate_hz)  # √s between samples: a bias walk's step per normal draw
        self._gyro_walk = config.gyro_bias_walk * walk
        self._accel_walk = config.accel_bias_walk * walk
        self._rng = rng
        self._gyro_bias = config.gyro_bias
        self._accel_bias = [config.accel_bias, config.accel_bias]
        self._sums = [0.0, 0.0, 0.0]
        self._steps = 0
        self._normals: list[list[float]] = []

    def accumulate(self, yaw_rate: float, accel_forward: float, accel_lateral: float) -> None:
        """Add one physics step's true values."""
        sums = self._sums
        sums[0] += yaw_rate
        sums[1] += accel_forward
        sums[2] += accel_lateral
        self._steps += 1

    def sample(self, time: float) -> ImuSample:
        """The reading due now: the mean since the last sample, with bias, noise and LSB."""
        c = self.config
        steps = self._steps or 1
        sums = self._sums
        self._sums = [0.0, 0.0, 0.0]
        self._steps = 0
        normals = self._normals
        if not normals:
            normals = self._normals = self._rng.standard_normal((self._BLOCK, 6)).tolist()[::-1]
        n_gyro, n_fwd, n_lat, w_gyro, w_fwd, w_lat = normals.pop()
        accel_walk, accel_bias, accel_sigma = self._accel_walk, self._accel_bias, self._accel_sigma
        self._gyro_bias = gyro_bias = self._gyro_bias + self._gyro_walk * w_gyro
        accel_bias[0] += accel_walk * w_fwd
        accel_bias[1] += accel_walk * w_lat
        return ImuSample(
            time,
            quantise(sums[0] / steps + gyro_bias + self._gyro_sigma * n_gyro,
                     c.gyro_resolution, c.gyro_range),
            quantise(sums[1] / steps + accel_bias[0] + accel_sigma * n_fwd,
                     c.accel_resolution, c.accel_range),
            quantise(sums[2] / steps + accel_bias[1] + accel_sigma * n_lat,
                     c.accel_resolution, c.accel_range),
        )
