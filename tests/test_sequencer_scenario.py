"""The paper's simulation (§3, Figures 3–10) at the planning level.

A human drives from A to B along a straight line; an obstacle sits on it; the deliberative layer
proposes a detour that leaves the human path at stage 300. The sequencer uses the paper's model
(A = I, B_a = B_h = ΔT I, ΔT = 0.1 s), Q_a = I, horizon M = 500, and only R_a changes.
"""
from __future__ import annotations

import numpy as np
import pytest

from wheelchair_sim.navigation import (ReferencePath, human_control_signal, kinematic_model,
                                       mode_weight, receding_horizon, solve)

DT, M, DEPARTURE = 0.1, 500, 300
SPEED = 0.4  # m/s, the human's forward speed; A = (0, 0), B = (20, 0)
OBSTACLE, OBSTACLE_RADIUS = np.array([16.0, 0.0]), 0.5
A, B_a, B_h = kinematic_model(DT)
Q_a = np.eye(3)


def distance(path, other):
    return np.linalg.norm(path[:, :2] - other[:, :2], axis=1)


@pytest.fixture(scope="module")
def scenario():
    # The human pushes straight ahead (θ = 0) the whole way: U_h = [v cos θ, v sin θ, ω].
    U_h = np.tile(human_control_signal(SPEED, 0.0, 0.0), (M, 1))
    human_path = np.zeros((M + 1, 3))
    human_path[:, 0] = SPEED * DT * np.arange(M + 1)
    # The DL's path: the human's until stage 300 (x = 12 m), then a B-spline detour around the
    # obstacle, rejoining the line at B, its 200 stages equally spaced along the detour.
    detour = ReferencePath([(12, 0), (14, 0.7), (16, 1.0), (18, 0.7), (20, 0)],
                           start_heading=0.0, end_heading=0.0)
    dl_path = np.vstack([human_path[:DEPARTURE], detour.stages(M - DEPARTURE)])
    plans = {mode: solve(A, B_a, B_h, Q_a, mode_weight(mode), dl_path, U_h, human_path[0])
             for mode in ("autonomous", "manual")}
    return dict(U_h=U_h, human_path=human_path, dl_path=dl_path, plans=plans)


def test_the_scenario_is_the_papers(scenario):
    human, dl = scenario["human_path"], scenario["dl_path"]
    assert dl.shape == (M + 1, 3)
    assert np.max(distance(dl[:DEPARTURE], human[:DEPARTURE])) == 0.0
    assert np.all(distance(dl[DEPARTURE + 10:M - 10], human[DEPARTURE + 10:M - 10]) > 0.05)
    assert np.min(distance(human, OBSTACLE[None])) < 1e-9  # the human path runs into the obstacle
    assert np.min(distance(dl, OBSTACLE[None])) > OBSTACLE_RADIUS + 0.3


def test_anm_full_contribution_follows_the_dl_path(scenario):
    # Figure 4: with R_a = 0.01 I the team follows the DL trajectory and avoids the obstacle.
    team = scenario["plans"]["autonomous"].X
    assert np.max(distance(team, scenario["dl_path"])) < 0.01
    assert np.min(distance(team, OBSTACLE[None])) > OBSTACLE_RADIUS + 0.3


def test_anm_contributes_nothing_until_the_detour(scenario):
    # Figures 5 and 6: the ANM's signal is (nearly) null until stage 300, then it steers.
    U_a = scenario["plans"]["autonomous"].U_a
    assert np.max(np.abs(U_a[:DEPARTURE - 10])) < 1e-4
    assert np.max(np.abs(U_a[DEPARTURE:, 1])) > 0.1


def test_manual_mode_follows_the_human_path(scenario):
    # Figures 7–9: with R_a = 1e6 I the team follows the human and hits the obstacle.
    plan = scenario["plans"]["manual"]
    assert np.max(distance(plan.X, scenario["human_path"])) < 0.01
    assert np.min(distance(plan.X, OBSTACLE[None])) < OBSTACLE_RADIUS
    np.testing.assert_allclose(plan.U, scenario["U_h"] @ B_h.T, atol=1e-3 * DT * SPEED)


def test_horizon_one_replanned_every_stage_stays_close_to_horizon_500(scenario):
    # Figure 10: M = 1, re-solved at every stage (no future human signal needed), R_a = 0.01 I.
    receding = receding_horizon(A, B_a, B_h, Q_a, mode_weight("autonomous"), scenario["dl_path"],
                                scenario["U_h"], scenario["human_path"][0], M=1)
    full = scenario["plans"]["autonomous"]
    deviation = distance(receding.X, full.X)
    assert np.max(deviation) < 0.05
    assert np.max(deviation) > 0.0  # not trivially the same computation
