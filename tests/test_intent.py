"""The intent estimator: the human's destination from the stick, among the goal, the marked
targets, the openings the map shows and the human's own line."""
import math

import numpy as np
import pytest

from wheelchair_sim.navigation.intent import (Destination, IntentConfig, IntentEstimator,
                                              fixed_destinations, stick_path)
from wheelchair_sim.navigation.occupancy import OccupancyGrid
from wheelchair_sim.plant.chair import ChairSpec, DriveGeometry
from wheelchair_sim.plant.world import World

CHAIR = DriveGeometry.of(ChairSpec())
HALF = 0.75  # m: a 1.5 m corridor


def wall(name, a, b):
    return {"type": "wall", "name": name, "start": a, "end": b, "thickness": 0.1, "height": 1.0}


def t_junction() -> OccupancyGrid:
    """A 1.5 m corridor along x to a T at x = 8: branches to +y (left) and −y (right)."""
    world = World.model_validate({"obstacles": [
        wall("left", [-1, HALF], [8 - HALF, HALF]), wall("right", [-1, -HALF], [8 - HALF, -HALF]),
        wall("end", [8 + HALF, -7], [8 + HALF, 7]), wall("up", [8 - HALF, HALF], [8 - HALF, 7]),
        wall("down", [8 - HALF, -HALF], [8 - HALF, -7]), wall("back", [-1, -HALF], [-1, HALF])]})
    return OccupancyGrid.from_world(world, 0.05, padding=1.0)


def drive(estimator, poses, demands, period=0.2):
    """The estimate after feeding ``demands`` at ``poses``, one every ``period`` s."""
    intent = None
    for k, (pose, demand) in enumerate(zip(poses, demands)):
        intent = estimator.update(period * (k + 1), pose, demand)
    return intent


def along_corridor_then_turn(sign: float):
    """Poses down the corridor at 0.8 m/s to x = 6.4, then a turn toward one branch: the
    poses a human's demand drives (the demand steering as it turns)."""
    poses, demands = [], []
    for x in np.arange(0.0, 6.4, 0.16):
        poses.append((float(x), 0.0, 0.0))
        demands.append((0.8, 0.0))
    radius = 1.6
    for angle in np.arange(0.0, 0.8, 0.1):  # the arc's first 0.8 rad
        poses.append((6.4 + radius * math.sin(angle), sign * radius * (1 - math.cos(angle)), sign * angle))
        demands.append((0.8, sign * 0.5))
    return poses, demands


@pytest.mark.parametrize("sign, side", [(1.0, "left"), (-1.0, "right")])
def test_at_a_junction_the_branch_the_human_steers_toward_is_the_intent(sign, side):
    estimator = IntentEstimator(t_junction(), CHAIR)
    intent = drive(estimator, *along_corridor_then_turn(sign))
    assert intent.destination.kind == "opening"
    assert np.sign(intent.destination.position[1]) == sign, intent
    assert intent.destination.position[0] > 7.0  # in the branch, not back down the corridor
    beliefs = {d.position: b for d, b in intent.beliefs}
    other = max(b for p, b in beliefs.items() if np.sign(p[1]) == -sign and p[0] > 7.0)
    assert intent.confidence > other


def test_the_openings_are_the_stretches_of_free_ground_at_their_radius():
    estimator = IntentEstimator(t_junction(), CHAIR)
    down_the_corridor = estimator.openings(np.array([2.0, 0.0, 0.0]))
    assert len(down_the_corridor) == 1 and abs(down_the_corridor[0].position[1]) < 0.2
    at_the_t = IntentEstimator(t_junction(), CHAIR).openings(np.array([7.6, 0.0, 0.0]))
    ys = sorted(d.position[1] for d in at_the_t)
    assert len(at_the_t) == 2 and ys[0] < -2 and ys[-1] > 2  # both branches (the way back is behind)


def test_an_opening_read_again_a_little_farther_on_is_the_one_it_was_until_it_has_moved_on():
    """Down the corridor the way on is read afresh every ``opening_every``: found again within
    ``opening_keep`` of where it was, it is that destination still (its place and its
    cost-to-go kept); farther, a new one, and the cost-to-go of one no longer seen is let go."""
    estimator = IntentEstimator(t_junction(), CHAIR)
    first = estimator.openings(np.array([0.5, 0.0, 0.0]))[0]
    estimator.field(first)
    assert estimator.openings(np.array([1.0, 0.0, 0.0])) == [first]
    assert estimator.openings(np.array([1.5, 0.0, 0.0])) == [first]
    assert first in estimator._fields
    moved_on = estimator.openings(np.array([2.0, 0.0, 0.0]))
    assert len(moved_on) == 1 and moved_on[0] != first
    assert moved_on[0].position[0] - first.position[0] == pytest.approx(1.5, abs=0.15)
    assert first not in estimator._fields
    # kept nothing: read afresh every time, as before
    again = IntentEstimator(t_junction(), CHAIR, IntentConfig(opening_keep=0.0))
    assert again.openings(np.array([0.5, 0.0, 0.0])) != again.openings(np.array([1.0, 0.0, 0.0]))


