"""Maneuver recognition: which maneuver the human is driving, and how sure the DL is (paper §2.1).

The deliberative layer's Maneuver Recognition Module guesses the maneuver from the human
control signal and what is known of the obstacles, and hands its confidence down so the
sequencer can weigh the ANM's help (paper §2.1; ``R_a`` from the confidence). The paper names
the confusion to avoid: *getting close to an obstacle* versus *avoiding it*.

Method: a recursive Bayesian estimate over a fixed set of candidate maneuvers, the
multiple-hypothesis intention estimation of Carlson & Demiris (2010, *Increasing robotic
wheelchair safety with collaborative control*, ICRA) and the Bayesian plan recognition for
wheelchair driving of Demeester et al. (2008, *User-adapted plan recognition and user-adapted
shared control*, Autonomous Robots 24:193-211; Huntemann et al. 2007, the paper's ref. [12]).
The belief ``b(m)`` over the maneuvers ``m`` is carried from one update to the next by a
prediction (the human may change their mind: a leak toward uniform with time constant
``switch_time``) and a measurement update with a likelihood ``L(z | m)`` of the features ``z``,
tempered by the time since the last update so the estimate does not depend on the update rate
(derivation in ``docs/deliberative.md``)::

    b⁻(m) = (1 - λ) b(m) + λ / K,            λ = 1 - exp(-Δt / switch_time)
    b(m)  ∝ b⁻(m) · L(z | m) ^ (Δt / evidence_time)

The features ``z``, from the human's stick demand ``(v, ω)`` (body frame, m/s, rad/s) heard over
the last ``window`` seconds and the chair's pose ``(x, y, θ)`` (world frame, m, rad):

- speed ``v̄`` (window mean) and deceleration ``a`` (minus the least-squares slope of ``v``);
- the predicted human-only path: the latest demand rolled out at constant turn rate and
  speed (CTRV: an arc of curvature ``κ = ω / v``) for ``horizon`` seconds, at least
  ``min_lookahead`` metres;
- the distance ``s_c`` and time ``τ = s_c / v`` to the first collision along it, against a
  clearance function ``clearance(x, y) -> m`` (the DL's distance field, already inflated by the
  chair's footprint and margin, so ``<= 0`` is contact; it must take and give numpy arrays);
- the way round on each side: the smallest lateral offset (m) of a lane change off the
  predicted path, complete at the collision point and held ``pass_length`` beyond it, that
  keeps the clearance positive (geometric: the lanes ignore the chair's turning limits);
- how carefully the human drives: slowing (``a`` above ``slowing``) or creeping (``v̄`` below
  ``creep``), and where they would stop, ``v̄² / 2 max(a, brake)`` along the path;
- the known targets (``plant.world``'s ``Dock`` and ``Doorway``): how near a dock that stopping
  point lies, and whether (and how centred) the predicted
  path crosses a doorway's opening within the look-ahead.

Maneuvers (:class:`Maneuver`): the names of ``protocol.messages.Maneuver`` where it has them
(FREE_DRIVE, APPROACH_OBSTACLE, AVOID_LEFT, AVOID_RIGHT, PASS_DOOR); STOP (no way round) is not
in the DBC yet. Hysteresis: the reported maneuver changes only when another's belief beats
it by ``switch_margin`` for ``dwell`` seconds on end. A chair the human does not drive forward
(``v̄ < still_speed``) gives no evidence: the belief and the report hold.
"""
from __future__ import annotations

import enum
import math
from collections import deque
from dataclasses import dataclass, field
from typing import Callable, Iterable

import numpy as np
import pydantic

from .. import config
from ..config import ConfigError, StrictConfig
from ..plant.world import Dock, Doorway

Clearance = Callable[[np.ndarray, np.ndarray], np.ndarray]
Positive = pydantic.PositiveFloat


class Maneuver(enum.Enum):
    """The candidate maneuvers; names as ``protocol.messages.Maneuver`` where it has them."""

    FREE_DRIVE = "FREE_DRIVE"
    AVOID_LEFT = "AVOID_LEFT"
    AVOID_RIGHT = "AVOID_RIGHT"
    PASS_DOOR = "PASS_DOOR"
    APPROACH_OBSTACLE = "APPROACH_OBSTACLE"  # docking: slowing toward an obstacle on purpose
    STOP = "STOP"  # no way round: a dead end, a wall across the corridor (not in the DBC yet)


