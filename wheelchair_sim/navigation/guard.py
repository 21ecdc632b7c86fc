"""The guard: the sequencer's plan cut short before it closes in on an obstacle or a mover's way.

**The guard** (every mode but manual): the sequencer's plan ``X(1) … X(M)`` is cut where the
footprint rectangle (its outline, :func:`~wheelchair_sim.navigation.planner.outline_clearance`)
comes within ``guard_margin`` of an obstacle the grid holds while getting closer (off the map counts as free here: the guard stops the chair at obstacles, not at the
map's edge; stages that move away from an obstacle are never cut, so the chair can always
back off): the cut plan stands at its last clear stage, and the execution layer brakes to it on a
braking curve.
**Movers** (:attr:`Guard.movers`, the lidar's tracks,
:mod:`~wheelchair_sim.navigation.tracks`; a node that keeps them sets it) are no part of the
grid: stage ``k`` of the plan (``k·ΔT`` ahead) is also cut where the outline comes within the
margin of a mover's **swept band** from that time on (its centre's way over
``mover_horizon`` s at constant velocity, to a wall and back from it: it may turn back there;
:meth:`Guard._mover_gaps`), closer than the chair standing at ``X(0)`` would be.
The chair so stops short of a crossing person's way and goes on once it is clear: it yields,
where the recognizer, which never sees a mover, lays no detour round them (going round
someone who walks across the chair's way is going behind them, where they came from).

Where driving on closes in but the plan's turn alone does not, the guard holds the position
and keeps the turn (the chair stands and turns into a junction's branch, ``docs/navigator.md``).
The deliberative layer sets the margin of each decision (``guard_margin``, ``dock_margin``,
``door_margin``).
"""
from __future__ import annotations

import math

import numpy as np

from ..plant.chair import DriveGeometry
from .occupancy import OccupancyGrid
from .planner import footprint_outline, outline_clearance
from .tracks import MoverTracker, MovingDisc

_OUTLINE_SPACING = 0.1  # m between the guard's points on the footprint's outline (a post is wider)


