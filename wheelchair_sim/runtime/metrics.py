"""What a run achieved, from its ground truth and its controller's records (never the bus).

``metrics.json`` of a run holds:

- ``collisions``: how many times the chair came into contact with an obstacle (a contact that
  lasts is one collision), and ``collided_with``: which obstacles;
- ``min_clearance_m``: the smallest distance between the chair and any obstacle (negative
  when they interpenetrate in the physics), or null when no obstacle ever came within the
  plant's ``clearance_range`` (a world without obstacles);
- ``time_to_goal_s``: when the chair first came within ``goal_tolerance_m`` of the goal (the
  navigation controller's goal, else its route's last way-point; the tolerance is the
  scenario's first goal criterion's, else 0.3 m), or null if it never did;
- ``max_deviation_from_human_m``: the farthest the chair got from the path its human's
  joystick alone would have driven (the controller's own human-only dead reckoning within the
  drive profile), measured point to path;
- ``max_deviation_from_plan_m``: the farthest the chair got from the execution layer's
  reference at the same instant (how well the plan was carried out);
- ``failsafe_events``: each failsafe the controller went through: time, cause, what happened;
- ``path_length_m``, ``duration_s``, ``final_pose``;
- ``max_jerk``: the largest magnitude of the rate of change of the chair's forward
  acceleration, m/s³, by finite differences of the ground-truth forward speed at its recording
  rate (``a_k = (v_{k+1} − v_k) / Δt``, ``j_k = (a_{k+1} − a_k) / Δt``; at 20 Hz this is what
  an occupant feels, not the physics' contact chatter);
- ``heading_swings``: how often the chair's heading swung back and forth, the count of its
  turning points that it then leaves by more than :data:`SWING` (0.3 rad) the other way (a
  zig-zag filter on the ground-truth heading, unwrapped): a turn and a turn back count two, a
  hand's tremor or a 2 Hz zig-zag of a few hundredths of a radian none, the ±0.8 rad swings of
  a controller fighting its human a dozen in ten seconds; ``heading_swings_per_s`` over the
  run's duration;
- ``human_disagreement``: how far the team's control signal was from the human's, m/s: the
  root mean square, over the execution steps at which a collaborative plan was in force, of
  the distance between the team's and the human's world-frame velocity signals (``ẋ``, ``ẏ``
  of :class:`~wheelchair_sim.nodes.navigation_node.Signals`); 0 when the chair did exactly
  what the stick asked, null without a controller or before any plan;
- ``links``: per node, its link monitors' statistics (frames, lost, bad CRC, stale spells:
  the node summaries' ``links``);
- the judgement of the scenario's criteria (:mod:`.criteria`): ``verdict``,
  ``expected_verdict``, ``as_expected`` and ``criteria``, each with ``name``, ``expected``,
  ``actual`` and ``ok``.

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

import dataclasses
import json
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..nodes.plant_node import PlantNode, TruthSample
from .criteria import GOAL_TOLERANCE, GoalRegion, Judgement, judge
from .lockstep import RunResult

if TYPE_CHECKING:  # imported by a run whose scenario has a navigation node (RunResult.navigation)
    from ..nodes.navigation_node import NavigationNode, Trace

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
    max_jerk: float | None = None  # m/s³
    heading_swings: int | None = None  # turning points of the heading left by more than SWING
    human_disagreement: float | None = None  # m/s
    links: dict | None = None  # per node, its links' statistics
    judgement: Judgement | None = None  # the scenario's criteria judged (see .criteria)

    def as_dict(self) -> dict:
        """The ``metrics.json`` document (its keys as the module docstring lists them)."""
        judged = self.judgement.as_dict() if self.judgement is not None else {}
        if self.chair is None or self.contact is None:
            return {"duration_s": self.duration_s, "note": self.note, **judged}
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
            "max_jerk": self.max_jerk,
            "heading_swings": self.heading_swings,
            "heading_swings_per_s": (round(self.heading_swings / self.duration_s, 4)
                                     if self.heading_swings is not None and self.duration_s > 0 else None),
            "human_disagreement": self.human_disagreement,
            "links": self.links or {},
            **judged,
        }
        if self.goal.position is not None:
            document["goal"] = list(self.goal.position)
        return document

    def to_json(self) -> str:
        """The ``metrics.json`` text: strict JSON (see :func:`to_json`)."""
        return to_json(self.as_dict())

    def verdict(self) -> Verdict:
        """The judgement of the scenario's criteria as a line: ``PASS``/``FAIL`` (the
        conjunction of the criteria), the criteria that failed, the run's figures, and
        whether that is the verdict the scenario expects; ``passed`` is whether the run gave
        the verdict its scenario expects (a scenario may expect to fail). Without a judgement
        (metrics built by hand): no collision and the goal reached, if there is one."""
        contact = self.contact
        if contact is None:
            judgement = self.judgement
            if judgement is None or not judgement.criteria:
                return Verdict(True, self.note or "nothing measured")
        judgement = self.judgement or judge(None, self)
        problems = [result.text for result in judgement.failed()]
        facts = [contact.clearance_text] if contact is not None else [self.note or "nothing measured"]
        goal = self.goal
        if goal.time_to_goal_s is not None:
            facts.append(f"goal in {goal.time_to_goal_s:.1f} s")
        if self.deviations.from_human_m is not None:
            facts.append(f"{self.deviations.from_human_m:.2f} m from the human's path")
        stops = [e for e in self.failsafe_events if e.event == "braking"]
        if stops:
            facts.append(f"{len(stops)} failsafe stop(s)")
        text = ("PASS: " if judgement.passed else "FAIL: " + "; ".join(problems) + "; ") + ", ".join(facts)
        if not judgement.expected:
            text += " (expected: FAIL)" if judgement.passed else " (as expected)"
        return Verdict(judgement.as_expected, text)


def measure(result: RunResult) -> RunMetrics:
    """The metrics of a lockstep run, from its plant's ground truth and its controller, with
    the scenario's criteria judged on them."""
    scenario = result.scenario.scenario
    metrics = _measure(result, _goal_tolerance(scenario.criteria))
    criteria = scenario.criteria or None
    return dataclasses.replace(metrics, judgement=judge(result, metrics, criteria,
                                                        scenario.expected_verdict == "pass"))


