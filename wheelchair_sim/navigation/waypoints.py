"""Way-points as the path the sequencer follows, and the chair's progress along it (paper §2.1).

The deliberative layer (:mod:`~wheelchair_sim.navigation.deliberative`) hands the sequencer
way-points: a scenario's route (the one the human intends) or a detour it planned round an
obstacle. This module turns them into what the sequencer consumes every ``ΔT``: a window of
reference configurations ``X^r(0) … X^r(M)`` ahead of the chair. The window starts at the point
of the path nearest the chair (searched near the previous one, so the chair's progress along
the path is monotonic and a path that passes close to itself is not confused) and advances at
the **pace**: the human's own commanded speed (so the human still sets how fast the team goes,
and stopping the stick stops the reference), or a fixed speed for autonomous runs. Past the
end, the window stays at the goal.

With no path to follow, the reference is where the human's signal alone would take the chair
(:func:`human_only_window`), so the ANM's best help is none and ``U = B_h U_h`` whatever ``R_a``.
"""
from __future__ import annotations

import math

import numpy as np

from .reference import ReferencePath, nearest_heading

_SAMPLE_SPACING = 0.02  # m between the path samples used to find the chair's progress
_SEARCH_BEHIND = 0.5  # m the progress may move back (the estimate jitters)
_SEARCH_AHEAD = 2.0  # m ahead searched at each call
_BEND_SPAN = 0.3  # m over which a path's curvature is averaged to find its bends
_PACE_SLOPE = 0.75  # of the human's pace, gained or lost per m along a regulated path
_CENTRED = 0.03  # m from a turn on the spot's centre at which the turn starts (the plan checked it there)


class WaypointPath:
    """A scenario's way-points as the DL's path, with the chair's progress along it."""

    def __init__(self, waypoints, start_heading: float | None = None) -> None:
        """``start_heading`` (rad): the path's tangent at the first way-point (a detour leaves
        along the chair's heading); None: along the first chord."""
        points = np.asarray(waypoints, dtype=float)
        # The ends' tangents along their chords: a natural spline's free ends swing wide of a
        # straight start (a detour ahead bends the first stretch the other way).
        first, last = points[1] - points[0], points[-1] - points[-2]
        if start_heading is None:
            start_heading = math.atan2(first[1], first[0])
        self.path = ReferencePath(points, start_heading=start_heading,
                                  end_heading=math.atan2(last[1], last[0]), straight_ends=True)
        count = max(2, int(math.ceil(self.path.length / _SAMPLE_SPACING)) + 1)
        self._s = np.linspace(0.0, self.path.length, count)
        self._samples = self.path.configurations(self._s)
        self.progress = 0.0  # m along the path
        self._slowdown = None  # the pace's factor at each sample (None: 1 everywhere)

    @property
    def samples(self) -> np.ndarray:
        """The path's configurations (n, 3) every 2 cm of arc, at which :meth:`regulate` asks."""
        return self._samples

    def regulate(self, slow_radius: float, least_pace: float = 0.25, where=None) -> None:
        """Slow the window in bends tighter than ``slow_radius`` m: its pace scaled by the
        bend's radius over it, down to ``least_pace`` of the human's (Nav2's regulated pure
        pursuit: a tight bend is driven slowly, not overshot); only where ``where`` (bool, at
        :attr:`samples`; None: everywhere) holds."""
        if not slow_radius > 0.0 or not 0.0 < least_pace <= 1.0:
            raise ValueError(f"slow_radius ({slow_radius}) must be > 0 and least_pace ({least_pace}) in (0, 1]")
        if where is not None:
            where = np.asarray(where, dtype=bool)
            if where.shape != self._s.shape:
                raise ValueError(f"where must hold one flag a sample ({self._s.size}), got {where.shape}")
        self._slowdown = _regulated(self._s, self._samples[:, 2], slow_radius, least_pace, where)

    @property
    def goal(self) -> np.ndarray:
        """The last way-point, ``[x, y]``."""
        return self.path.waypoints[-1]

    def locate(self, x: float, y: float) -> float:
        """Arc length of the path point nearest ``(x, y)`` near the last progress; updates it."""
        lo = np.searchsorted(self._s, self.progress - _SEARCH_BEHIND)
        hi = np.searchsorted(self._s, self.progress + _SEARCH_AHEAD) + 1
        window = self._samples[lo:hi, :2]
        nearest = int(np.argmin(np.sum((window - (x, y)) ** 2, axis=1)))
        self.progress = float(self._s[lo + nearest])
        return self.progress

    def deviation(self, x: float, y: float) -> float:
        """Distance from ``(x, y)`` to the nearest point of the whole path, m."""
        return float(np.sqrt(np.min(np.sum((self._samples[:, :2] - (x, y)) ** 2, axis=1))))

    def relocate(self, progress: float) -> None:
        """Put the chair's progress at ``progress`` m along the path (after it left the path)."""
        self.progress = float(min(max(progress, 0.0), self.path.length))

    def pace_factor(self, x: float, y: float) -> float:
        """The share (0 … 1] of the human's pace this path allows at the chair's progress nearest
        ``(x, y)`` (:meth:`regulate`; 1 where it is not regulated)."""
        if self._slowdown is None:
            return 1.0
        here = self.locate(x, y)
        last = len(self._s) - 1
        return float(self._slowdown[min(int(here / self.path.length * last), last)])

    def window(self, x: float, y: float, pace: float, dt: float, M: int,
               heading: float | None = None) -> np.ndarray:
        """``X^r(0) … X^r(M)``, shape (M+1, 3), from the chair's progress at ``pace`` m/s
        (``heading``, the chair's, is not needed: the path's tangent is the reference's)."""
        here = self.locate(x, y)
        if self._slowdown is None:
            s = here + max(pace, 0.0) * dt * np.arange(M + 1)
        else:
            s = np.empty(M + 1)
            s[0] = here
            last = len(self._s) - 1
            for k in range(M):
                factor = self._slowdown[min(int(s[k] / self.path.length * last), last)]
                s[k + 1] = s[k] + max(pace, 0.0) * dt * factor
        return self.path.configurations(np.minimum(s, self.path.length))


