"""The footprint rectangle's clearance on an occupancy grid, against exact geometry.

The reference is computed another way: the exact distance between the rectangle and each
obstacle of the world document (convex polygons by the separating-axis test and vertex-to-edge
distances; discs by the rectangle's signed distance at the centre), never the grid.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from wheelchair_sim.navigation.footprint import Footprint, clearance, field_lookup
from wheelchair_sim.navigation.occupancy import OccupancyGrid
from wheelchair_sim.plant.chair import ChairSpec, DriveGeometry
from wheelchair_sim.plant.world import Box, Cylinder, Wall, World

CHAIR = DriveGeometry.of(ChairSpec())
FOOTPRINT = Footprint.of(CHAIR)


# --- exact geometry (the reference) ----------------------------------------------------------

def _segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    ab = b - a
    t = np.clip(np.dot(p - a, ab) / np.dot(ab, ab), 0.0, 1.0)
    return float(np.linalg.norm(p - (a + t * ab)))


def _polygons_overlap(p: np.ndarray, q: np.ndarray) -> bool:
    """Separating-axis test for convex polygons (vertices in order)."""
    for poly in (p, q):
        for a, b in zip(poly, np.roll(poly, -1, axis=0)):
            normal = np.array([a[1] - b[1], b[0] - a[0]])
            if np.max(p @ normal) < np.min(q @ normal) or np.max(q @ normal) < np.min(p @ normal):
                return False
    return True


def _box_corners(box: Box) -> np.ndarray:
    c, s = math.cos(box.yaw), math.sin(box.yaw)
    hx, hy = box.size[0] / 2, box.size[1] / 2
    local = np.array([[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy]])
    return np.array([box.x, box.y]) + local @ np.array([[c, s], [-s, c]])


def exact_gap(world: World, pose, footprint: Footprint = FOOTPRINT) -> float:
    """The exact least gap (m) between the footprint at ``pose`` and the world's obstacles:
    positive apart, ≤ 0 (0, or minus a disc's reach in) when they overlap."""
    pose = np.asarray(pose, dtype=float)
    rect = footprint.corners(pose[None, :])[0]
    best = math.inf
    for obstacle in world.obstacles:
        if isinstance(obstacle, Wall):
            obstacle = obstacle.as_box()
        if isinstance(obstacle, Cylinder):
            local = footprint.to_body(pose[None, :], np.array([[[obstacle.x, obstacle.y]]]))[0]
            best = min(best, float(footprint.signed_distance(local)[0]) - obstacle.radius)
            continue
        box = _box_corners(obstacle)
        if _polygons_overlap(rect, box):
            best = min(best, 0.0)
            continue
        gap = min(min(_segment_distance(p, a, b) for a, b in zip(box, np.roll(box, -1, axis=0))) for p in rect)
        gap = min(gap, min(min(_segment_distance(p, a, b) for a, b in zip(rect, np.roll(rect, -1, axis=0)))
                           for p in box))
        best = min(best, gap)
    return best


def _random_world(seed: int) -> World:
    rng = np.random.default_rng(seed)
    obstacles = []
    for k in range(14):
        x, y = (float(v) for v in rng.uniform(-3, 3, 2))
        if k % 2:
            obstacles.append({"type": "cylinder", "name": f"post{k}", "x": x, "y": y,
                              "radius": float(rng.uniform(0.03, 0.3)), "height": 1.0})
        else:
            obstacles.append({"type": "box", "name": f"box{k}", "x": x, "y": y, "yaw": float(rng.uniform(-3, 3)),
                              "size": [float(rng.uniform(0.04, 0.7)), float(rng.uniform(0.04, 0.7)), 1.0]})
    return World.model_validate({"obstacles": obstacles})


# --- the tests -------------------------------------------------------------------------------

def test_footprint_of_the_chair():
    assert (FOOTPRINT.front, FOOTPRINT.rear, FOOTPRINT.half_width) == (0.8, 0.25, 0.325)
    assert FOOTPRINT.circumscribed_radius == pytest.approx(CHAIR.circumscribed_radius)
    assert FOOTPRINT.inscribed_radius == pytest.approx(0.325)
    corners = FOOTPRINT.corners([[1.0, 2.0, math.pi / 2]])[0]
    assert np.allclose(corners, [[0.675, 2.8], [0.675, 1.75], [1.325, 1.75], [1.325, 2.8]])


@pytest.mark.parametrize("resolution", [0.05, 0.025])
def test_never_optimistic_and_tight_on_random_obstacles(resolution):
    world = _random_world(7)
    grid = OccupancyGrid.from_world(world, resolution, padding=2.0)
    rng = np.random.default_rng(11)
    poses = np.column_stack([rng.uniform(-3, 3, 400), rng.uniform(-3, 3, 400), rng.uniform(-math.pi, math.pi, 400)])
    got = clearance(grid, poses, footprint=FOOTPRINT)
    truth = np.array([exact_gap(world, pose) for pose in poses])
    h = resolution * math.sqrt(2) / 2
    # Never more than the truth: an overlap is never reported clear, a gap never larger.
    assert np.all(got <= np.maximum(truth, 0.0) + 1e-9)
    assert not np.any((truth <= 0) & (got > 0))
    # Tight near obstacles: less by at most the grid's error (4h) and half the outline spacing.
    near = (truth > 0) & (truth < 0.5)
    assert near.sum() > 50
    assert np.max(truth[near] - got[near]) <= 4 * h + resolution / 2 + 1e-9


def test_a_post_inside_the_rectangle_is_caught():
    world = World.model_validate({"obstacles": [
        {"type": "cylinder", "name": "post", "x": 0.3, "y": 0.0, "radius": 0.15, "height": 1.0}]})
    grid = OccupancyGrid.from_world(world, 0.025, padding=2.0)
    # The post sits wholly inside the rectangle: its outline is 0.175 m from it at the sides.
    gap = clearance(grid, [[0.0, 0.0, 0.0]], footprint=FOOTPRINT)[0]
    assert gap <= -0.15  # it reaches 0.175 m + 0.15 m in from the sides; at least its radius
    # Moved clear, the same call sees the gap.
    assert clearance(grid, [[-1.0, 0.0, 0.0]], footprint=FOOTPRINT)[0] == pytest.approx(
        exact_gap(world, [-1.0, 0.0, 0.0]), abs=0.08)
    # A thin sensed point inside, too.
    empty = OccupancyGrid([-3, -3], (240, 240), 0.025)
    empty.mark_occupied([(0.5, 0.1)])
    assert clearance(empty, [[0.0, 0.0, 0.0]], footprint=FOOTPRINT)[0] <= 0


def test_fast_paths_keep_their_promise():
    world = _random_world(3)
    grid = OccupancyGrid.from_world(world, 0.025, padding=2.0)
    rng = np.random.default_rng(5)
    poses = np.column_stack([rng.uniform(-4, 4, 300), rng.uniform(-4, 4, 300), rng.uniform(-math.pi, math.pi, 300)])
    full = clearance(grid, poses, footprint=FOOTPRINT)
    quick = clearance(grid, poses, footprint=FOOTPRINT, needed=0.2, floor=0.05)
    # Between the bounds the answer is the full one; above, a lower bound of it beyond `needed`;
    # below, some value below `floor`.
    middle = (quick >= 0.05) & (quick < 0.2)
    assert middle.sum() > 20
    assert np.allclose(quick[middle], full[middle])
    above = quick >= 0.2
    assert np.all(full[above] >= quick[above] - 1e-12)
    assert np.all(quick[full < 0.05] < 0.05)


def test_off_the_map_and_bad_poses():
    grid = OccupancyGrid([0, 0], (40, 40), 0.05)  # 2 × 2 m, nothing occupied
    gaps = clearance(grid, [[1.0, 1.0, 0.0], [1.9, 1.0, 0.0], [np.nan, 1.0, 0.0]], footprint=FOOTPRINT)
    assert gaps[0] == math.inf  # nothing occupied anywhere
    assert gaps[1] <= 0  # its front reaches off the map: unknown ground
    assert gaps[2] == -math.inf
    # field_lookup reads as OccupancyGrid.clearance inside, never more at the edge.
    world = _random_world(1)
    grid = OccupancyGrid.from_world(world, 0.05, padding=1.0)
    rng = np.random.default_rng(2)
    x, y = rng.uniform(-5, 5, 2000), rng.uniform(-5, 5, 2000)
    mine, theirs = field_lookup(grid, x, y), grid.clearance(x, y)
    inner = grid.contains(x - 0.05, y - 0.05) & grid.contains(x + 0.05, y + 0.05)
    assert np.allclose(mine[inner], theirs[inner])
    assert np.all(mine[grid.contains(x, y)] <= theirs[grid.contains(x, y)] + 1e-12)
    # Off the grid by more than half a cell: ``outside``.
    far = ~(grid.contains(x - 0.025, y - 0.025) | grid.contains(x + 0.025, y + 0.025)
            | grid.contains(x - 0.025, y + 0.025) | grid.contains(x + 0.025, y - 0.025))
    assert far.sum() > 100 and np.all(mine[far] == 0.0)