def _measure(result: RunResult, tolerance: float) -> RunMetrics:
    plant = result.first(PlantNode)
    links = {name: node.link_summary() for name, node in result.nodes.items()}
    if plant is None or not plant.truth:
        return RunMetrics(result.duration, note="no plant in this run: nothing to measure", links=links)
    samples = plant.truth
    truth = np.array([(s.truth.time, s.truth.x, s.truth.y) for s in samples])  # t, x, y
    navigation = result.navigation
    jerk = max_jerk(samples)
    swings = heading_swings(np.array([s.truth.theta for s in samples]))
    if navigation is None:
        return RunMetrics(round(result.duration, 3), chair_path(samples, truth), contact(samples),
                          max_jerk=jerk, heading_swings=swings, links=links)
    return RunMetrics(round(result.duration, 3), chair_path(samples, truth), contact(samples),
                      goal(navigation, truth, tolerance), deviations(navigation.trace, truth),
                      tuple(FailsafeEvent(round(t, 3), cause, what)
                            for t, cause, what in navigation.failsafe_events),
                      max_jerk=jerk, heading_swings=swings,
                      human_disagreement=human_disagreement(navigation.trace),
                      links=links)


def _goal_tolerance(criteria) -> float:
    """The goal region's radius: the first goal criterion's without a position of its own
    (it judges the navigation's goal), else :data:`~.criteria.GOAL_TOLERANCE`."""
    return next((c.tolerance for c in criteria if isinstance(c, GoalRegion) and c.position is None),
                GOAL_TOLERANCE)


def truth_array(result: RunResult) -> np.ndarray:
    """The plant's ground truth as rows ``t, x, y, θ`` (s, m, m, rad); no rows without one."""
    plant = result.first(PlantNode) if result is not None else None
    if plant is None:
        return np.zeros((0, 4))
    return np.array([(s.truth.time, s.truth.x, s.truth.y, s.truth.theta) for s in plant.truth]).reshape(-1, 4)


def max_jerk(samples: Sequence[TruthSample]) -> float | None:
    """The largest forward jerk, m/s³, by finite differences of the forward speed (see the
    module docstring); None with fewer than three samples."""
    if len(samples) < 3:
        return None
    t = np.array([s.truth.time for s in samples])
    v = np.array([s.truth.v for s in samples])
    a = np.diff(v) / np.diff(t)
    jerk = np.diff(a) / np.diff(t)[1:]
    return round(float(np.max(np.abs(jerk))), 3)


SWING = 0.3  # rad: a turn back by more than this from a turning point is a swing


def heading_swings(theta: np.ndarray, swing: float = SWING) -> int:
    """The turning points of the heading ``theta`` (rad, a sample series) that it leaves by
    more than ``swing`` rad the other way: a zig-zag filter with ``swing`` of hysteresis, whose
    first leg (the first move of ``swing`` either way) is no swing."""
    theta = np.unwrap(np.asarray(theta, dtype=float))
    if theta.size < 2:
        return 0
    swings, direction, extreme, start = 0, 0, float(theta[0]), float(theta[0])
    for value in theta.tolist():
        if direction == 0:
            if abs(value - start) > swing:
                direction, extreme = (1 if value > start else -1), value
        elif (value - extreme) * direction > 0:
            extreme = value
        elif (extreme - value) * direction > swing:
            swings += 1
            direction, extreme = -direction, value
    return swings


def human_disagreement(trace: Sequence[Trace]) -> float | None:
    """The RMS distance between the team's and the human's velocity signals (m/s) over the
    execution steps with a plan in force (see the module docstring); None without any."""
    gaps = [math.hypot(step.signals.team[0] - step.signals.human[0],
                       step.signals.team[1] - step.signals.human[1])
            for step in trace if step.signals is not None]
    return round(math.sqrt(sum(g * g for g in gaps) / len(gaps)), 4) if gaps else None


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


def goal(navigation: NavigationNode, truth: np.ndarray, tolerance: float = GOAL_TOLERANCE) -> Goal:
    """The controller's goal and the first sample time within ``tolerance`` (m) of it."""
    if navigation.config.destination is None:
        return Goal(None, None, tolerance)
    gx, gy = navigation.config.destination
    near = np.hypot(truth[:, 1] - gx, truth[:, 2] - gy) <= tolerance
    reached = round(float(truth[np.argmax(near), 0]), 3) if near.any() else None
    return Goal((round(float(gx), 3), round(float(gy), 3)), reached, tolerance)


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






def _finite(value: float, digits: int = 4) -> float | None:
    """``value`` rounded, or None when it has no finite value (no obstacle in range)."""
    return round(value, digits) if math.isfinite(value) else None


def to_json(document: dict) -> str:
    """``document`` as strict JSON text (no ``Infinity`` or ``NaN``: a ValueError instead)."""
    return json.dumps(document, indent=2, allow_nan=False) + "\n"
