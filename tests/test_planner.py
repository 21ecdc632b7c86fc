"""Collision-free way-points: the paper's obstacle and its variations planned round with the
margin kept along the whole spline (checked against the exact footprint rectangle and the exact
obstacle boxes), and the cases with no plan told as outcomes."""
import fnmatch
import math

import numpy as np
import pytest

from wheelchair_sim.config import ConfigError
from wheelchair_sim.navigation.waypoints import WaypointPath
from wheelchair_sim.navigation.occupancy import OccupancyGrid, inflation_for
from wheelchair_sim.navigation.planner import PlanOutcome, WaypointPlanner, footprint_clearance
from wheelchair_sim.plant.chair import ChairSpec, DriveGeometry
from wheelchair_sim.plant.world import Box, Wall, World
from wheelchair_sim.runtime.scenario import load_scenario

MARGIN = 0.2
A, B = (0.0, 0.0), (20.0, 0.0)


@pytest.fixture(scope="module")
def paper():
    """The paper's scenario as the DL would see it: its world and the chair its plant loads."""
    scenario = load_scenario("paper_obstacle")
    return scenario.world, scenario.chair


def plan(world: World, chair: DriveGeometry, start=A, goal=B, margin=MARGIN):
    grid = OccupancyGrid.from_world(world, inflation=inflation_for(chair, margin), covering=[goal])
    return WaypointPlanner(grid, chair, margin=margin).plan(start, goal)


def crate(name, x, y, size=0.6):
    return Box(type="box", name=name, x=x, y=y, size=(size, size, 0.8))


# --- the exact geometry, computed without the grid ------------------------------------------

def footprint_polygon(chair: DriveGeometry, pose) -> np.ndarray:
    x, y, theta = pose
    front, rear, half = chair.footprint_front, chair.footprint_rear, chair.footprint_half_width
    local = np.array([(front, half), (-rear, half), (-rear, -half), (front, -half)])
    c, s = math.cos(theta), math.sin(theta)
    return local @ np.array([[c, s], [-s, c]]) + (x, y)


def box_polygon(box: Box) -> np.ndarray:
    L, W = box.size[0] / 2, box.size[1] / 2
    c, s = math.cos(box.yaw), math.sin(box.yaw)
    local = np.array([(L, W), (-L, W), (-L, -W), (L, -W)])
    return local @ np.array([[c, s], [-s, c]]) + (box.x, box.y)


def _overlap(P, Q) -> bool:
    """Separating-axis test for two convex polygons."""
    for polygon in (P, Q):
        edges = np.roll(polygon, -1, axis=0) - polygon
        for nx, ny in np.column_stack([-edges[:, 1], edges[:, 0]]):
            p, q = P @ (nx, ny), Q @ (nx, ny)
            if p.max() < q.min() or q.max() < p.min():
                return False
    return True


def _point_segment(points, a, b) -> np.ndarray:
    t = np.clip(((points - a) @ (b - a)) / ((b - a) @ (b - a)), 0.0, 1.0)
    return np.linalg.norm(points - (a + t[:, None] * (b - a)), axis=1)


def polygon_gap(P, Q) -> float:
    """Exact distance between two convex polygons (0 when they overlap)."""
    if _overlap(P, Q):
        return 0.0
    gaps = [_point_segment(P, Q[k], Q[(k + 1) % len(Q)]).min() for k in range(len(Q))]
    gaps += [_point_segment(Q, P[k], P[(k + 1) % len(P)]).min() for k in range(len(P))]
    return float(min(gaps))


def exact_clearance(world: World, chair: DriveGeometry, result, spacing=0.01) -> float:
    """The least gap between the footprint rectangle and any obstacle along the whole spline."""
    path = result.path.path
    poses = path.configurations(np.arange(0.0, path.length + spacing, spacing))
    boxes = [box_polygon(o.as_box() if isinstance(o, Wall) else o) for o in world.obstacles]
    return min(polygon_gap(footprint_polygon(chair, pose), box) for pose in poses for box in boxes)


# --- the footprint ------------------------------------------------------------------------

