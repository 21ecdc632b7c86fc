"""What does the deliberative layer cost: one update on a 20 × 20 m map, and a whole run?

1. **One update** on the walled 20 × 20 m floor of ``planner_speed.py`` (the paper's obstacle on
   the line, crates, a post, a partition; 5 cm grid), the chair at (8, 0) driving at 0.8 m/s
   toward the obstacle: the median wall time of one recognition (``DeliberativeLayer.update``
   with no detour due), of one detour plan (sub-goal, side point, A*, pruning, spline check),
   against one ``Sequencer.plan`` at the node's horizon ``M = 10``, all in this process.
2. **A whole run**: the paper scenario in lockstep as shipped (no way-points: the layer builds
   its grid, recognises, plans its detour, guards every plan) against the run as it was before
   the layer: no grid, the hand-routed way-points the scenario had (``R_a = I``, no guard), in
   alternating rounds in this process; the ratio of their wall times per simulated second
   (the layer's cost on the run's speed), median over the rounds.

The last line is a JSON object of the figures.

    .venv/bin/python benchmarks/deliberative_speed.py [--repeats N] [--rounds N]
"""
from __future__ import annotations

import argparse
import json
import statistics
import time

import numpy as np

from planner_speed import floor_plan
from timing import median_seconds
from wheelchair_sim.navigation import Sequencer, kinematic_model, mode_weight
from wheelchair_sim.navigation.deliberative import DeliberativeConfig, DeliberativeLayer, Decision
from wheelchair_sim.navigation.recognition import Maneuver
from wheelchair_sim.plant.chair import ChairSpec, DriveGeometry
from wheelchair_sim.runtime.lockstep import run_scenario
from wheelchair_sim.runtime.metrics import measure
from wheelchair_sim.runtime.scenario import load_scenario

HAND_ROUTED = ("[[0, 0], [2, 0], [4, 0], [6, 0], [7.5, 0], [9, 0.3], [10.5, 0.9], [12, 1.1], "
               "[13.5, 0.9], [15, 0.3], [16.5, 0], [18, 0], [20, 0]]")


def one_update(repeats: int) -> dict:
    chair = DriveGeometry.of(ChairSpec())
    layer = DeliberativeLayer(floor_plan(), chair, DeliberativeConfig(), goal=(18.0, 0.0))
    pose = np.array([8.0, 0.0, 0.0])
    clock = [0.0]

    def recognise():
        clock[0] += 0.1
        layer.hear(clock[0], 0.8, 0.0)
        layer.recognizer.recognise(clock[0], pose + [0.625, 0, 0], layer._recognition_clearance)

    def plan():
        layer._plan_detour(0.0, pose, Maneuver.AVOID_LEFT, 0.95)
        assert layer.detour is not None, layer.plan_failures
        layer.detour = None

    layer.hear(0.0, 0.8, 0.0)
    recognition = median_seconds(recognise, repeats)
    detour = median_seconds(plan, max(3, repeats // 10))
    A, B_a, B_h = kinematic_model(0.1)
    sequencer = Sequencer(A, B_a, B_h, np.eye(3), mode_weight("shared"), 10)
    reference = np.column_stack([np.linspace(8, 9, 11), np.zeros(11), np.zeros(11)])
    sequencer_plan = median_seconds(lambda: sequencer.plan(reference, np.array([0.8, 0.0, 0.0]), pose), repeats)
    return {"grid_cells": int(np.prod(layer.grid.shape)), "recognition_ms": round(recognition * 1e3, 3),
            "detour_plan_ms": round(detour * 1e3, 2), "sequencer_plan_ms": round(sequencer_plan * 1e3, 4),
            "recognition_over_sequencer_plan": round(recognition / sequencer_plan, 1),
            "detour_over_sequencer_plan": round(detour / sequencer_plan, 1)}


class Idle:
    """A layer that does nothing but hand over the scenario's route: the node before it."""

    def __init__(self, route) -> None:
        self.route = route
        self.decision = Decision(Maneuver.AVOID_LEFT, 1.0, route, 1.0, None)
        self.active, self.problem, self.detours, self.plans = True, None, [], 0
        self.plan_failures, self.maneuver_changes, self.detour, self.overrides = [], 0, None, 0

    def hear(self, *args) -> None:
        pass

    def check_start(self, pose):
        return None

    def check_goal(self, pose):
        return None

    def update(self, t, pose) -> Decision:
        return self.decision

    def guard(self, X, margin):
        return X, None


def whole_run(rounds: int) -> dict:
    from wheelchair_sim.nodes import navigation_node

    def run(idle: bool) -> float:
        settings = (f"navigation.waypoints={HAND_ROUTED}",) if idle else ()
        loaded = load_scenario("paper_obstacle", settings)
        build = navigation_node.DeliberativeLayer
        if idle:
            navigation_node.DeliberativeLayer = lambda *a, **k: Idle(k["route"])  # no grid either
        try:
            start = time.perf_counter()
            result = run_scenario(loaded)
            wall = time.perf_counter() - start
            navigation = result.node("navigation")
            assert navigation.stats.task_errors == 0, "the run failed: no figure"
            assert measure(result).goal.time_to_goal_s is not None, "B not reached: no figure"
        finally:
            navigation_node.DeliberativeLayer = build
        return wall / result.duration

    run(False)  # warm-up: imports, caches
    ratios = []
    for _ in range(rounds):
        idle = run(True)
        layer = run(False)
        ratios.append(layer / idle)
    return {"run_ratio_layer_to_idle": round(statistics.median(ratios), 3),
            "run_ratio_rounds": [round(r, 3) for r in ratios]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=200)
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args()
    figures = one_update(args.repeats)
    for key, value in figures.items():
        print(f"{key}: {value}")
    figures.update(whole_run(args.rounds))
    print(f"the paper run with the layer / without: {figures['run_ratio_layer_to_idle']} "
          f"(rounds {figures['run_ratio_rounds']})")
    print(json.dumps(figures))


if __name__ == "__main__":
    main()