def human_only_window(pose: np.ndarray, u_h: np.ndarray, dt: float, M: int) -> np.ndarray:
    """Where the human's world-frame rates ``u_h`` held for ``M`` stages take ``pose``."""
    return pose + dt * np.arange(M + 1)[:, None] * u_h[None, :]


def on_branch(pose: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """``pose`` with its heading on the branch of the (unwrapped) reference's first heading."""
    return np.array([pose[0], pose[1], float(nearest_heading(pose[2], reference[0, 2]))])


def _regulated(s: np.ndarray, heading: np.ndarray, slow_radius: float, least_pace: float,
               where: np.ndarray | None) -> np.ndarray:
    """The pace's factor (0 … 1] at each of the arc lengths ``s`` (m) of a path of (unwrapped)
    ``heading``: the bend's radius over ``slow_radius`` where it is tighter and ``where`` holds
    (its curvature averaged over ``_BEND_SPAN``: a spline's centimetre wiggles are no bend), at
    least ``least_pace``, and changing by no more than ``_PACE_SLOPE`` a metre along the path
    (the chair slows before the bend and gathers speed after it, without a jolt)."""
    if len(s) < 2:
        return np.ones(len(s))
    step = float(s[1] - s[0])
    curvature = np.abs(np.gradient(heading, s))
    span = min(max(1, int(round(_BEND_SPAN / step))), len(s))  # numpy's "same" is the longer's length
    curvature = np.convolve(curvature, np.ones(span) / span, mode="same")
    factor = np.clip(1.0 / (np.maximum(curvature, 1e-9) * slow_radius), least_pace, 1.0)
    if where is not None:
        factor = np.where(where, factor, 1.0)
    rise = _PACE_SLOPE * step
    for k in range(len(factor) - 2, -1, -1):  # slow before the bend
        factor[k] = min(factor[k], factor[k + 1] + rise)
    for k in range(1, len(factor)):  # and gather speed after it
        factor[k] = min(factor[k], factor[k - 1] + rise)
    return factor


class SpotTurn:
    """A turn on the spot as the sequencer's path: the chair stays at ``centre`` (m) and turns
    to ``heading`` (rad), as a plan through a junction or a doorway may need where no forward
    arc fits (``docs/navigator.md``).

    Its window holds the centre and turns the reference heading from the chair's own toward
    ``heading`` at ``rate`` rad/s, in proportion to the human's push below ``full_pace`` m/s
    (the human still sets how fast the team goes: no push, no turn), once the chair is back
    at the centre (a plan laid while the chair rolled on starts there). It has no length: the
    goal check sees no way in along it, and the way after it is a :class:`WaypointPath`."""

    def __init__(self, centre, heading: float, rate: float, full_pace: float, tolerance: float = 0.05) -> None:
        self.centre = np.asarray(centre, dtype=float)[:2].copy()
        if not (np.all(np.isfinite(self.centre)) and math.isfinite(heading)):
            raise ValueError(f"a turn on the spot needs a finite centre and heading, got "
                             f"{self.centre.tolist()}, {heading}")
        if rate <= 0.0 or full_pace <= 0.0 or tolerance <= 0.0:
            raise ValueError(f"rate ({rate}), full_pace ({full_pace}) and tolerance ({tolerance}) must be > 0")
        self.heading, self.rate, self.full_pace, self.tolerance = float(heading), rate, full_pace, tolerance

    def remaining(self, heading: float) -> float:
        """rad still to turn from ``heading`` (signed, the shorter way)."""
        return math.remainder(self.heading - heading, 2 * math.pi)

    def done(self, heading: float) -> bool:
        """Whether the chair, heading ``heading``, has turned to within ``tolerance``."""
        return abs(self.remaining(heading)) <= self.tolerance

    def pace_factor(self, x: float, y: float) -> float:
        """1: the turn's own rate follows the human's push (:meth:`window`)."""
        return 1.0

    def deviation(self, x: float, y: float) -> float:
        """Distance from ``(x, y)`` to the centre, m."""
        return float(math.hypot(x - self.centre[0], y - self.centre[1]))

    def window(self, x: float, y: float, pace: float, dt: float, M: int,
               heading: float | None = None) -> np.ndarray:
        """``X^r(0) … X^r(M)``, shape (M+1, 3): the centre, the heading turning from the
        chair's ``heading`` (rad; None: already there)."""
        heading = self.heading if heading is None else float(heading)
        left = self.remaining(heading)
        rate = self.rate * min(1.0, max(pace, 0.0) / self.full_pace)
        if self.deviation(x, y) > _CENTRED:
            rate = 0.0  # the chair rolled on past the centre (or short of it): back there first
        turned = np.minimum(rate * dt * np.arange(M + 1), abs(left))
        window = np.empty((M + 1, 3))
        window[:, :2] = self.centre
        window[:, 2] = heading + math.copysign(1.0, left) * turned
        return window
