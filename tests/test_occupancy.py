"""The occupancy grid: the world's obstacles in cells, their distance field checked against the
exact geometry, inflation by the chair's footprint, and sensed obstacles written and cleared."""
import math
from pathlib import Path

import numpy as np
import pytest

from wheelchair_sim.config import ConfigError
from wheelchair_sim.navigation.occupancy import OccupancyGrid, inflation_for
from wheelchair_sim.plant.chair import ChairSpec, DriveGeometry
from wheelchair_sim.plant.world import Box, Cylinder, Wall, World, load_world

WORLDS = Path(__file__).resolve().parent.parent / "configs" / "worlds"
CELL = 0.05
H = CELL * math.sqrt(2) / 2  # half a cell diagonal


def true_distance(world: World, x, y) -> np.ndarray:
    """Exact distance (m) from points to the nearest obstacle, from the obstacles' geometry."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    best = np.full(np.broadcast(x, y).shape, np.inf)
    for obstacle in world.obstacles:
        if isinstance(obstacle, Wall):
            obstacle = obstacle.as_box()
        if isinstance(obstacle, Cylinder):
            d = np.maximum(np.hypot(x - obstacle.x, y - obstacle.y) - obstacle.radius, 0.0)
        else:
            c, s = math.cos(obstacle.yaw), math.sin(obstacle.yaw)
            u = c * (x - obstacle.x) + s * (y - obstacle.y)
            v = -s * (x - obstacle.x) + c * (y - obstacle.y)
            d = np.hypot(np.maximum(np.abs(u) - obstacle.size[0] / 2, 0), np.maximum(np.abs(v) - obstacle.size[1] / 2, 0))
        best = np.minimum(best, d)
    return best


@pytest.fixture(scope="module")
def demo():
    world = load_world(WORLDS / "demo.yaml")
    return world, OccupancyGrid.from_world(world, resolution=CELL)


def test_the_demo_worlds_obstacles_occupy_their_cells_and_nothing_else(demo):
    world, grid = demo
    occupied = grid.occupied
    x, y = np.meshgrid(grid.xs, grid.ys, indexing="ij")
    truth = true_distance(world, x, y)
    assert np.all(occupied[truth == 0.0]), "a cell centre inside an obstacle is not occupied"
    assert not np.any(occupied[truth > H + 1e-9]), "a cell no obstacle reaches is occupied"
    # by name: inside the rotated crate, the post and a wall; the corridor between them free
    for inside in ((5.5, -0.6), (5.5 + 0.25 * math.cos(0.3), -0.6 + 0.25 * math.sin(0.3)), (3.0, -0.8),
                   (4.0, 1.2), (9.0, 0.0)):
        i, j = grid.to_cell(*inside)
        assert occupied[i, j], inside
    for outside in ((0.0, 0.0), (5.5, 0.3), (3.0, -0.6), (8.8, 0.0)):
        i, j = grid.to_cell(*outside)
        assert not occupied[i, j], outside


def test_clearance_is_never_more_than_the_true_distance_and_at_most_two_cell_diagonals_less(demo):
    world, grid = demo
    rng = np.random.default_rng(7)
    x = rng.uniform(-0.9, 8.9, 4000)
    y = rng.uniform(-1.1, 1.1, 4000)
    truth, clearance = true_distance(world, x, y), grid.clearance(x, y)
    assert np.all(clearance <= truth + 1e-9)
    assert np.all(clearance >= truth - 4 * H - 1e-9)
    # known points: the corridor's middle is 1.15 m from either wall; beside the post
    assert grid.clearance(1.0, 0.0) == pytest.approx(1.15, abs=4 * H)
    assert grid.clearance(3.0, -0.4) == pytest.approx(0.4 - 0.08, abs=4 * H)
    assert grid.clearance(5.5, -0.6) == 0.0  # in the crate


def test_the_quick_clearance_is_never_more_than_the_interpolated_one(demo):
    """The collision monitor's "nothing near" reads one cell: never more than the
    interpolated clearance (so never more than the true distance), and within two cell
    diagonals of it; off the grid, what it is told."""
    world, grid = demo
    rng = np.random.default_rng(11)
    x, y = rng.uniform(-0.9, 8.9, 3000), rng.uniform(-1.1, 1.1, 3000)
    quick = np.array([grid.clearance_at_least(a, b) for a, b in zip(x, y)])
    exact = grid.clearance(x, y)
    assert np.all(quick <= exact + 1e-12)
    assert np.all(quick >= exact - 4 * H - 1e-12)
    assert np.any(quick > 0.5)  # a bound that says something
    assert grid.clearance_at_least(-50.0, 0.0, math.inf) == math.inf


def test_world_and_cell_conversions_invert(demo):
    _, grid = demo
    i, j = grid.to_cell(2.37, -0.41)
    x, y = grid.to_world(i, j)
    assert abs(x - 2.37) <= CELL / 2 and abs(y + 0.41) <= CELL / 2
    assert tuple(grid.to_cell(x, y)) == (i, j)


def test_inflation_by_the_footprint_and_margin_sets_what_is_free():
    chair = DriveGeometry.of(ChairSpec())
    radius = chair.footprint_discs(3)[1]
    inflation = inflation_for(chair, 0.2)
    assert inflation == pytest.approx(radius + 0.2)
    world = World(obstacles=(Box(type="box", name="crate", x=3.0, y=0.0, size=(0.6, 0.6, 1.0)),))
    grid = OccupancyGrid.from_world(world, inflation=inflation)
    # straight ahead of the crate's face at x = 2.7
    assert grid.free(2.7 - inflation - 4 * H - 0.01, 0.0)
    assert not grid.free(2.7 - inflation + 0.01, 0.0)
    x, y = np.meshgrid(grid.xs, grid.ys, indexing="ij")
    assert np.array_equal(grid.inflated, grid.clearance_field < inflation)
    inflated_truth = true_distance(world, x, y) < inflation
    assert np.all(grid.inflated[inflated_truth]), "a cell the inflated crate covers is called free"
    with pytest.raises(ConfigError, match="margin"):
        inflation_for(chair, -0.1)


def test_sensed_returns_change_the_distance_field_and_can_be_cleared_but_not_the_map(demo):
    world, _ = demo
    grid = OccupancyGrid.from_world(world, resolution=CELL)
    before, version = grid.clearance(1.0, 0.0), grid.version
    assert grid.mark_occupied([[1.5, 0.01], [1.5, 0.11], [1.51, 0.11], [40.0, 0.0]]) == 2  # the last is off the map
    assert grid.version > version
    assert grid.clearance(1.0, 0.0) == pytest.approx(0.5, abs=4 * H)
    assert grid.clearance(1.0, 0.0) < before
    assert grid.mark_free([[1.5, 0.01]]) == 1
    assert grid.clearance(1.0, 0.0) == pytest.approx(0.5, abs=4 * H)  # (1.5, 0.11) still seen
    grid.clear_sensed()
    assert grid.clearance(1.0, 0.0) == pytest.approx(before)
    assert grid.mark_free([[5.5, -0.6]]) == 0  # the crate is the map's, not the sensor's
    assert grid.clearance(5.5, -0.6) == 0.0


def test_off_the_grid_is_unknown_and_not_free(demo):
    _, grid = demo
    far = (grid.origin[0] - 1.0, 0.0)
    assert not grid.contains(*far)
    assert grid.clearance(*far) == 0.0 and not grid.free(*far)
    assert not grid.path_is_free([(0.0, 0.0), far], clearance=0.1)


def test_paths_through_an_obstacle_are_not_free_and_paths_beside_it_are(demo):
    _, grid = demo
    assert grid.path_is_free([(0.0, 0.3), (4.0, 0.3), (8.0, 0.3)], clearance=0.3)
    assert not grid.path_is_free([(0.0, -0.6), (8.0, -0.6)], clearance=0.0)  # the crate
    assert grid.segment_clearance((0.0, 0.3), (8.0, 0.3)) <= true_distance(demo[0], 5.5, 0.3)


def test_a_wall_thinner_than_a_cell_is_still_a_wall():
    world = World(obstacles=(Wall(type="wall", name="thin", start=(2.0, -1.0), end=(2.0, 1.0), thickness=0.02),))
    grid = OccupancyGrid.from_world(world, resolution=0.25)
    assert not grid.path_is_free([(0.0, 0.0), (4.0, 0.0)], clearance=1e-6)


def test_an_empty_world_is_clear_everywhere_on_the_grid():
    grid = OccupancyGrid.from_world(World(), covering=[(5.0, 0.0)])
    assert grid.clearance(2.0, 0.0) == math.inf and grid.free(2.0, 0.0)


@pytest.mark.parametrize("kwargs, message", [
    (dict(resolution=0.0), "resolution must be a positive number"),
    (dict(resolution="fine"), "resolution must be a number"),
    (dict(covering=[(float("nan"), 0.0)]), "covering contains NaN"),
    (dict(padding=-1.0), "padding must be a positive number"),
])
def test_bad_grid_settings_are_one_line_config_errors(kwargs, message):
    with pytest.raises(ConfigError, match=message):
        OccupancyGrid.from_world(World(), **kwargs)


def test_the_signed_clearance_is_the_clearance_outside_and_falls_on_inside_an_obstacle():
    world = World.model_validate({"obstacles": [{"type": "box", "name": "crate", "x": 0.0, "y": 0.0,
                                                 "size": [1.0, 1.0, 1.0]}]})
    grid = OccupancyGrid.from_world(world, 0.05, padding=1.0)
    x = np.linspace(-1.4, 0.0, 57)  # from the floor to the crate's centre
    signed = grid.signed_clearance(x, np.zeros_like(x))
    plain = grid.clearance(x, np.zeros_like(x))
    assert np.all(np.maximum(signed, 0.0) <= plain + 1e-9)  # never more than the clearance
    away = plain > 0.1  # a few cells out, the two agree
    assert np.allclose(signed[away], plain[away], atol=1e-9)
    inside = x > -0.45
    assert np.all(signed[inside] < 0) and np.all(np.diff(signed) <= 1e-9)  # deeper in, lower
    assert signed[-1] < -0.4  # the centre: half a metre from the crate's faces
    assert grid.signed_clearance(9.0, 9.0, outside=7.0) == 7.0  # off the grid
    grid.mark_occupied([(0.9, 0.0)])  # a write: the field follows
    assert grid.signed_clearance(0.9, 0.0) < 0
