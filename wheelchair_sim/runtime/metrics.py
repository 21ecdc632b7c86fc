"""What a run achieved, from its ground truth and its controller's records (never the bus).

``metrics.json`` of a run holds:

- ``collisions``: how many times the chair came into contact with an obstacle (a contact that
  lasts is one collision), and ``collided_with``: which obstacles;
- ``min_clearance_m``: the smallest distance between the chair and any obstacle (negative
  when they interpenetrate in the physics), or null when no obstacle ever came within the
  plant's ``clearance_range`` (a world without obstacles);
- ``time_to_goal_s``: when the chair first came within ``goal_tolerance_m`` of the goal (the
  navigation controller's last way-point), or null if it never did;
- ``max_deviation_from_human_m``: the farthest the chair got from the path its human's
  joystick alone would have driven (the controller's own human-only dead reckoning within the
  drive profile), measured point to path;
- ``max_deviation_from_plan_m``: the farthest the chair got from the execution layer's
  reference at the same instant (how well the plan was carried out);
- ``failsafe_events``: each failsafe the controller went through: time, cause, what happened;
- ``path_length_m``, ``duration_s``, ``final_pose``.

Distances in metres, times in seconds of simulated time, all from the plant's ground truth at
its recording rate (20 Hz by default). Every value is plain JSON: a quantity that has no finite
value is null (:func:`to_json` refuses NaN and infinity, so none can slip through).

:func:`measure` gives them as a typed :class:`RunMetrics`, one part per question (where the
chair went, what it touched, the goal, how far it strayed, the failsafes), each computed by a
small function of its own; :meth:`RunMetrics.to_json` is the ``metrics.json`` text and
:meth:`RunMetrics.verdict` the one-line verdict the command line prints. A run without a plant
measures nothing: its metrics are its duration and a note.
"""
from __future__ import annotations

import json
import math
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..nodes.plant_node import PlantNode, TruthSample
from .lockstep import RunResult

if TYPE_CHECKING:  # imported by a run whose scenario has a navigation node (see _navigation)
    from ..nodes.navigation_node import NavigationNode, Trace

GOAL_TOLERANCE = 0.3  # m


@dataclass(frozen=True)
class Verdict:
    passed: bool
    text: str


@dataclass(frozen=True)
class Pose:
    """A pose in the world frame: ``x``, ``y`` in m, ``theta`` in rad."""

    x: float
    y: float
    theta: float


@dataclass(frozen=True)
class ChairPath:
    """Where the chair went: the length of its path (m) and the pose it ended in."""

    length_m: float
    final_pose: Pose


@dataclass(frozen=True)
class Contact:
    """What the chair touched and how close it came to the rest."""

    collisions: int  # contacts begun (one that lasts is one)
    collided_with: tuple[str, ...]  # the obstacles touched, by name, sorted
    min_clearance_m: float | None  # None: no obstacle ever in the plant's clearance range

    @property
    def clearance_text(self) -> str:
        """The minimum clearance for a person: metres, or that no obstacle came in range."""
        clearance = self.min_clearance_m
        return "no obstacle in range" if clearance is None else f"clearance {clearance:.2f} m"


@dataclass(frozen=True)
class Goal:
    """The navigation controller's goal (its ``goal``, else its route's end) and when the chair reached it."""

    position: tuple[float, float] | None  # m; None without a controller or a path
    time_to_goal_s: float | None  # first time within ``tolerance_m``; None if never
    tolerance_m: float = GOAL_TOLERANCE


@dataclass(frozen=True)
class Deviations:
    """How far the chair strayed (m), each None without a controller's trace to compare."""

    from_human_m: float | None  # from the path the human's joystick alone would have driven
    from_plan_m: float | None  # from the execution layer's reference at the same instant


@dataclass(frozen=True)
class FailsafeEvent:
    """One failsafe the controller went through: when (s), why, what happened."""

    time_s: float
    cause: str
    event: str


@dataclass(frozen=True)
class RunMetrics:
    """What a run achieved (see the module docstring); ``chair`` None: nothing measured."""

    duration_s: float
    chair: ChairPath | None = None
    contact: Contact | None = None
    goal: Goal = Goal(None, None)
    deviations: Deviations = Deviations(None, None)
    failsafe_events: tuple[FailsafeEvent, ...] = ()
    note: str | None = None

    def as_dict(self) -> dict:
        """The ``metrics.json`` document (its keys as the module docstring lists them)."""
        if self.chair is None or self.contact is None:
            return {"duration_s": self.duration_s, "note": self.note}
        end = self.chair.final_pose
        document = {
            "duration_s": self.duration_s,
            "collisions": self.contact.collisions,
            "collided_with": list(self.contact.collided_with),
            "min_clearance_m": self.contact.min_clearance_m,
            "path_length_m": self.chair.length_m,
            "final_pose": {"x": end.x, "y": end.y, "theta": end.theta},
            "time_to_goal_s": self.goal.time_to_goal_s,
            "goal_tolerance_m": self.goal.tolerance_m,
            "max_deviation_from_human_m": self.deviations.from_human_m,
            "max_deviation_from_plan_m": self.deviations.from_plan_m,
            "failsafe_events": [{"time_s": e.time_s, "cause": e.cause, "event": e.event}
                                for e in self.failsafe_events],
        }
        if self.goal.position is not None:
            document["goal"] = list(self.goal.position)
        return document

    def to_json(self) -> str:
        """The ``metrics.json`` text: strict JSON (see :func:`to_json`)."""
        return to_json(self.as_dict())

    def verdict(self) -> Verdict:
        """Passed with no collision and, if the run has a goal, the goal reached."""
        contact = self.contact
        if contact is None:
            return Verdict(True, self.note or "nothing measured")
        problems = []
        if contact.collisions:
            problems.append(f"{contact.collisions} collision(s) with {', '.join(contact.collided_with)}")
        goal = self.goal
        if goal.position is not None and goal.time_to_goal_s is None:
            problems.append(f"goal {list(goal.position)} not reached")
        facts = [contact.clearance_text]
        if goal.time_to_goal_s is not None:
            facts.append(f"goal in {goal.time_to_goal_s:.1f} s")
        if self.deviations.from_human_m is not None:
            facts.append(f"{self.deviations.from_human_m:.2f} m from the human's path")
        stops = [e for e in self.failsafe_events if e.event == "braking"]
        if stops:
            facts.append(f"{len(stops)} failsafe stop(s)")
        text = ("PASS: " if not problems else "FAIL: " + "; ".join(problems) + "; ") + ", ".join(facts)
        return Verdict(not problems, text)


