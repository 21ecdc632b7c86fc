"""What the deliberative layer knows of the obstacles: an occupancy grid with a distance field.

One grid in the world frame (x forward from the start, y left, metres; REP 103) holds two
layers of occupied cells:

- **the map**: the world's static obstacles (:mod:`wheelchair_sim.plant.world`: boxes with a
  yaw, cylinders, walls as boxes), rasterised when the grid is built; those marked
  ``mapped: false`` (and the world's movers) are not in the map, only in the world;
- **sensed**: cells a range sensor marks occupied where its returns land
  (:meth:`OccupancyGrid.mark_occupied`) and frees again when the return is gone
  (:meth:`OccupancyGrid.mark_free`, :meth:`OccupancyGrid.clear_sensed`). Freeing touches only
  this layer: a sensor cannot erase a wall of the map. :meth:`OccupancyGrid.map_clearance` is
  the distance to the map layer alone (what the map explains of a range return).

Cell ``(i, j)`` covers ``origin + resolution · ([i, i+1) × [j, j+1))``: ``i`` counts along x,
``j`` along y. A cell is occupied when an obstacle comes within half a cell diagonal of its
centre, so every cell an obstacle overlaps is occupied, however thin the obstacle.

**Distance field.** ``scipy.ndimage.distance_transform_edt`` (the exact Euclidean distance
transform; Maurer, Qi and Raghavan 2003) gives every cell centre's distance ``D`` to the nearest
occupied cell centre. Every obstacle point lies within ``h = resolution·√2/2`` of an occupied
centre, and every occupied centre within ``h`` of an obstacle, so the true distance ``T`` to the
nearest obstacle satisfies ``D − h ≤ T ≤ D + h`` at a centre. The grid's **clearance** is
``max(D − 2h, 0)`` at the centres, interpolated bilinearly between them; as ``T`` changes by at
most ``h`` between a point and the centres round it, the clearance anywhere is **never more than
the truth**, and at most ``4h`` (two cell diagonals) less: a plan checked against it keeps at
least the clearance it reads. It is ``inf`` when nothing at all is occupied. The field
is recomputed lazily: a write marks it stale, the next query recomputes it once;
:attr:`OccupancyGrid.version` counts the changes, so a planner can tell when to replan.

**Inflation.** ``inflation`` (m) is how close to an obstacle the chair's reference point may
come: :func:`inflation_for` makes it from the chair's footprint (the discs that cover it,
:meth:`~wheelchair_sim.plant.chair.DriveGeometry.footprint_discs`) plus a safety margin. A
position is :meth:`~OccupancyGrid.free` when its clearance is at least the inflation.

**Outside the grid is unknown, and unknown is not free**: ``clearance`` is 0 there, ``free``
False, and a segment that leaves the grid is not free. :meth:`OccupancyGrid.from_world` pads
the grid round the obstacles, the start and any points the caller names (a goal), so a plan
has room to go round.
"""
from __future__ import annotations

import math

import numpy as np
from scipy import ndimage

from ..config import ConfigError
from ..plant.chair import DriveGeometry
from ..plant.world import Box, Cylinder, Wall, World

DEFAULT_RESOLUTION = 0.05  # m per cell
DEFAULT_PADDING = 3.0  # m of floor kept round everything the grid must cover (room for a detour)


def _positive(name: str, value) -> float:
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ConfigError(f"{name} must be a number, got {value!r}") from None
    if not (math.isfinite(number) and number > 0):
        raise ConfigError(f"{name} must be a positive number of metres, got {value!r}")
    return number


def _points(name: str, points) -> np.ndarray:
    try:
        array = np.asarray(points, dtype=float).reshape(-1, 2)
    except (TypeError, ValueError):
        raise ConfigError(f"{name} must be [x, y] points in metres, got {points!r}") from None
    if not np.all(np.isfinite(array)):
        raise ConfigError(f"{name} contains NaN or infinity")
    return array


def inflation_for(chair: DriveGeometry, margin: float, discs: int = 3) -> float:
    """How far the chair's reference point must keep from obstacles, m: the radius of the
    ``discs`` discs covering its footprint plus ``margin`` (m, >= 0)."""
    if not (math.isfinite(margin) and margin >= 0):
        raise ConfigError(f"margin must be >= 0 m, got {margin!r}")
    return chair.footprint_discs(discs)[1] + margin


