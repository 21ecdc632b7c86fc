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
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass

import numpy as np

from ..nodes.navigation_node import NavigationNode
from ..nodes.plant_node import PlantNode
from .lockstep import RunResult

GOAL_TOLERANCE = 0.3  # m


@dataclass(frozen=True)
class Verdict:
    passed: bool
    text: str


def _first(result: RunResult, cls):
    return next((node for node in result.nodes.values() if isinstance(node, cls)), None)


def metrics(result: RunResult) -> dict:
    """The metrics of a lockstep run (see the module docstring)."""
    plant = _first(result, PlantNode)
    if plant is None or not plant.truth:
        return {"duration_s": result.duration, "note": "no plant in this run: nothing to measure"}
    samples = plant.truth
    truth = np.array([(s.truth.time, s.truth.x, s.truth.y) for s in samples])
    touching = [bool(s.touching) for s in samples]
    collisions = sum(1 for before, now in zip([False] + touching, touching) if now and not before)
    end = samples[-1].truth
    report = {
        "duration_s": round(result.duration, 3),
        "collisions": collisions,
        "collided_with": sorted({name for s in samples for name in s.touching}),
        "min_clearance_m": _finite(min(s.min_clearance for s in samples)),
        "path_length_m": round(float(np.sum(np.hypot(*np.diff(truth[:, 1:], axis=0).T))), 3),
        "final_pose": {"x": round(end.x, 3), "y": round(end.y, 3), "theta": round(end.theta, 4)},
        "time_to_goal_s": None,
        "goal_tolerance_m": GOAL_TOLERANCE,
        "max_deviation_from_human_m": None,
        "max_deviation_from_plan_m": None,
        "failsafe_events": [],
    }
    navigation = _first(result, NavigationNode)
    if navigation is None:
        return report
    if navigation.path is not None:
        gx, gy = navigation.path.goal
        report["goal"] = [round(float(gx), 3), round(float(gy), 3)]
        near = np.hypot(truth[:, 1] - gx, truth[:, 2] - gy) <= GOAL_TOLERANCE
        report["time_to_goal_s"] = round(float(truth[np.argmax(near), 0]), 3) if near.any() else None
    trace = navigation.trace
    if trace:
        times = np.array([t.time for t in trace])
        human = np.array([t.human for t in trace])
        deviations = [float(np.min(np.hypot(human[:, 0] - x, human[:, 1] - y))) for _, x, y in truth]
        report["max_deviation_from_human_m"] = round(max(deviations), 4)
        off_plan = []
        for t, x, y in truth:
            step = trace[int(np.clip(np.searchsorted(times, t - 1e-9), 0, len(trace) - 1))]
            if step.reference is not None:
                off_plan.append(math.hypot(step.reference[0] - x, step.reference[1] - y))
        report["max_deviation_from_plan_m"] = round(max(off_plan), 4) if off_plan else None
    report["failsafe_events"] = [{"time_s": round(t, 3), "cause": cause, "event": what}
                                 for t, cause, what in navigation.failsafe_events]
    return report


def _finite(value: float, digits: int = 4) -> float | None:
    """``value`` rounded, or None when it has no finite value (no obstacle in range)."""
    return round(value, digits) if math.isfinite(value) else None


def to_json(report: dict) -> str:
    """``report`` as strict JSON text (no ``Infinity`` or ``NaN``: a ValueError instead)."""
    return json.dumps(report, indent=2, allow_nan=False) + "\n"


def clearance_text(report: dict) -> str:
    """The minimum clearance for a person: metres, or that no obstacle came in range."""
    clearance = report["min_clearance_m"]
    return "no obstacle in range" if clearance is None else f"clearance {clearance:.2f} m"


def verdict(report: dict) -> Verdict:
    """A short verdict: the run passes with no collision and, if it has a goal, the goal reached."""
    if "collisions" not in report:
        return Verdict(True, report.get("note", "nothing measured"))
    problems = []
    if report["collisions"]:
        problems.append(f"{report['collisions']} collision(s) with {', '.join(report['collided_with'])}")
    if "goal" in report and report["time_to_goal_s"] is None:
        problems.append(f"goal {report['goal']} not reached")
    facts = [clearance_text(report)]
    if report["time_to_goal_s"] is not None:
        facts.append(f"goal in {report['time_to_goal_s']:.1f} s")
    if report["max_deviation_from_human_m"] is not None:
        facts.append(f"{report['max_deviation_from_human_m']:.2f} m from the human's path")
    if report["failsafe_events"]:
        stops = [e for e in report["failsafe_events"] if e["event"] == "braking"]
        if stops:
            facts.append(f"{len(stops)} failsafe stop(s)")
    text = ("PASS: " if not problems else "FAIL: " + "; ".join(problems) + "; ") + ", ".join(facts)
    return Verdict(not problems, text)