def measure(result: RunResult) -> RunMetrics:
    """The metrics of a lockstep run, from its plant's ground truth and its controller."""
    plant = _first(result, PlantNode)
    if plant is None or not plant.truth:
        return RunMetrics(result.duration, note="no plant in this run: nothing to measure")
    samples = plant.truth
    truth = np.array([(s.truth.time, s.truth.x, s.truth.y) for s in samples])  # t, x, y
    navigation = _navigation(result)
    if navigation is None:
        return RunMetrics(round(result.duration, 3), chair_path(samples, truth), contact(samples))
    return RunMetrics(round(result.duration, 3), chair_path(samples, truth), contact(samples),
                      goal(navigation, truth), deviations(navigation.trace, truth),
                      tuple(FailsafeEvent(round(t, 3), cause, what)
                            for t, cause, what in navigation.failsafe_events))


def chair_path(samples: Sequence[TruthSample], truth: np.ndarray) -> ChairPath:
    """The length of the sampled path (``truth`` rows: t, x, y) and where it ended."""
    end = samples[-1].truth
    length = float(np.sum(np.hypot(*np.diff(truth[:, 1:], axis=0).T)))
    return ChairPath(round(length, 3), Pose(round(end.x, 3), round(end.y, 3), round(end.theta, 4)))


def contact(samples: Sequence[TruthSample]) -> Contact:
    """Contacts begun (a run of touching samples is one), with what, and the least clearance."""
    touching = [bool(s.touching) for s in samples]
    collisions = sum(1 for before, now in zip([False] + touching, touching) if now and not before)
    return Contact(collisions, tuple(sorted({name for s in samples for name in s.touching})),
                   _finite(min(s.min_clearance for s in samples)))


def goal(navigation: NavigationNode, truth: np.ndarray) -> Goal:
    """The controller's goal and the first sample time within :data:`GOAL_TOLERANCE` of it."""
    if navigation.config.destination is None:
        return Goal(None, None)
    gx, gy = navigation.config.destination
    near = np.hypot(truth[:, 1] - gx, truth[:, 2] - gy) <= GOAL_TOLERANCE
    reached = round(float(truth[np.argmax(near), 0]), 3) if near.any() else None
    return Goal((round(float(gx), 3), round(float(gy), 3)), reached)


def deviations(trace: Sequence[Trace], truth: np.ndarray) -> Deviations:
    """The farthest the chair got from the human-only path (point to path) and from the
    plan's reference at the same instant (the trace step in force at each sample)."""
    if not trace:
        return Deviations(None, None)
    times = np.array([t.time for t in trace])
    human = np.array([t.human for t in trace])
    from_human = max(float(np.min(np.hypot(human[:, 0] - x, human[:, 1] - y))) for _, x, y in truth)
    off_plan = []
    for t, x, y in truth:
        step = trace[int(np.clip(np.searchsorted(times, t - 1e-9), 0, len(trace) - 1))]
        if step.reference is not None:
            off_plan.append(math.hypot(step.reference[0] - x, step.reference[1] - y))
    return Deviations(round(from_human, 4), round(max(off_plan), 4) if off_plan else None)


def _first(result: RunResult, cls):
    return next((node for node in result.nodes.values() if isinstance(node, cls)), None)


def _navigation(result: RunResult) -> NavigationNode | None:
    """The run's navigation controller; none without its module imported, since a run imports
    a node type only when its scenario names it (and the planner's scipy is not small)."""
    module = sys.modules.get("wheelchair_sim.nodes.navigation_node")
    return None if module is None else _first(result, module.NavigationNode)


def _finite(value: float, digits: int = 4) -> float | None:
    """``value`` rounded, or None when it has no finite value (no obstacle in range)."""
    return round(value, digits) if math.isfinite(value) else None


def to_json(document: dict) -> str:
    """``document`` as strict JSON text (no ``Infinity`` or ``NaN``: a ValueError instead)."""
    return json.dumps(document, indent=2, allow_nan=False) + "\n"