def test_the_scenarios_chair_footprint_is_chair_specs_and_its_discs_cover_it(paper):
    _, chair = paper
    assert chair == DriveGeometry.of(ChairSpec())  # read through pybullet, the same numbers
    centres, radius = chair.footprint_discs(3)
    corners = footprint_polygon(chair, (0.0, 0.0, 0.0))
    edges = np.concatenate([np.linspace(corners[k], corners[(k + 1) % 4], 50) for k in range(4)])
    nearest_disc = np.min([np.hypot(edges[:, 0] - c, edges[:, 1]) for c in centres], axis=0)
    assert np.all(nearest_disc <= radius + 1e-12)
    assert chair.circumscribed_radius == pytest.approx(math.hypot(0.8, 0.325))


# --- the paper's obstacle and its variations ----------------------------------------------

def test_the_papers_obstacle_is_passed_with_the_margin_kept_along_the_whole_spline(paper):
    world, chair = paper
    result = plan(world, chair)
    assert result.found, result.message
    assert 3 <= len(result.waypoints) <= 8
    assert np.allclose(result.waypoints[0], A) and np.allclose(result.waypoints[-1], B)
    assert result.clearance >= MARGIN
    assert exact_clearance(world, chair, result) >= MARGIN


@pytest.mark.parametrize("obstacles", [
    pytest.param((crate("obstacle", 12.0, 0.3),), id="moved +0.3 m"),
    pytest.param((crate("obstacle", 12.0, -0.3),), id="moved -0.3 m"),
    pytest.param((crate("obstacle", 12.0, 0.6),), id="moved +0.6 m"),
    pytest.param((crate("obstacle", 12.0, -0.6),), id="moved -0.6 m"),
    pytest.param((crate("first", 8.0, 0.4), crate("second", 12.0, -0.4)), id="two staggered"),
])
def test_moved_or_staggered_obstacles_are_still_passed_clear(paper, obstacles):
    _, chair = paper
    world = World(obstacles=obstacles)
    result = plan(world, chair)
    assert result.found, result.message
    assert exact_clearance(world, chair, result) >= MARGIN


def test_an_l_shaped_corridor_is_turned_with_the_margin_kept():
    chair = DriveGeometry.of(ChairSpec())
    walls = [((-1.5, -1.2), (8.0, -1.2)), ((-1.5, 1.2), (5.6, 1.2)), ((5.6, 1.2), (5.6, 8.0)),
             ((8.0, -1.2), (8.0, 8.0)), ((-1.5, -1.2), (-1.5, 1.2)), ((5.6, 8.0), (8.0, 8.0))]
    world = World(obstacles=tuple(Wall(type="wall", name=f"w{k}", start=a, end=b)
                                  for k, (a, b) in enumerate(walls)))
    result = plan(world, chair, start=(0.0, 0.0), goal=(6.8, 6.0))
    assert result.found, result.message
    assert exact_clearance(world, chair, result) >= MARGIN


def test_where_the_spline_cuts_a_corner_the_grid_path_lends_it_way_points():
    # The shortest path (no clearance cost) between staggered obstacles: the spline through the
    # pruned way-points alone swings into the second one.
    chair = DriveGeometry.of(ChairSpec())
    world = World(obstacles=(crate("first", 8.0, 0.4), crate("second", 12.0, -0.4)))
    grid = OccupancyGrid.from_world(world, inflation=inflation_for(chair, MARGIN), covering=[B])
    planner = WaypointPlanner(grid, chair, margin=MARGIN, clearance_weight=0.0)
    result = planner.plan(A, B)
    assert result.found, result.message
    pruned = WaypointPath(result.grid_path[planner._prune(result.grid_path)]).path
    poses = pruned.configurations(np.linspace(0.0, pruned.length, 2000))
    assert np.min(footprint_clearance(grid, chair, poses)) < MARGIN
    assert len(result.waypoints) > len(planner._prune(result.grid_path))
    assert exact_clearance(world, chair, result) >= MARGIN


def test_a_goal_the_chair_cannot_face_is_no_smooth_path_not_a_collision():
    # A dead end 1 m deep: the reference point fits at the goal, the footprint driving in does not.
    chair = DriveGeometry.of(ChairSpec())
    walls = [((-1.5, -1.2), (5.0, -1.2)), ((-1.5, 1.2), (5.0, 1.2)), ((5.0, -1.2), (5.0, 1.2)),
             ((-1.5, -1.2), (-1.5, 1.2))]
    world = World(obstacles=tuple(Wall(type="wall", name=f"w{k}", start=a, end=b)
                                  for k, (a, b) in enumerate(walls)))
    result = plan(world, chair, goal=(4.0, 0.0))
    assert result.outcome is PlanOutcome.NO_SMOOTH_PATH
    assert fnmatch.fnmatchcase(result.message, "the chair's footprint along the spline overlaps an "
                               "obstacle by 0.* m at (3.9*, *) heading *°; the margin is 0.20 m"), result.message