class Guard:
    """The guard of one chair on one grid (see the module); ``mover_horizon`` (s) of a mover's
    way ahead that it keeps the chair out of."""

    def __init__(self, grid: OccupancyGrid, chair: DriveGeometry, mover_horizon: float) -> None:
        self.grid, self.chair, self.mover_horizon = grid, chair, mover_horizon
        self.movers: MoverTracker | None = None  # the lidar's tracks, when a node keeps them
        self.yields = 0  # plans cut for a mover's way
        # since when (s) every plan has been cut at its first stage: the chair held where it
        # stands (None: it is not); the deliberative layer lays its way afresh from there
        self.holding_since: float | None = None

    def cut(self, X: np.ndarray, margin: float | None, time: float | None = None,
              period: float = 0.1) -> tuple[np.ndarray, tuple[float, float] | None]:
        """The plan ``X`` (M+1, 3; stage k at ``time + k·period`` s) cut where the footprint
        comes within ``margin`` m of an obstacle while getting closer, or of a mover's way
        (:meth:`_mover_gaps`) closer than standing at ``X[0]`` would; and where it must halt
        (None: not cut)."""
        X, halt = self._cut(X, margin, time, period)
        held = halt is not None and math.dist(halt, (float(X[0, 0]), float(X[0, 1]))) < 1e-9
        if not held or time is None:
            self.holding_since = None
        elif self.holding_since is None:
            self.holding_since = time
        return X, halt

    def held_for(self, time: float) -> float:
        """How long (s) to ``time`` every plan has been cut at its first stage (0: not held)."""
        return 0.0 if self.holding_since is None else time - self.holding_since

    def _cut(self, X: np.ndarray, margin: float | None, time: float | None,
             period: float) -> tuple[np.ndarray, tuple[float, float] | None]:
        if margin is None:
            return X, None
        failing = np.zeros(len(X) - 1, dtype=bool)
        reach = float(np.max(np.hypot(X[:, 0] - X[0, 0], X[:, 1] - X[0, 1]))) + self.chair.circumscribed_radius
        if self.grid.clearance(X[0, 0], X[0, 1], math.inf) <= reach + margin:
            # an obstacle within the plan's reach: the outline's check (else one lookup is enough)
            gaps = np.minimum(outline_clearance(self.grid, self.chair, X, _OUTLINE_SPACING, outside=math.inf), 1e9)
            failing |= (gaps[1:] < margin) & (np.diff(gaps) < 0)
        discs = self.movers.movers(time) if self.movers is not None and time is not None else []
        yielding = False
        for disc in discs:
            gaps, standing = self._mover_gaps(X, disc, period, reach + margin)
            if gaps is not None:
                cut = (gaps[1:] < margin) & (gaps[1:] < standing[1:] - 1e-9)
                yielding |= bool(cut.any()) and not failing[:int(np.argmax(cut)) + 1].any()
                failing |= cut
        if not failing.any():
            return X, None
        self.yields += yielding
        k = int(np.flatnonzero(failing)[0]) + 1
        turning = X.copy()
        turning[k:, :2] = X[k - 1, :2]
        if not yielding and self._turn_clear(turning, k, margin):
            # the way on closes in, the turn it makes does not: the chair stands and turns
            # (into a junction's branch, a door's way through), as a human would
            return turning, (float(X[k - 1, 0]), float(X[k - 1, 1]))
        X = X.copy()
        X[k:] = X[k - 1]
        return X, (float(X[k - 1, 0]), float(X[k - 1, 1]))

    def _turn_clear(self, X: np.ndarray, k: int, margin: float) -> bool:
        """Whether the stages ``k`` on of ``X`` (which only turn there) keep the outline
        ``margin`` m from the grid's obstacles, or come no closer."""
        if abs(float(X[-1, 2] - X[k - 1, 2])) < 1e-3:
            return False  # no turn to keep
        gaps = np.minimum(outline_clearance(self.grid, self.chair, X[k - 1:], _OUTLINE_SPACING, outside=math.inf), 1e9)
        return bool(np.all((gaps[1:] >= margin) | (np.diff(gaps) >= 0)))

    def _mover_gaps(self, X: np.ndarray, disc: MovingDisc, period: float,
                    reach: float) -> tuple[np.ndarray | None, np.ndarray | None]:
        """The footprint outline's gap (m) at each stage k of ``X`` to the mover's **swept band**
        from the time of stage k on, and the same gap for the chair standing at ``X[0]``; None
        when the band is out of the plan's ``reach``.

        The band is the segment its centre walks, widened by its radius: from where it will be
        at stage k (its velocity) to ``mover_horizon`` s ahead at its ``pace`` along its
        ``heading``. A mover whose way runs into an obstacle of the grid (a person walking to
        the hallway's wall) stops there or turns back, and nobody can tell which: its way ends
        at the wall and the rest of the horizon is walked back from there, so the band reaches
        back over the way it came, until it has stood long enough to be no mover."""
        horizon = self.mover_horizon
        centre = np.array([disc.x, disc.y])
        velocity = np.array([disc.vx, disc.vy])
        u = np.array(disc.heading)
        walk = max(disc.pace, disc.speed) * horizon  # m
        end = centre + walk * u
        if _segment_distance(X[0, :2][None, :], centre - walk * u, end)[0] - disc.radius > reach:
            return None, None  # not even the way there and back comes within the plan's reach
        steps = np.linspace(0.0, walk, max(2, int(math.ceil(walk / self.grid.resolution)) + 1))
        way = centre[None, :] + steps[:, None] * u[None, :]
        blocked = np.flatnonzero(self.grid.clearance(way[:, 0], way[:, 1], math.inf) < disc.radius)
        back = None
        if blocked.size:
            wall = float(steps[max(int(blocked[0]) - 1, 0)])  # m to where it meets the wall
            end = centre + wall * u
            back = -(walk - 2 * wall)  # m along u where the rest of the horizon takes it back to
        lead = np.minimum(np.arange(len(X)) * period, horizon)
        along = lead * float(velocity @ u)  # m along u where it will be at each stage
        along = np.minimum(along, float((end - centre) @ u))  # no farther than the wall
        if back is not None:
            along = np.minimum(along, back)  # or back over the way it came
        starts = centre[None, :] + along[:, None] * u[None, :]  # (M+1, 2)
        outline = footprint_outline(self.chair, _OUTLINE_SPACING)

        def points(poses):  # the outline in the world frame, (stages, P, 2)
            c, s = np.cos(poses[:, 2])[:, None], np.sin(poses[:, 2])[:, None]
            return np.stack([poses[:, 0:1] + c * outline[None, :, 0] - s * outline[None, :, 1],
                             poses[:, 1:2] + s * outline[None, :, 0] + c * outline[None, :, 1]], axis=-1)

        moving = _segment_distance(points(X), starts[:, None, :], end).min(axis=1) - disc.radius
        here = np.repeat(X[:1], len(X), axis=0)
        standing = _segment_distance(points(here), starts[:, None, :], end).min(axis=1) - disc.radius
        return moving, standing


def _segment_distance(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance (m) from ``points`` (..., 2) to the segments from ``a`` to ``b`` (broadcast)."""
    ab = b - a
    length2 = np.sum(ab * ab, axis=-1)
    t = np.clip(np.sum((points - a) * ab, axis=-1) / np.where(length2 > 0, length2, 1.0), 0.0, 1.0)
    nearest = a + t[..., None] * ab
    return np.hypot(*np.moveaxis(points - nearest, -1, 0))