def test_a_goal_the_human_drives_toward_gains_belief_and_one_driven_from_loses_it():
    grid = OccupancyGrid.from_world(World(), 0.05, covering=[(10, 0), (-10, 0)], padding=1.0)
    ahead = Destination("goal", "ahead", (10.0, 0.0))
    behind = Destination("dock", "behind", (-10.0, 0.0))
    estimator = IntentEstimator(grid, CHAIR, fixed=(ahead, behind))
    poses = [(0.16 * k, 0.0, 0.0) for k in range(20)]
    intent = drive(estimator, poses, [(0.8, 0.0)] * 20)
    beliefs = dict(intent.beliefs)
    assert beliefs[ahead] > 0.3 > 0.01 > beliefs[behind]


def test_a_released_stick_gives_no_evidence():
    estimator = IntentEstimator(t_junction(), CHAIR)
    intent = drive(estimator, [(2.0, 0.0, 0.0)] * 20, [(0.0, 0.0)] * 20)
    priors = np.array([estimator.config.priors[d.kind] for d, _ in intent.beliefs])
    assert np.allclose([b for _, b in intent.beliefs], priors / priors.sum())  # the priors alone


def test_the_human_s_line_is_a_destination_only_where_the_stick_s_path_is_free():
    estimator = IntentEstimator(t_junction(), CHAIR)
    free = estimator.update(0.2, (2.0, 0.0, 0.0), (0.8, 0.0))
    assert any(d.kind == "line" for d, _ in free.beliefs)
    into_the_wall = estimator.update(0.4, (2.0, 0.0, math.pi / 2), (0.8, 0.0))
    assert not any(d.kind == "line" for d, _ in into_the_wall.beliefs)


def test_the_stick_path_backwards_runs_behind_the_chair():
    path = stick_path((0.0, 0.0, 0.0), -0.5, 0.0, 1.0, 0.1)
    assert path[-1, 0] == pytest.approx(-1.0) and np.allclose(path[:, 2], 0.0)
    forward = stick_path((0.0, 0.0, 0.0), 0.5, 0.5, 1.0, 0.1)
    assert forward[-1, 1] > 0 and forward[-1, 2] == pytest.approx(1.0)


def test_the_estimate_is_deterministic():
    runs = [drive(IntentEstimator(t_junction(), CHAIR), *along_corridor_then_turn(1.0)) for _ in range(2)]
    assert runs[0] == runs[1]


def test_fixed_destinations_are_the_goal_the_docks_and_both_sides_of_each_doorway():
    world = World.model_validate({"targets": [
        {"type": "dock", "name": "table", "x": 3.0, "y": 1.0, "theta": 0.5},
        {"type": "doorway", "name": "door", "x": 6.0, "y": 0.0, "theta": 0.0, "width": 0.9}]})
    destinations = fixed_destinations((20.0, 0.0), None, world.targets, IntentConfig(door_beyond=1.5))
    assert [d.kind for d in destinations] == ["goal", "dock", "doorway", "doorway"]
    assert destinations[1].heading == 0.5
    assert {d.position for d in destinations[2:]} == {(7.5, 0.0), (4.5, 0.0)}
    route = fixed_destinations(None, (5.0, 5.0), ())
    assert route == (Destination("route", "route's end", (5.0, 5.0)),)


def test_a_doorway_side_lies_where_the_chair_fits_or_is_none():
    # a door at x = 6 passed along +x: the far side's 1.5 m lands in a wall (the chair fits
    # only from 1.0 m out), the near side fits nowhere on its way in
    world = World.model_validate({"targets": [
        {"type": "doorway", "name": "door", "x": 6.0, "y": 0.0, "theta": 0.0, "width": 0.9}]})
    def fits(x, y):
        return 6.0 < x <= 7.0 or x < 4.0

    destinations = fixed_destinations(None, None, world.targets, IntentConfig(door_beyond=1.5), fits=fits)
    assert [(d.name, d.position) for d in destinations] == [("door (far side)", (7.0, 0.0))]
    assert len(fixed_destinations(None, None, world.targets, IntentConfig(door_beyond=1.5))) == 2


def test_a_prior_for_a_kind_of_destination_that_does_not_exist_is_refused_by_name():
    with pytest.raises(ValueError, match="unknown destination kind.*goall"):
        IntentConfig(priors={"goall": 2.0})
    with pytest.raises(ValueError):
        IntentConfig(priors={"goal": -1.0})
    assert IntentConfig(priors={"goal": 2.0}).priors == {"goal": 2.0}


def test_the_end_of_a_corridor_walled_across_is_no_opening():
    def corridor(end):
        obstacles = [wall("left", [-1, HALF], [12, HALF]), wall("right", [-1, -HALF], [12, -HALF]),
                     wall("back", [-1, -HALF], [-1, HALF])]
        if end is not None:
            obstacles.append(wall("across", [end, -HALF], [end, HALF]))
        world = World.model_validate({"obstacles": obstacles})
        return IntentEstimator(OccupancyGrid.from_world(world, 0.05, padding=1.0), CHAIR, IntentConfig(), ())

    pose = np.array([0.0, 0.0, 0.0])
    assert [d.position[0] > 3.5 for d in corridor(None).openings(pose)] == [True]  # the way on
    assert corridor(4.6).openings(pose) == []  # a pocket 0.3 m past the ring: no way on
