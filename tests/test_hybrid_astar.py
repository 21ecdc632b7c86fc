"""The SE(2) Hybrid A* planner: doorways, corridors, gaps, clutter, reversing, bad inputs.

Every pose of every plan is checked by an independent test: the exact distance between the
footprint rectangle and the world document's obstacles (``test_footprint.exact_gap``, no grid)
must be at least the margin.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from test_footprint import FOOTPRINT, exact_gap
from wheelchair_sim.config import ConfigError
from wheelchair_sim.navigation.hybrid_astar import (HybridAStarConfig, HybridAStarPlanner, Outcome,
                                                    forward_waypoints, wrap)
from wheelchair_sim.navigation.occupancy import OccupancyGrid
from wheelchair_sim.navigation.waypoints import WaypointPath
from wheelchair_sim.plant.world import World

RESOLUTION = 0.025  # m: what a 0.85 m doorway needs (docs/planner.md)
MARGIN = HybridAStarConfig().margin
THICK = 0.1  # m, the walls' thickness


def wall(name, a, b):
    return {"type": "wall", "name": name, "start": list(a), "end": list(b), "thickness": THICK, "height": 1.0}


def box(name, x, y, sx, sy, yaw=0.0):
    return {"type": "box", "name": name, "x": x, "y": y, "size": [sx, sy, 0.8], "yaw": yaw}


def post(name, x, y, r):
    return {"type": "cylinder", "name": name, "x": x, "y": y, "radius": r, "height": 1.0}


def corridor(name, a, b, width):
    """Two walls along a → b (axis-aligned), their inner faces ``width`` m apart."""
    (x0, y0), (x1, y1) = a, b
    off = width / 2 + THICK / 2
    if y0 == y1:
        return [wall(f"{name}_r", (x0, y0 - off), (x1, y0 - off)), wall(f"{name}_l", (x0, y0 + off), (x1, y0 + off))]
    return [wall(f"{name}_r", (x0 + off, y0), (x1 + off, y1)), wall(f"{name}_l", (x0 - off, y0), (x1 - off, y1))]


def hallway_door(width, offset=0.0):
    """A 2 m hallway along x with a wall across at x = 3 holding a ``width`` m door."""
    h = width / 2
    return [*corridor("hall", (-1.0, 0.0), (7.0, 0.0), 2.0),
            wall("left", (3.0, offset + h), (3.0, 1.0)), wall("right", (3.0, -1.0), (3.0, offset - h))]


def plan_in(obstacles, start, goal, heading=None, config=None, padding=0.5):
    world = World.model_validate({"obstacles": obstacles})
    grid = OccupancyGrid.from_world(world, RESOLUTION, covering=[goal], padding=padding)
    planner = HybridAStarPlanner(grid, config=config)
    return world, grid, planner, planner.plan(start, goal, heading)


def assert_sound(world, result, goal, heading=None):
    """FOUND, ends at the goal, and the footprint keeps the margin at every pose, exactly."""
    assert result.found, result.message
    poses = result.poses
    assert poses.shape[1] == 3 and len(result.directions) == len(poses) - 1
    assert np.all(np.abs(poses[:, 2]) <= math.pi + 1e-12)
    assert math.dist(poses[-1, :2], goal) <= HybridAStarConfig().goal_tolerance + 1e-9
    if heading is not None:
        assert abs(wrap(poses[-1, 2] - heading)) <= HybridAStarConfig().goal_heading_tolerance + 1e-9
    exact = np.array([exact_gap(world, pose) for pose in poses])
    assert np.min(exact) >= MARGIN - 1e-9, f"pose {poses[np.argmin(exact)]} is {np.min(exact):.3f} m from an obstacle"
    assert result.clearance <= np.min(exact) + 1e-9  # the reported gap is never optimistic
    # Consecutive poses are close: the corners move by at most about the sweep step.
    steps = np.hypot(*np.diff(poses[:, :2], axis=0).T) + FOOTPRINT.circumscribed_radius * np.abs(
        wrap(np.diff(poses[:, 2])))
    assert np.max(steps) <= 2 * HybridAStarConfig().sweep_step + 1e-6


@pytest.mark.parametrize("width, offset", [(0.85, 0.0), (0.9, 0.0), (0.9, 0.4)])
def test_doorway_in_a_wall_across_a_hallway(width, offset):
    world, grid, _, result = plan_in(hallway_door(width, offset), [0.0, 0.0, 0.0], [6.0, 0.0])
    assert_sound(world, result, [6.0, 0.0])
    at_door = np.argmin(np.abs(result.poses[:, 0] - 3.0))
    assert abs(result.poses[at_door, 1] - offset) < width / 2 - FOOTPRINT.half_width


def test_door_off_a_corridor_at_a_right_angle():
    # A 1.5 m corridor along x; a 0.9 m door in its left wall at x = 4 into a room.
    half = 0.75 + THICK / 2
    obstacles = [wall("right", (-1.0, -half), (7.0, -half)),
                 wall("left_a", (-1.0, half), (3.55, half)), wall("left_b", (4.45, half), (7.0, half)),
                 *corridor("room", (4.0, half), (4.0, 4.0), 3.0), wall("room_end", (2.5, 4.0), (5.5, 4.0))]
    goal = [4.0, 2.6]
    world, _, _, result = plan_in(obstacles, [0.0, 0.0, 0.0], goal, heading=math.pi / 2)
    assert_sound(world, result, goal, math.pi / 2)


def _door_off_a_corridor():
    half = 0.75 + THICK / 2
    return [wall("right", (-1.0, -half), (7.0, -half)),
            wall("left_a", (-1.0, half), (3.55, half)), wall("left_b", (4.45, half), (7.0, half)),
            *corridor("room", (4.0, half), (4.0, 4.0), 3.0), wall("room_end", (2.5, 4.0), (5.5, 4.0))]


@pytest.mark.parametrize("heading", [None, math.pi / 2])
def test_beside_a_door_off_a_corridor_the_way_in_is_a_turn_on_the_spot_and_straight_on(heading):
    # The chair stands in the corridor by the door, nearer its far wall: no arc of its least
    # radius fits between that wall and the jambs, a turn about its axle does. The shot of a
    # chair that turns on the spot finds it at once, forwards, keeping the margin exactly.
    goal = [4.0, 2.6]
    world, _, _, result = plan_in(_door_off_a_corridor(), [4.0, -0.2, 0.0], goal, heading=heading)
    assert_sound(world, result, goal, heading)
    assert result.expansions <= 1
    runs = [direction for direction, _ in result.stretches()]
    assert runs == [0, 1], runs
    assert abs(result.stretches()[0][1][-1, 2] - math.pi / 2) < 0.05  # faces the door, then drives


@pytest.mark.parametrize("start_heading", [0.0, 0.2])
def test_down_a_hallway_the_plan_keeps_to_its_middle(start_heading):
    # A 2.3 m hallway: 0.825 m a side for the chair in its middle, short of the 0.9 m
    # preferred clearance, so every pose pays a little. The soft cost must read the gaps as
    # they are: read as the quick lower bounds that suffice for the hard margin (the centre's
    # free disc less the farthest corner, 0.2 m here), the middle looked worse than a wall's
    # side and the way dog-legged to 0.18 m from a wall.
    from wheelchair_sim.navigation.deliberative import LayerPlanner
    hall = corridor("hall", (-2.0, 0.0), (20.0, 0.0), 2.3)
    world, _, _, result = plan_in(hall, [1.36, 0.01, start_heading], [18.0, 0.0], config=LayerPlanner(),
                                  padding=6.0)
    assert_sound(world, result, [18.0, 0.0])
    exact = np.array([exact_gap(world, pose) for pose in result.poses])
    assert np.min(exact) > 0.6, np.min(exact)
    assert np.all(result.directions == 1)
    along = result.poses[result.poses[:, 0] > 4.0]
    assert np.max(np.abs(along[:, 1])) < 0.1  # in the middle, not beside a wall


@pytest.mark.parametrize("width", [1.2, 1.5])
def test_l_shaped_corridor(width):
    # Along x from (−1, 0) to (4, 0), then up to (4, 5): the outer walls closed.
    w, t = width / 2, THICK / 2
    obstacles = [wall("south", (-1.0, -w - t), (4 + w + THICK, -w - t)), wall("east", (4 + w + t, -w - THICK), (4 + w + t, 5.0)),
                 wall("north", (-1.0, w + t), (4 - w, w + t)), wall("west", (4 - w - t, w), (4 - w - t, 5.0)),
                 wall("back", (-1.0 - t, -w - THICK), (-1.0 - t, w + THICK))]
    goal = [4.0, 4.0]
    world, _, _, result = plan_in(obstacles, [0.0, 0.0, 0.0], goal, heading=math.pi / 2)
    assert_sound(world, result, goal, math.pi / 2)
    assert np.all(result.directions >= 0)  # no need to reverse round an L


@pytest.mark.parametrize("goal, heading", [([5.0, 3.5], math.pi / 2), ([5.0, -3.5], -math.pi / 2)])
def test_t_junction_each_branch(goal, heading):
    # A 1.2 m stem along x meets a 1.2 m crossing corridor along y at x = 5.
    w, t = 0.6, THICK / 2
    obstacles = [wall("stem_s", (-1.0, -w - t), (5 - w, -w - t)), wall("stem_n", (-1.0, w + t), (5 - w, w + t)),
                 wall("cross_w_s", (5 - w - t, -4.5), (5 - w - t, -w)), wall("cross_w_n", (5 - w - t, w), (5 - w - t, 4.5)),
                 wall("cross_e", (5 + w + t, -4.5), (5 + w + t, 4.5))]
    world, _, _, result = plan_in(obstacles, [0.0, 0.0, 0.0], goal, heading=heading)
    assert_sound(world, result, goal, heading)


def test_gap_of_one_metre_between_two_boxes():
    # Two long boxes across a 4 m wide hall leave a 1.0 m gap at y = 0.5.
    obstacles = [*corridor("hall", (-1.0, 0.0), (7.0, 0.0), 4.0),
                 box("a", 3.0, 1.5, 0.6, 1.0), box("b", 3.0, -1.0, 0.6, 2.0)]
    world, _, _, result = plan_in(obstacles, [0.0, 0.0, 0.0], [6.0, 0.0])
    assert_sound(world, result, [6.0, 0.0])


def test_crate_in_a_corridor():
    # A 1.4 m corridor; a 0.45 m crate against its right wall leaves 0.95 m.
    obstacles = [*corridor("c", (-1.0, 0.0), (7.0, 0.0), 1.4), box("crate", 3.0, -0.7 + 0.225, 0.6, 0.45)]
    world, _, _, result = plan_in(obstacles, [0.0, 0.0, 0.0], [6.0, 0.0], heading=0.0)
    assert_sound(world, result, [6.0, 0.0], 0.0)
    at_crate = np.argmin(np.abs(result.poses[:, 0] - 3.0))
    assert result.poses[at_crate, 1] > 0.1  # it passes on the free side


def test_room_with_six_obstacles():
    obstacles = [*corridor("room", (-1.0, 0.0), (7.0, 0.0), 6.0), wall("w", (-1.0, -3.0), (-1.0, 3.0)),
                 wall("e", (7.0, -3.0), (7.0, 3.0)),
                 box("b1", 1.8, 0.3, 0.8, 0.8, 0.3), box("b2", 3.5, -1.2, 1.0, 0.6), box("b3", 5.0, 1.0, 0.6, 1.2, -0.4),
                 post("c1", 2.6, -0.6, 0.3), post("c2", 4.2, 0.6, 0.25), post("c3", 5.6, -0.8, 0.2)]
    goal = [6.2, 0.0]
    world, _, _, result = plan_in(obstacles, [0.0, 0.0, 0.0], goal)
    assert_sound(world, result, goal)


@pytest.mark.parametrize("width", [1.3, 1.5])
def test_keeps_to_the_middle_of_a_corridor(width):
    # Start and goal 0.2 m left of the middle: the straight line between them is clear, but
    # the clearance cost (and the smoother) take the middle stretch to the middle.
    obstacles = corridor("c", (-1.0, 0.0), (8.0, 0.0), width)
    world, _, _, result = plan_in(obstacles, [0.0, 0.2, 0.0], [7.0, 0.2], heading=0.0)
    assert_sound(world, result, [7.0, 0.2], 0.0)
    middle = (result.poses[:, 0] > 2.0) & (result.poses[:, 0] < 5.0)
    assert np.max(np.abs(result.poses[middle, 1])) < 0.06


def test_backs_out_of_a_dead_end():
    # A 1.2 m dead end too narrow to turn in (the footprint's diagonal is 1.23 m): the chair
    # faces its end wall, the goal is behind it in the room outside.
    w, t = 0.6, THICK / 2
    obstacles = [wall("s", (0.0, -w - t), (4.0, -w - t)), wall("n", (0.0, w + t), (4.0, w + t)),
                 wall("end", (4.0 + t, -w - THICK), (4.0 + t, w + THICK)),
                 *corridor("room", (-4.0, 0.0), (0.0 - t, 0.0), 4.0), wall("room_w", (-4.0, -2.0), (-4.0, 2.0)),
                 wall("room_s", (-t, -2.0), (-t, -w - THICK)), wall("room_n", (-t, w + THICK), (-t, 2.0))]
    start, goal = [3.0, 0.0, 0.0], [-2.0, 0.0]
    world, _, _, result = plan_in(obstacles, start, goal)
    assert_sound(world, result, goal)
    assert np.any(result.directions < 0)
    inside = result.poses[:, 0] > 0.5
    assert np.all(np.abs(wrap(result.poses[inside, 2])) < math.radians(25))  # it never turned in there


@pytest.mark.parametrize("goal, outcome, words", [
    ([3.0, 0.0], Outcome.GOAL_BLOCKED, "inside an obstacle"),
    ([5.0, 2.5], Outcome.UNREACHABLE, "goal is walled in"),
    ([40.0, 0.0], Outcome.GOAL_BLOCKED, "off the map"),
])
def test_bad_goals_are_outcomes(goal, outcome, words):
    obstacles = [box("crate", 3.0, 0.0, 0.6, 0.6), wall("pen_s", (4.0, 2.0), (6.0, 2.0)), wall("pen_n", (4.0, 3.0), (6.0, 3.0)),
                 wall("pen_w", (4.0, 2.0), (4.0, 3.0)), wall("pen_e", (6.0, 2.0), (6.0, 3.0))]
    world = World.model_validate({"obstacles": obstacles})
    grid = OccupancyGrid.from_world(world, RESOLUTION, covering=[[6.0, 0.0]], padding=1.0)
    result = HybridAStarPlanner(grid).plan([0.0, 0.0, 0.0], goal)
    assert result.outcome is outcome and words in result.message, result.message
    assert len(result.poses) == 0 and not result.found


def test_bad_starts_and_inputs_are_outcomes():
    world = World.model_validate({"obstacles": [box("crate", 3.0, 0.0, 0.6, 0.6)]})
    grid = OccupancyGrid.from_world(world, RESOLUTION, covering=[[6.0, 0.0]], padding=1.0)
    planner = HybridAStarPlanner(grid)
    inside = planner.plan([2.5, 0.0, 0.0], [6.0, 0.0])
    assert inside.outcome is Outcome.START_BLOCKED and "overlaps an obstacle by" in inside.message
    assert "start (2.50, 0.00)" in inside.message
    for start, goal, heading in [([np.nan, 0.0, 0.0], [6.0, 0.0], None), ([0.0, 0.0, 0.0], [6.0, np.inf], None),
                                 ([0.0, 0.0, 0.0], [6.0, 0.0], math.nan), ([0.0, 0.0], [6.0, 0.0], None)]:
        result = planner.plan(start, goal, heading)
        assert result.outcome is Outcome.INVALID_INPUT and result.message
    with pytest.raises(ConfigError):
        HybridAStarPlanner(grid, config={"heading_bins": 2})
    with pytest.raises(ConfigError):
        HybridAStarPlanner(grid, config={"margin": 0.4, "preferred_clearance": 0.3})


@pytest.mark.parametrize("gap, heading", [(0.015, -0.5), (0.01, 0.3), (0.02, -0.2)])
def test_a_start_nearer_than_the_margin_is_planned_out_never_closer(gap, heading):
    """The chair pushed or rolled within the margin of a wall (it happens in a tight turn):
    the way out may keep less than the margin where it starts, never less than the start
    does, and keeps the margin once out."""
    obstacles = corridor("hall", (-1.0, 0.0), (7.0, 0.0), 2.0)
    world, _, planner, _ = plan_in(obstacles, [1.0, 0.0, 0.0], [6.0, 0.0])
    start = [1.0, 0.0, heading]
    # slid toward the left wall until the footprint is `gap` from it on the planner's grid
    low, high = 0.0, 1.0
    for _ in range(60):
        start[1] = (low + high) / 2
        low, high = (start[1], high) if planner.gaps([start])[0] > gap else (low, start[1])
    start_gap = float(planner.gaps([start])[0])
    assert start_gap < MARGIN
    result = planner.plan(start, [6.0, 0.0])
    assert result.found, result.message
    gaps = planner.gaps(result.poses)
    assert np.min(gaps) >= start_gap - 0.002 - 1e-9  # never closer than the start, but the give
    assert result.clearance <= np.min(gaps) + 1e-9
    out = np.flatnonzero(gaps >= MARGIN)[0]
    assert np.all(gaps[out:] >= MARGIN - 1e-9)  # once out, the margin
    assert np.min([exact_gap(world, pose) for pose in result.poses]) >= np.min(gaps) - 1e-9  # the grid errs safe
    # stood within a few millimetres, nothing plans it out: a clear message
    low, high = 0.0, 1.0
    for _ in range(60):
        start[1] = (low + high) / 2
        low, high = (start[1], high) if planner.gaps([start])[0] > 0.002 else (low, start[1])
    blocked = planner.plan(start, [6.0, 0.0])
    assert blocked.outcome is Outcome.START_BLOCKED and "must stand" in blocked.message, blocked.outcome


def test_same_input_same_output():
    obstacles = hallway_door(0.9, 0.4)
    _, _, planner, first = plan_in(obstacles, [0.0, 0.3, 0.2], [6.0, -0.3])
    second = planner.plan([0.0, 0.3, 0.2], [6.0, -0.3])
    again = plan_in(obstacles, [0.0, 0.3, 0.2], [6.0, -0.3])[3]
    for other in (second, again):
        assert other.outcome is first.outcome and other.expansions == first.expansions
        assert np.array_equal(other.poses, first.poses) and np.array_equal(other.directions, first.directions)
        assert other.cost == first.cost


def test_forward_waypoints_keep_the_margin_along_the_spline():
    world, grid, planner, result = plan_in(hallway_door(0.9, 0.4), [0.0, 0.0, 0.0], [6.0, 0.0])
    assert result.found
    for direction, poses in result.stretches():
        if direction != 1 or len(poses) < 3:
            continue
        points = forward_waypoints(poses, grid, planner.footprint, MARGIN)
        assert points is not None and 2 <= len(points) < len(poses)
        path = WaypointPath(points, start_heading=float(poses[0, 2])).path
        s = np.linspace(0.0, path.length, int(path.length / 0.01) + 2)
        exact = [exact_gap(world, pose) for pose in path.configurations(s)[::4]]
        assert min(exact) >= MARGIN - 1e-9