class OccupancyGrid:
    """Occupied cells in the world frame, their distance field and the inflated free space.

    ``origin`` (m): the world position of cell (0, 0)'s corner; ``cells``: (count along x,
    count along y); ``resolution`` (m per cell); ``inflation`` (m, >= 0, see the module).
    """

    def __init__(self, origin, cells, resolution: float = DEFAULT_RESOLUTION, inflation: float = 0.0):
        self.resolution = _positive("resolution", resolution)
        self.origin = _points("origin", origin)[0]
        try:
            nx, ny = (int(n) for n in cells)
        except (TypeError, ValueError):
            raise ConfigError(f"cells must be two counts (along x, along y), got {cells!r}") from None
        if nx < 1 or ny < 1:
            raise ConfigError(f"cells must be at least 1 × 1, got {cells!r}")
        if not (math.isfinite(inflation) and inflation >= 0):
            raise ConfigError(f"inflation must be >= 0 m, got {inflation!r}")
        self.inflation = float(inflation)
        self.shape = (nx, ny)
        self._map = np.zeros(self.shape, dtype=bool)
        self._sensed = np.zeros(self.shape, dtype=bool)
        self._clearance: np.ndarray | None = None
        self._signed: np.ndarray | None = None  # the signed field, computed when first asked
        self._map_distance: np.ndarray | None = None  # the map layer's alone (it never changes)
        self._nothing_occupied = True
        #: Incremented by every change to the occupied cells.
        self.version = 0
        #: Cell centres along x and along y, m.
        self.xs = self.origin[0] + self.resolution * (np.arange(nx) + 0.5)
        self.ys = self.origin[1] + self.resolution * (np.arange(ny) + 0.5)

    @classmethod
    def from_world(cls, world: World, resolution: float = DEFAULT_RESOLUTION, inflation: float = 0.0,
                   covering=(), padding: float = DEFAULT_PADDING) -> "OccupancyGrid":
        """The grid of ``world``'s static obstacles, covering them, the start and the
        ``covering`` points ([x, y], m; e.g. the goal), with ``padding`` m of floor round all."""
        resolution = _positive("resolution", resolution)
        padding = _positive("padding", padding)
        corners = [(world.start.x, world.start.y), *_points("covering", covering)]
        for obstacle in world.obstacles:
            low, high = obstacle_bounds(obstacle)
            corners += [low, high]
        corners = np.asarray(corners, dtype=float)
        low = corners.min(axis=0) - padding
        high = corners.max(axis=0) + padding
        cells = np.ceil((high - low) / resolution).astype(int)
        grid = cls(low, cells, resolution, inflation)
        for obstacle in world.obstacles:
            if obstacle.mapped:
                grid._rasterise(obstacle)
        return grid

    # --- frames -------------------------------------------------------------------------

    def to_cell(self, x, y) -> tuple[np.ndarray, np.ndarray]:
        """The cell indices ``(i, j)`` holding world positions ``(x, y)`` (m); may lie outside
        the grid (see :meth:`contains`)."""
        i = np.floor((np.asarray(x, dtype=float) - self.origin[0]) / self.resolution).astype(int)
        j = np.floor((np.asarray(y, dtype=float) - self.origin[1]) / self.resolution).astype(int)
        return i, j

    def to_world(self, i, j) -> tuple[np.ndarray, np.ndarray]:
        """The world position (m) of the centres of cells ``(i, j)``."""
        return (self.origin[0] + self.resolution * (np.asarray(i) + 0.5),
                self.origin[1] + self.resolution * (np.asarray(j) + 0.5))

    def contains(self, x, y) -> np.ndarray:
        """Whether world positions ``(x, y)`` (m) lie on the grid."""
        i, j = self.to_cell(x, y)
        return (i >= 0) & (i < self.shape[0]) & (j >= 0) & (j < self.shape[1])

    # --- the occupied cells ---------------------------------------------------------------

    @property
    def occupied(self) -> np.ndarray:
        """Occupied cells, map or sensed, shape ``cells`` (a copy)."""
        return self._map | self._sensed

    def _rasterise(self, obstacle) -> None:
        if isinstance(obstacle, Wall):
            obstacle = obstacle.as_box()
        grow = self.resolution * math.sqrt(2) / 2
        low, high = obstacle_bounds(obstacle)
        i0, j0 = self.to_cell(low[0] - grow, low[1] - grow)
        i1, j1 = self.to_cell(high[0] + grow, high[1] + grow)
        i0, j0 = max(int(i0), 0), max(int(j0), 0)
        i1, j1 = min(int(i1), self.shape[0] - 1), min(int(j1), self.shape[1] - 1)
        if i0 > i1 or j0 > j1:
            return
        x, y = np.meshgrid(self.xs[i0:i1 + 1], self.ys[j0:j1 + 1], indexing="ij")
        if isinstance(obstacle, Cylinder):
            inside = np.hypot(x - obstacle.x, y - obstacle.y) <= obstacle.radius + grow
        else:  # a box: the centre's distance to it, in the box's own frame
            c, s = math.cos(obstacle.yaw), math.sin(obstacle.yaw)
            u = c * (x - obstacle.x) + s * (y - obstacle.y)
            v = -s * (x - obstacle.x) + c * (y - obstacle.y)
            du = np.maximum(np.abs(u) - obstacle.size[0] / 2, 0.0)
            dv = np.maximum(np.abs(v) - obstacle.size[1] / 2, 0.0)
            inside = np.hypot(du, dv) <= grow
        self._map[i0:i1 + 1, j0:j1 + 1] |= inside
        self._changed()
        self._map_distance = None

    def mark_occupied(self, points) -> int:
        """Mark the cells holding sensed obstacle points ``[x, y]`` (m; range returns in the
        world frame) occupied; points off the grid are ignored. Returns how many cells changed."""
        return self._write(points, True)

    def mark_free(self, points) -> int:
        """Free the sensed cells holding ``points`` (a return seen there earlier is gone); the
        map's obstacles stay. Returns how many cells changed."""
        return self._write(points, False)

    def clear_sensed(self) -> None:
        """Forget every sensed obstacle."""
        if self._sensed.any():
            self._sensed[:] = False
            self._changed()

    def _write(self, points, value: bool) -> int:
        xy = _points("points", points)
        inside = self.contains(xy[:, 0], xy[:, 1])
        i, j = self.to_cell(xy[inside, 0], xy[inside, 1])
        i, j = np.unique(np.column_stack([i, j]), axis=0).T.reshape(2, -1)
        changed = int(np.count_nonzero(self._sensed[i, j] != value))
        if changed:
            self._sensed[i, j] = value
            self._changed()
        return changed

    def _changed(self) -> None:
        self._clearance = self._signed = None
        self.version += 1

    # --- the distance field ---------------------------------------------------------------

    @property
    def clearance_field(self) -> np.ndarray:
        """Clearance of every cell centre, m, shape ``cells`` (see the module; read-only)."""
        if self._clearance is None:
            occupied = self.occupied
            if occupied.any():
                distance = ndimage.distance_transform_edt(~occupied, sampling=self.resolution)
                field = np.maximum(distance - self.resolution * math.sqrt(2), 0.0)
            else:
                field = np.full(self.shape, np.inf)
            field.flags.writeable = False
            self._clearance = field
            self._nothing_occupied = not occupied.any()
        return self._clearance

    def signed_clearance(self, x, y, outside: float = math.inf) -> np.ndarray:
        """:meth:`clearance` without its floor at 0 (m, bilinear between cell centres,
        ``outside`` off the grid): inside an obstacle it goes on falling, by the distance to
        the nearest free cell centre, so "deeper in" and "farther out" can be told apart where
        the clearance is 0 (a chair already touching backs out by getting less deep). Where it
        is positive it is the clearance."""
        if self._signed is None:
            occupied = self.occupied
            if occupied.any() and not occupied.all():
                out = ndimage.distance_transform_edt(~occupied, sampling=self.resolution)
                inside = ndimage.distance_transform_edt(occupied, sampling=self.resolution)
                field = np.where(occupied, -inside, out) - self.resolution * math.sqrt(2)
            else:
                field = np.full(self.shape, -np.inf if occupied.any() else np.inf)
            field.flags.writeable = False
            self._signed = field
            self._signed_uniform = not np.isfinite(field.flat[0])  # no obstacle, or no free cell
        x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        fi = (x - self.origin[0]) / self.resolution - 0.5
        fj = (y - self.origin[1]) / self.resolution - 0.5
        shape = np.broadcast(fi, fj).shape
        if self._signed_uniform:
            values = np.full(shape, float(self._signed.flat[0]))
        else:
            values = ndimage.map_coordinates(self._signed, [np.atleast_1d(fi).ravel(), np.atleast_1d(fj).ravel()],
                                             order=1, mode="nearest").reshape(shape)
        return np.where(self.contains(x, y), values, outside)

    def map_clearance(self, x, y, outside: float = math.inf) -> np.ndarray:
        """Distance (m) from world positions ``(x, y)`` to the map layer's obstacles alone (its
        cell centres' distance less half a cell diagonal, at the nearest cell; ``outside`` off
        the grid, ``inf`` with no map obstacle): what the map explains of a range return."""
        if self._map_distance is None:
            if self._map.any():
                self._map_distance = np.maximum(ndimage.distance_transform_edt(
                    ~self._map, sampling=self.resolution) - self.resolution * math.sqrt(2) / 2, 0.0)
            else:
                self._map_distance = np.full(self.shape, np.inf)
        i, j = self.to_cell(x, y)
        inside = self.contains(x, y)
        values = np.full(np.shape(i), outside, dtype=float)
        values[inside] = self._map_distance[i[inside], j[inside]]
        return values

    @property
    def inflated(self) -> np.ndarray:
        """Cells whose centre is closer than the inflation to an obstacle (not free)."""
        return self.clearance_field < self.inflation

    def clearance(self, x, y, outside: float = 0.0) -> np.ndarray | float:
        """Clearance at world positions ``(x, y)`` (m): bilinear between cell centres,
        ``outside`` off the grid (0: unknown ground is not free)."""
        x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        field = self.clearance_field
        fi = (x - self.origin[0]) / self.resolution - 0.5
        fj = (y - self.origin[1]) / self.resolution - 0.5
        if self._nothing_occupied:
            values = np.full(np.broadcast(fi, fj).shape, np.inf)
        else:
            values = ndimage.map_coordinates(field, [np.atleast_1d(fi).ravel(), np.atleast_1d(fj).ravel()],
                                             order=1, mode="nearest").reshape(np.broadcast(fi, fj).shape)
        values = np.where(self.contains(x, y), values, outside)
        return float(values) if values.ndim == 0 else values

    def clearance_at_least(self, x: float, y: float, outside: float = 0.0) -> float:
        """A lower bound of :meth:`clearance` at the world position ``(x, y)`` (m), read off
        the cell holding it without interpolating: the field changes by no more than the way
        between cell centres, and each centre the interpolation blends lies within a cell's
        diagonal of this one; ``outside`` off the grid. A quick "nothing near" before an
        exact look."""
        field = self.clearance_field
        i = math.floor((x - self.origin[0]) / self.resolution)
        j = math.floor((y - self.origin[1]) / self.resolution)
        if not (0 <= i < self.shape[0] and 0 <= j < self.shape[1]):
            return outside
        return float(field[i, j]) - self.resolution * math.sqrt(2)

    def free(self, x, y) -> np.ndarray | bool:
        """Whether the chair's reference point may stand at ``(x, y)`` (m): on the grid, with
        clearance at least the inflation and above 0."""
        clearance = np.asarray(self.clearance(x, y))
        result = (clearance >= self.inflation) & (clearance > 0)
        return bool(result) if result.ndim == 0 else result

    def segment_clearance(self, a, b) -> float:
        """The least clearance (m) along the straight segment from ``a`` to ``b`` ([x, y], m),
        sampled every half cell (0 if it leaves the grid)."""
        a, b = _points("a", a)[0], _points("b", b)[0]
        count = max(2, int(math.ceil(2 * math.dist(a, b) / self.resolution)) + 1)
        t = np.linspace(0.0, 1.0, count)[:, None]
        samples = a + t * (b - a)
        return float(np.min(self.clearance(samples[:, 0], samples[:, 1])))

    def path_is_free(self, points, clearance: float | None = None) -> bool:
        """Whether the polyline through ``points`` ([x, y], m) keeps at least ``clearance`` m
        (None: the inflation) from every obstacle, and more than 0, checked every half cell along
        each piece."""
        xy = _points("points", points)
        needed = self.inflation if clearance is None else float(clearance)
        if len(xy) == 1:
            least = self.clearance(xy[0, 0], xy[0, 1])
        else:
            least = min(self.segment_clearance(a, b) for a, b in zip(xy[:-1], xy[1:]))
        return bool(least >= needed and least > 0)


def obstacle_bounds(obstacle) -> tuple[tuple[float, float], tuple[float, float]]:
    """The world-axis-aligned bounds (low, high corners, m) of an obstacle's footprint."""
    if isinstance(obstacle, Wall):
        obstacle = obstacle.as_box()
    if isinstance(obstacle, Cylinder):
        r = obstacle.radius
        return (obstacle.x - r, obstacle.y - r), (obstacle.x + r, obstacle.y + r)
    assert isinstance(obstacle, Box)
    c, s = abs(math.cos(obstacle.yaw)), abs(math.sin(obstacle.yaw))
    hx = (c * obstacle.size[0] + s * obstacle.size[1]) / 2
    hy = (s * obstacle.size[0] + c * obstacle.size[1]) / 2
    return (obstacle.x - hx, obstacle.y - hy), (obstacle.x + hx, obstacle.y + hy)
