"""The authority curve: how the deliberative layer's confidence in its maneuver sets ``R_a``,
the weight on the autonomous module's effort (paper §2.1), and what share of the human's push
that leaves him (``docs/shared_control.md``).

:class:`ConfidenceCurve` maps the confidence to the ``R_a`` level; :class:`Authority` hands it
down as the layer does, every decision: the confidence held against a fast fall (hysteresis),
rounded to a few levels (each level's Riccati sweep is computed once), or a fixed level for the
presets; :func:`human_authority` measures what a law leaves the human.
"""
from __future__ import annotations

import math
from typing import TYPE_CHECKING, Literal

import numpy as np
import pydantic

from ..config import ConfigError, StrictConfig

if TYPE_CHECKING:
    from .sequencer import Sequencer


class ConfidenceCurve(StrictConfig):
    """How the DL's confidence ``c`` in its maneuver sets ``R_a = level(c) · I`` (paper §2.1).

    The paper's channel from the deliberative to the sequencer layer: "a large value of R_a
    will indicate that the confidence of the way-point sequence is low". The level falls
    monotonically from ``no_confidence`` (c = 0, default the manual preset 1e6) to
    ``full_confidence`` (c = 1, default the autonomous preset 0.01), along ``log R_a``:

    - ``log_linear``: ``log R_a`` linear in ``c``, so each step in confidence scales ``R_a`` by
      the same factor (``c = 0.5`` is the geometric middle, 100 with the presets);
    - ``logistic``: ``log R_a`` follows a logistic in ``c`` of slope ``steepness`` centred on
      ``midpoint``, rescaled to meet both ends exactly: little change at low and high
      confidence, the hand-over concentrated around ``midpoint``.

    The curve (values at c = 0, 0.25, 0.5, 0.75, 1) and what each level leaves the human are in
    ``docs/shared_control.md``.
    """

    no_confidence: pydantic.PositiveFloat = pydantic.Field(
        1e6, description="R_a level at confidence 0 (the manual preset)")
    full_confidence: pydantic.PositiveFloat = pydantic.Field(
        0.01, description="R_a level at confidence 1 (the autonomous preset)")
    curve: Literal["log_linear", "logistic"] = "log_linear"
    midpoint: pydantic.confloat(gt=0.0, lt=1.0) = pydantic.Field(
        0.5, description="logistic: the confidence at which log R_a is half way")
    steepness: pydantic.PositiveFloat = pydantic.Field(
        10.0, description="logistic: slope of the logistic at its midpoint, per unit confidence")

    @pydantic.model_validator(mode="after")
    def _falls(self) -> "ConfidenceCurve":
        if not self.full_confidence < self.no_confidence:
            raise ValueError(
                f"full_confidence ({self.full_confidence:g}) must be below no_confidence "
                f"({self.no_confidence:g}): more confidence must mean a lighter penalty on the ANM")
        return self

    def _share(self, c: float) -> float:
        """How far along from ``no_confidence`` to ``full_confidence`` (in log R_a) ``c`` is."""
        if self.curve == "log_linear":
            return c

        def logistic(x: float) -> float:
            return 1.0 / (1.0 + math.exp(-self.steepness * (x - self.midpoint)))

        low, high = logistic(0.0), logistic(1.0)
        return (logistic(c) - low) / (high - low)

    def level(self, confidence: float) -> float:
        """The ``R_a`` level at ``confidence`` in [0, 1]."""
        c = _confidence(confidence)
        low, high = math.log10(self.full_confidence), math.log10(self.no_confidence)
        return float(10.0 ** (high + self._share(c) * (low - high)))

    def weight(self, confidence: float, m_a: int = 3) -> np.ndarray:
        """``R_a`` (m_a × m_a) at ``confidence`` in [0, 1]."""
        return self.level(confidence) * np.eye(_positive_int("m_a", m_a))


def _confidence(value) -> float:
    try:
        c = float(value)
    except (TypeError, ValueError):
        raise ConfigError(f"confidence must be a number in [0, 1], got {value!r}") from None
    if not (0.0 <= c <= 1.0):
        raise ConfigError(f"confidence must be in [0, 1], got {value!r}")
    return c


def weight_from_confidence(confidence: float, m_a: int = 3,
                           curve: ConfidenceCurve | None = None) -> np.ndarray:
    """``R_a`` from the DL's confidence in its maneuver (paper §2.1), 0 (none) … 1 (full).

    ``curve`` (default: log-linear from the manual preset at 0 to the autonomous one at 1,
    ``R_a = 1e6^(1-c) · 0.01^c · I``) is a :class:`ConfidenceCurve`.
    """
    return (curve or ConfidenceCurve()).weight(confidence, m_a)


def human_authority(sequencer: Sequencer) -> np.ndarray:
    """The human's authority under ``sequencer``'s law: per human input, the share of the
    human's push that reaches the plan's first stage, shape (m_h,).

    For input ``j`` with column ``b_j = B_h(0)[:, j]`` (the human's own push per unit of
    ``U_h_j``), ``α_j = b_j^T (∂U(0)/∂U_h_j) / |b_j|²``, with ``U_h`` held over the horizon as
    the navigation node plans (the paper's assumption 2). ``U(0)`` is affine in ``U_h``, so the
    derivative is the plan for a unit push from ``X(0) = 0`` along ``X^r = 0``, exactly. 1: the
    human's step passes whole (``U_a`` does not answer it, manual); 0: the ANM cancels it
    (autonomous); below 0 the ANM over-corrects. With ``kinematic_model`` and ``Q_a``, ``R_a``
    multiples of ``I`` the three inputs (x, y, θ rates) have the same figure.
    """
    M, n = sequencer.M, sequencer.n
    B_h = sequencer.B_h[0]
    authority = np.empty(sequencer.m_h)
    for j in range(sequencer.m_h):
        push = np.zeros(sequencer.m_h)
        push[j] = 1.0
        first_stage = sequencer.plan(np.zeros((M + 1, n)), push, np.zeros(n)).U[0]
        own = B_h[:, j]
        scale = float(own @ own)
        authority[j] = float(own @ first_stage) / scale if scale > 0.0 else 0.0
    return authority


class Authority:
    """The ``R_a`` level a decision hands down (see the module): ``level`` fixed (a preset, an
    explicit ``r_a``), else from ``curve`` at the confidence rounded to ``step``, which falls no
    faster than ``fall`` per second from the last decision's (it rises at once)."""

    def __init__(self, curve: ConfidenceCurve, step: float, fall: float, level: float | None = None) -> None:
        self.curve, self.step, self.fall, self.fixed = curve, step, fall, level
        self._held = (0.0, -math.inf)  # the last decision's confidence, and when (s)

    def level(self, confidence: float) -> float:
        """The ``R_a`` level at ``confidence`` in [0, 1] (rounded to ``step``)."""
        if self.fixed is not None:
            return self.fixed
        return self.curve.level(min(1.0, round(confidence / self.step) * self.step))

    def hold(self, t: float, confidence: float) -> float:
        """``confidence`` at time ``t`` (s) falling no faster than ``fall`` per second from the
        last decision's: the hysteresis that keeps ``R_a`` from flicking between the ANM and
        the human when the recognizer's belief flickers."""
        last, then = self._held
        if math.isfinite(then) and t > then:
            confidence = max(confidence, last - self.fall * (t - then))
        self._held = (confidence, t)
        return confidence


def _positive_int(name: str, value) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise ValueError(f"{name} must be a positive integer, got {value!r}")
    return int(value)