def test_a_sensed_obstacle_on_the_line_is_planned_round(paper):
    world, chair = paper
    grid = OccupancyGrid.from_world(world, inflation=inflation_for(chair, MARGIN), covering=[B])
    planner = WaypointPlanner(grid, chair, margin=MARGIN)
    version = grid.version
    ring = [(5.0 + 0.25 * math.cos(a), 0.25 * math.sin(a)) for a in np.linspace(0, 2 * math.pi, 40)]
    grid.mark_occupied(ring)  # a bin seen at (5, 0) by a range sensor
    assert grid.version > version
    result = planner.plan(A, B)
    assert result.found, result.message
    sensed = World(obstacles=(*world.obstacles, crate("bin", 5.0, 0.0, size=0.5)))
    assert exact_clearance(sensed, chair, result) >= MARGIN


# --- no plan: outcomes with a message -----------------------------------------------------

def test_a_closed_corridor_with_a_wall_across_is_unreachable(paper):
    _, chair = paper
    sides = [((-1.0, -1.5), (21.0, -1.5)), ((-1.0, 1.5), (21.0, 1.5)),
             ((-1.0, -1.5), (-1.0, 1.5)), ((21.0, -1.5), (21.0, 1.5)), ((10.0, -1.5), (10.0, 1.5))]
    world = World(obstacles=tuple(Wall(type="wall", name=f"w{k}", start=a, end=b) for k, (a, b) in enumerate(sides)))
    result = plan(world, chair)
    assert result.outcome is PlanOutcome.UNREACHABLE
    assert result.message == "no path from (0.00, 0.00) to (20.00, 0.00) keeps 0.57 m from the obstacles"
    assert len(result.waypoints) == 0 and result.path is None


@pytest.mark.parametrize("start, goal, outcome, message", [
    ((12.0, 0.1), B, PlanOutcome.START_BLOCKED, "start (12.00, 0.10) is inside an obstacle"),
    (A, (12.1, -0.2), PlanOutcome.GOAL_BLOCKED, "goal (12.10, -0.20) is inside an obstacle"),
    ((11.4, 0.0), B, PlanOutcome.START_BLOCKED, "start (11.40, 0.00) is 0.2* m from an obstacle; the "
     "chair needs 0.57 m (its footprint's discs 0.37 m + margin 0.20 m)"),
    ((-50.0, 0.0), B, PlanOutcome.START_BLOCKED, "start (-50.00, 0.00) is off the map (unknown ground)"),
])
def test_a_start_or_goal_in_or_by_an_obstacle_is_an_outcome_not_a_crash(paper, start, goal, outcome, message):
    world, chair = paper
    result = plan(world, chair, start=start, goal=goal)
    assert result.outcome is outcome and not result.found
    assert fnmatch.fnmatchcase(result.message, message), result.message
    assert len(result.waypoints) == 0 and result.path is None


def test_a_grid_inflated_less_than_the_chair_needs_is_refused(paper):
    world, chair = paper
    grid = OccupancyGrid.from_world(world, inflation=0.3)
    with pytest.raises(ConfigError, match="inflated by 0.300 m, less than the chair's footprint discs"):
        WaypointPlanner(grid, chair, margin=MARGIN)


def test_footprint_clearance_turns_with_the_heading(paper):
    world, chair = paper
    grid = OccupancyGrid.from_world(world, covering=[B])
    # 1.2 m before the obstacle's face: facing it the footprint's front reaches 0.8 m towards it
    facing = footprint_clearance(grid, chair, [(10.5, 0.0, 0.0)])[0]
    away = footprint_clearance(grid, chair, [(10.5, 0.0, math.pi)])[0]
    assert facing < away
    assert facing <= polygon_gap(footprint_polygon(chair, (10.5, 0.0, 0.0)), box_polygon(world.obstacles[0]))