MANEUVERS = tuple(Maneuver)


class RecognitionConfig(StrictConfig):
    """The recognition's settings; times in s, lengths in m, rates in m/s, m/s², rad/s."""

    window: Positive = pydantic.Field(1.0, description="s of stick demand kept for speed and deceleration")
    horizon: Positive = pydantic.Field(4.0, description="s the human-only path is rolled out")
    min_lookahead: Positive = pydantic.Field(2.0, description="m rolled out at the least")
    path_step: Positive = pydantic.Field(0.05, description="m between samples of the path")
    pass_length: Positive = pydantic.Field(1.5, description="m a lane must stay free past the collision point")
    lane_offsets: tuple[Positive, ...] = pydantic.Field(
        (0.2, 0.4, 0.6, 0.8, 1.0, 1.2, 1.6, 2.0), description="m, lateral offsets tried each side")
    threat_time: Positive = pydantic.Field(3.0, description="s to collision at which a threat is even odds")
    threat_spread: Positive = pydantic.Field(0.5, description="s, softness of the threat")
    slowing: Positive = pydantic.Field(0.08, description="m/s², deceleration at even odds of slowing on purpose")
    slowing_spread: Positive = pydantic.Field(0.03, description="m/s², softness of the slowing")
    creep: Positive = pydantic.Field(0.25, description="m/s at even odds of a careful creep")
    creep_spread: Positive = pydantic.Field(0.05, description="m/s, softness of the creep")
    brake: Positive = pydantic.Field(0.5, description="m/s², the least deceleration a careful human stops with")
    stop_tolerance: Positive = pydantic.Field(0.3, description="m past the obstacle a stop still counts as short of it")
    dock_radius: Positive = pydantic.Field(0.5, description="m, σ of the stop point's distance to a dock")
    turn_scale: Positive = pydantic.Field(0.1, description="rad/s of the human's turn worth one unit of side preference")
    room_scale: Positive = pydantic.Field(0.2, description="m of lateral room worth one unit of side preference")
    keep_right: pydantic.confloat(ge=0.0) = pydantic.Field(
        0.5, description="units of side preference to the right where nothing else tells the "
                         "sides apart (keep right, as the paper's figures do): an obstacle dead "
                         "ahead is not passed on the side a millimetre of drift picks")
    still_speed: Positive = pydantic.Field(0.05, description="m/s below which the demand says nothing")
    likelihood_floor: float = pydantic.Field(0.02, gt=0.0, lt=1.0, description="no maneuver is ever impossible")
    evidence_time: Positive = pydantic.Field(0.3, description="s of steady evidence that multiply the odds by L")
    switch_time: Positive = pydantic.Field(4.0, description="s, mean time the human keeps a maneuver")
    switch_margin: float = pydantic.Field(0.2, ge=0.0, lt=1.0, description="belief a challenger must lead by")
    dwell: float = pydantic.Field(0.5, ge=0.0, description="s the challenger must lead for")


@dataclass(frozen=True)
class Features:
    """What one update saw; ``inf`` where there is none (no collision, no way round)."""

    speed: float  # m/s, window mean of the demanded v
    deceleration: float  # m/s², minus the least-squares slope of v over the window
    turn_rate: float  # rad/s, window mean of the demanded ω
    distance_to_collision: float  # m along the predicted path
    time_to_collision: float  # s at the current speed
    room_left: float  # m, smallest free lane-change offset to the left
    room_right: float  # m, to the right
    stop_distance: float  # m, v̄² / 2 max(a, brake): where a careful human would stop
    dock: str | None  # the dock nearest that stop point
    dock_distance: float  # m from the stop point to it
    doorway: str | None  # the doorway the predicted path crosses
    door_miss: float  # m, where it crosses the opening, from its centre
    path: np.ndarray = field(repr=False)  # (n, 3) x, y, θ of the predicted human-only path


@dataclass(frozen=True)
class Recognition:
    """The reported maneuver, the belief in it (0 … 1), the whole belief and the features."""

    maneuver: Maneuver | None
    confidence: float
    belief: dict[Maneuver, float]
    features: Features | None


