"""The goal: the way in to it, the rest there, and driving on after (``docs/deliberative.md``,
"The goal"); the deliberative layers (the detour layer and the navigator) hold one.

Within ``goal_approach`` of the goal, a detour whose rest passes within ``goal_radius`` of it,
or with none a human whose line (the route, or the path his demand drives) passes that close,
is coming in: without a route the **way in** is laid (from the chair along its heading to the
goal, if the layer finds it clear), and the goal is the **stop** the plan comes to rest at.
Within ``goal_radius`` the chair has **arrived**; a release there, then a push, counts the goal
as **reached** and drops it (the human drives on, as after a failsafe). Steering away before
that drops the way in.
"""
from __future__ import annotations

from typing import Callable

import numpy as np

from .recognition import ctrv_path
from .waypoints import SpotTurn, WaypointPath

Point = tuple[float, float]


class GoalKeeper:
    """The goal of one run (None: none), the way in and the arrival (see the module).

    ``goal_radius``, ``goal_approach`` (m); ``path_step`` (m) the spacing the human's line is
    looked along; ``still_speed`` (m/s) the least speed his line is extrapolated at."""

    def __init__(self, goal: Point | None, route: WaypointPath | None, goal_radius: float,
                 goal_approach: float, path_step: float, still_speed: float) -> None:
        self.goal, self.route = goal, route
        self.radius, self.reach, self.path_step, self.still_speed = goal_radius, goal_approach, path_step, still_speed
        self.approach: WaypointPath | None = None  # the way in to the goal, while the chair comes in
        self.approaches: list[tuple[float, WaypointPath]] = []  # (time s, path) laid
        self.arrived: float | None = None  # when (s) the chair came within goal_radius of the goal
        self.released = False  # the stick let go since the chair arrived
        self.reached: list[tuple[float, Point]] = []  # (time s, goal): goals driven on from

    def hear(self, t: float, v: float, omega: float) -> None:
        """The human's demand at ``t`` (s): a release at the goal, then a push, drives on."""
        if self.arrived is None:
            return
        if v == 0.0 and omega == 0.0:
            self.released = True
        elif self.released:
            self.reached.append((round(float(t), 3), self.goal))
            self.goal, self.approach, self.arrived, self.released = None, None, None, False

    def come_in(self, t: float, pose: np.ndarray, detour_path, demand: tuple[float, float],
                steering: bool, clear: Callable[[WaypointPath], bool]) -> Point | None:
        """Where the plan comes to rest now: the goal while the chair comes in to it, else None.
        ``detour_path``: the detour in force (None: none); ``steering``: the human has steered
        hard long enough to take the chair back; ``clear``: whether a way in keeps the layer's
        margin."""
        if self.goal is None:
            return None
        goal = np.asarray(self.goal, dtype=float)
        gap = float(np.hypot(*(goal - pose[:2])))
        if detour_path is not None:
            # a detour whose way back runs through the goal region brings the chair in itself
            if gap > self.reach or not self._passes(detour_path, pose, goal):
                return None
        elif self.approach is None and self.arrived is None:
            if gap > self.reach or not self._heading_for(pose, goal, gap, demand):
                return None
            if self.route is None:
                if gap <= self.radius:
                    return None  # already there: nothing to come in along
                path = WaypointPath([pose[:2], goal], start_heading=pose[2])
                if not clear(path):
                    return None  # in the way: the detour's to lay, not a way in
                self.approach = path
                self.approaches.append((round(t, 3), path))
        elif steering:
            self.approach, self.arrived, self.released = None, None, False  # the human steers away
            return None
        if self.arrived is None and gap <= self.radius:
            self.arrived = round(t, 3)
        return float(goal[0]), float(goal[1])

    def _passes(self, path, pose: np.ndarray, goal: np.ndarray) -> bool:
        """Whether the rest of ``path`` (from the chair at ``pose``) passes within
        ``goal_radius`` of ``goal``."""
        if isinstance(path, SpotTurn):
            return False  # turning on the spot: the way in, if any, is the path after it
        here = path.locate(pose[0], pose[1])
        s = np.arange(here, path.path.length + 1e-9, self.path_step)
        if s.size == 0:
            return False
        points = path.path.configurations(s)
        return float(np.min(np.hypot(points[:, 0] - goal[0], points[:, 1] - goal[1]))) <= self.radius

    def _heading_for(self, pose: np.ndarray, goal: np.ndarray, gap: float, demand: tuple[float, float]) -> bool:
        """Whether the human's line passes within ``goal_radius`` of ``goal`` (``gap`` m from
        the chair): the route, if it ends there and the chair is on its last ``goal_approach``
        m (a route may pass its end before: a loop starts where it ends), else the demand's
        own path."""
        if self.route is not None:
            route = self.route
            return (float(np.hypot(*(route.goal - goal))) <= self.radius
                    and route.path.length - route.progress <= self.reach)
        v, omega = demand
        line = ctrv_path(pose, max(v, self.still_speed), omega, gap + self.radius, self.path_step)
        return float(np.min(np.hypot(line[:, 0] - goal[0], line[:, 1] - goal[1]))) <= self.radius

    def rest(self, X: np.ndarray, halt: Point | None, stop: Point | None) -> tuple[np.ndarray, Point | None]:
        """The plan ``X`` (M+1, 3) brought to rest at ``stop``: the stages past it (the stop
        behind them along their heading) held where the plan passes it, and the halt the
        execution layer brakes to the stop, unless ``halt`` (the guard's) comes first."""
        if stop is None:
            return X, halt
        goal = np.asarray(stop)
        ahead = (goal[0] - X[:, 0]) * np.cos(X[:, 2]) + (goal[1] - X[:, 1]) * np.sin(X[:, 2])
        past = np.flatnonzero(ahead[1:] <= 0.0) + 1
        if past.size:
            k = int(past[0])
            share = ahead[k - 1] / (ahead[k - 1] - ahead[k]) if ahead[k - 1] > 0.0 else 0.0
            X = X.copy()
            X[k:] = X[k - 1] + share * (X[k] - X[k - 1])
        if halt is not None:
            first = np.hypot(halt[0] - X[0, 0], halt[1] - X[0, 1]) <= np.hypot(*(goal - X[0, :2]))
            if first:
                return X, halt
        return X, (float(goal[0]), float(goal[1]))