def _sigmoid(x: float) -> float:
    return 0.5 * (1.0 + math.tanh(0.5 * x)) if math.isfinite(x) else (1.0 if x > 0 else 0.0)


def ctrv_path(pose, v: float, omega: float, length: float, step: float) -> np.ndarray:
    """The arc a constant ``(v, ω)`` drives from ``pose``: (n, 3) ``x, y, θ`` every ``step`` m.

    Curvature ``κ = ω / v``; exact for any ``κ`` (the chord is ``s · sinc(κ s / 2)``, so the
    straight line is no special case).
    """
    x0, y0, theta0 = (float(value) for value in pose)
    kappa = omega / v
    s = np.linspace(0.0, length, max(2, int(math.ceil(length / step)) + 1))
    half_turn = 0.5 * kappa * s
    chord = s * np.sinc(half_turn / math.pi)
    return np.column_stack([x0 + chord * np.cos(theta0 + half_turn),
                            y0 + chord * np.sin(theta0 + half_turn), theta0 + kappa * s])


class ManeuverRecognizer:
    """The recursive Bayesian maneuver estimate with hysteresis; one per chair.

    Feed it the stick demand as it comes (:meth:`hear`, any rate) and ask it at the DL's rate
    (:meth:`recognise`); :meth:`update` does both at once.
    """

    def __init__(self, settings: RecognitionConfig | dict | None = None,
                 targets: Iterable[Dock | Doorway] = ()) -> None:
        if isinstance(settings, RecognitionConfig):
            self.config = settings
        else:
            self.config = config.validate(RecognitionConfig, settings or {}, "recognition")
        self.docks = [t for t in targets if isinstance(t, Dock)]
        self.doorways = [t for t in targets if isinstance(t, Doorway)]
        self.belief = np.full(len(MANEUVERS), 1.0 / len(MANEUVERS))
        self.current: Maneuver | None = None
        self._demand: deque[tuple[float, float, float]] = deque()
        self._last_time: float | None = None
        self._challenger: Maneuver | None = None
        self._challenged_since = 0.0

    # --- the human's signal -------------------------------------------------------------
    def hear(self, t: float, v: float, omega: float) -> None:
        """One stick demand at time ``t`` (s): forward speed ``v`` (m/s), turn rate ``ω`` (rad/s)."""
        if not all(isinstance(x, (int, float)) and math.isfinite(x) for x in (t, v, omega)):
            _finite("demand", (t, v, omega))  # says what is wrong (numpy scalars pass here)
        if self._demand and t < self._demand[-1][0]:
            raise ConfigError(f"demand time {t!r} is before the last one heard ({self._demand[-1][0]!r})")
        self._demand.append((float(t), float(v), float(omega)))
        while self._demand[0][0] < t - self.config.window:
            self._demand.popleft()

    def intent(self, window: float | None = None) -> tuple[float, float]:
        """The demand over the last ``window`` seconds (None: the recognizer's ``window``),
        ``(v̄, ω̄)`` (m/s, rad/s; means): what the human asks for, without a tremor's or a
        twitch's moment; (0, 0) before any."""
        if not self._demand:
            return 0.0, 0.0
        since = self._demand[-1][0] - (self.config.window if window is None else window)
        recent = [(v, omega) for t, v, omega in self._demand if t >= since - 1e-9]
        return (float(np.mean([v for v, _ in recent])), float(np.mean([omega for _, omega in recent])))

    def update(self, t: float, pose, v: float, omega: float, clearance: Clearance) -> Recognition:
        """:meth:`hear` the demand, then :meth:`recognise` at ``pose``."""
        self.hear(t, v, omega)
        return self.recognise(t, pose, clearance)

    # --- the estimate -------------------------------------------------------------------
    def recognise(self, t: float, pose, clearance: Clearance) -> Recognition:
        """The maneuver at time ``t`` (s) from the chair's ``pose`` ``(x, y, θ)`` (m, m, rad)."""
        _finite("pose", pose, count=3)
        _finite("time", (t,))
        if not self._demand:
            raise ConfigError("recognise before any demand was heard")
        c = self.config
        dt = 0.0 if self._last_time is None else min(max(t - self._last_time, 0.0), 1.0)
        self._last_time = float(t)
        features = self.features(pose, clearance)
        if features.speed >= c.still_speed and dt > 0.0:
            leak = 1.0 - math.exp(-dt / c.switch_time)
            prior = (1.0 - leak) * self.belief + leak / len(MANEUVERS)
            posterior = prior * self.likelihoods(features) ** (dt / c.evidence_time)
            self.belief = posterior / posterior.sum()
        self._hold_or_switch(float(t))
        belief = dict(zip(MANEUVERS, (float(b) for b in self.belief)))
        confidence = belief[self.current] if self.current is not None else 0.0
        return Recognition(self.current, confidence, belief, features)

    def _hold_or_switch(self, t: float) -> None:
        c = self.config
        best = MANEUVERS[int(np.argmax(self.belief))]
        if self.current is None:  # the first guess, once the human drives, needs no margin
            self.current = best if self._demand_moving() else None
            return
        if best == self.current:
            self._challenger = None
            return
        lead = self.belief[MANEUVERS.index(best)] - self.belief[MANEUVERS.index(self.current)]
        if lead < c.switch_margin:
            self._challenger = None
            return
        if best != self._challenger:
            self._challenger, self._challenged_since = best, t
        if t - self._challenged_since >= c.dwell:
            self.current, self._challenger = best, None

    def _demand_moving(self) -> bool:
        return float(np.mean([v for _, v, _ in self._demand])) >= self.config.still_speed

    def likelihoods(self, z: Features) -> np.ndarray:
        """``L(z | m)`` for each maneuver, in :data:`MANEUVERS` order (each in [floor, 1])."""
        c = self.config
        ahead = 1.0 if math.isfinite(z.distance_to_collision) else 0.0
        threat = ahead * _sigmoid((c.threat_time - z.time_to_collision) / c.threat_spread)
        # careful: slowing down, or already creeping (a creeping chair stops where it likes)
        careful = max(_sigmoid((z.deceleration - c.slowing) / c.slowing_spread),
                      _sigmoid((c.creep - z.speed) / c.creep_spread))
        stops_short = _sigmoid((z.distance_to_collision + c.stop_tolerance - z.stop_distance)
                               / c.stop_tolerance)
        dock_near = careful * math.exp(-0.5 * (z.dock_distance / c.dock_radius) ** 2)
        purposeful = max(careful * stops_short * ahead, dock_near)
        door = self._door_likelihood(z)
        way_left, way_right = math.isfinite(z.room_left), math.isfinite(z.room_right)
        blocked = ahead * (0.0 if (way_left or way_right) else 1.0)
        room_left, room_right = (min(room, 3.0) for room in (z.room_left, z.room_right))
        prefer_left = _sigmoid(z.turn_rate / c.turn_scale + (room_right - room_left) / c.room_scale
                               - c.keep_right)
        avoid = threat * (1.0 - purposeful) * (1.0 - door)
        raw = {
            Maneuver.FREE_DRIVE: (1.0 - threat) * (1.0 - purposeful) * (1.0 - door) * (1.0 - blocked),
            Maneuver.AVOID_LEFT: avoid * way_left * prefer_left,
            Maneuver.AVOID_RIGHT: avoid * way_right * (1.0 - prefer_left),
            Maneuver.PASS_DOOR: door,
            Maneuver.APPROACH_OBSTACLE: purposeful * max(1.0 - blocked, dock_near) * (1.0 - door),
            Maneuver.STOP: blocked * (1.0 - dock_near) * (1.0 - door),
        }
        floor = c.likelihood_floor
        return np.array([floor + (1.0 - floor) * raw[m] for m in MANEUVERS])

    def _door_likelihood(self, z: Features) -> float:
        if z.doorway is None:
            return 0.0
        doorway = next(d for d in self.doorways if d.name == z.doorway)
        return math.exp(-0.5 * (z.door_miss / (doorway.width / 4)) ** 2)

    # --- the features -------------------------------------------------------------------
    def features(self, pose, clearance: Clearance) -> Features:
        """The features of the demand heard so far at ``pose``, against ``clearance``."""
        c = self.config
        times, speeds, turns = (np.array(column) for column in zip(*self._demand))
        speed, turn_rate = float(speeds.mean()), float(turns.mean())
        deceleration = -float(np.polyfit(times - times[-1], speeds, 1)[0]) if np.ptp(times) > 0 else 0.0
        v_now, omega_now = self._demand[-1][1], self._demand[-1][2]
        v_roll = max(v_now, c.still_speed)
        lookahead = max(v_roll * c.horizon, c.min_lookahead)
        path = ctrv_path(pose, v_roll, omega_now, lookahead + c.pass_length, c.path_step)
        s = np.linspace(0.0, lookahead + c.pass_length, len(path))
        free = _clearance(clearance, path[:, 0], path[:, 1]) > 0.0
        inside = s <= lookahead
        hits = np.flatnonzero(~free & inside)
        s_c = float(s[hits[0]]) if hits.size else math.inf
        room_left = room_right = math.inf
        if hits.size:
            room_left = self._room(path, s, s_c, +1.0, clearance)
            room_right = self._room(path, s, s_c, -1.0, clearance)
        stop_distance = max(speed, 0.0) ** 2 / (2.0 * max(deceleration, c.brake))
        dock, dock_distance = self._nearest_dock(path, s, stop_distance)
        doorway, door_miss = self._doorway_crossed(path[inside])
        return Features(speed, deceleration, turn_rate, s_c, s_c / v_roll, room_left, room_right,
                        stop_distance, dock, dock_distance, doorway, door_miss, path[inside])

    def _room(self, path, s, s_c, side, clearance) -> float:
        """The smallest lane-change offset to ``side`` (+1 left, -1 right) that stays free."""
        reach = s <= s_c + self.config.pass_length
        u = np.clip(s[reach] / max(s_c, self.config.path_step), 0.0, 1.0)
        ramp = u * u * (3.0 - 2.0 * u)  # smoothstep: no offset at the chair, all of it at s_c
        normal = np.column_stack([-np.sin(path[reach, 2]), np.cos(path[reach, 2])])
        offsets = np.asarray(self.config.lane_offsets, dtype=float)
        lanes = path[None, reach, :2] + (side * offsets[:, None] * ramp[None, :])[:, :, None] * normal[None]
        free = np.all(_clearance(clearance, lanes[..., 0], lanes[..., 1]) > 0.0, axis=1)  # all lanes at once
        return float(offsets[np.argmax(free)]) if free.any() else math.inf

    def _nearest_dock(self, path, s, stop_distance) -> tuple[str | None, float]:
        if not self.docks:
            return None, math.inf
        stop = path[min(int(np.searchsorted(s, stop_distance)), len(path) - 1), :2]
        distances = [math.dist(stop, (d.x, d.y)) for d in self.docks]
        nearest = int(np.argmin(distances))
        return self.docks[nearest].name, float(distances[nearest])

    def _doorway_crossed(self, path) -> tuple[str | None, float]:
        """The first doorway whose line the path crosses (through or beside the opening)."""
        best: tuple[str | None, float, int] = (None, math.inf, len(path))
        for doorway in self.doorways:
            along = np.array([math.cos(doorway.theta), math.sin(doorway.theta)])
            across = np.array([-along[1], along[0]])
            offset = path[:, :2] - (doorway.x, doorway.y)
            side = offset @ along
            crossings = np.flatnonzero(np.sign(side[:-1]) != np.sign(side[1:]))
            if crossings.size and crossings[0] < best[2]:
                miss = abs(float(offset[crossings[0]] @ across))
                if miss < doorway.width:  # beyond a door's width from it is not "through it"
                    best = (doorway.name, miss, int(crossings[0]))
        return best[0], best[1]


def _clearance(clearance: Clearance, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    values = np.asarray(clearance(x, y), dtype=float)
    if values.shape != x.shape:
        raise ConfigError(f"clearance(x, y) must give one value per point, got shape {values.shape} for {x.shape}")
    return values


def _finite(name: str, values, count: int | None = None) -> None:
    try:
        array = np.asarray(values, dtype=float).ravel()
    except (TypeError, ValueError):
        raise ConfigError(f"{name} must be real numbers, got {values!r}") from None
    if count is not None and array.size != count:
        raise ConfigError(f"{name} must be {count} numbers, got {values!r}")
    if not np.all(np.isfinite(array)):
        raise ConfigError(f"{name} contains NaN or infinity: {values!r}")
