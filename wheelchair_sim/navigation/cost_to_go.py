"""The way over free ground: shortest distances through the cells the chair's width passes.

A coarse copy of an :class:`~wheelchair_sim.navigation.occupancy.OccupancyGrid` (``cell`` m a
side, each coarse cell as clear as the clearest of the grid's cells in it, so a passage the
grid shows open stays open) whose cells are free where the clearance is at least ``needed``
m; the free cells and their eight neighbours are a graph whose edges cost their length times
an optional factor of the cells they join. Dijkstra's algorithm (``scipy.sparse.csgraph``, in
C) gives the distance from a set of seeds to every free cell, as far as ``limit`` m; a value
off the free cells is infinite. The intent estimator reads where the human's stick leads
from the distances to each destination, the SE(2) planner its heuristic with obstacles.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from .occupancy import OccupancyGrid


def max_pool(values: np.ndarray, k: int) -> np.ndarray:
    """The maximum over each ``k`` × ``k`` block of ``values`` (the last blocks may be partial)."""
    nx, ny = values.shape
    cx, cy = -(-nx // k), -(-ny // k)
    padded = np.full((cx * k, cy * k), -np.inf)
    padded[:nx, :ny] = values
    return padded.reshape(cx, k, cy, k).max(axis=(1, 3))


class FreeSpace:
    """The coarse free cells of ``grid`` for a chair that needs ``needed`` m of clearance at
    its centre line, ``cell`` m a side; ``factor`` (optional): a function of the coarse cells'
    clearance (m) giving each cell's cost factor (>= 1), an edge costing its length times the
    mean of its two cells'."""

    def __init__(self, grid: OccupancyGrid, needed: float, cell: float, factor=None):
        self.grid = grid
        self.k = k = max(1, int(round(cell / grid.resolution)))
        self.cell = grid.resolution * k
        self.clearance = max_pool(grid.clearance_field, k)  # m, per coarse cell
        self.free = self.clearance >= needed
        cx, cy = self.free.shape
        self.ids = np.full((cx, cy), -1, dtype=np.int64)
        self.count = int(self.free.sum())
        self.ids[self.free] = np.arange(self.count)
        factor = np.ones((cx, cy)) if factor is None else factor(self.clearance)
        rows, cols, weights = [], [], []
        for di, dj in ((1, 0), (0, 1), (1, 1), (1, -1)):
            j0, j1 = max(0, -dj), cy - max(0, dj)
            a = self.ids[0:cx - di, j0:j1]
            b = self.ids[di:cx, j0 + dj:j1 + dj]
            both = (a >= 0) & (b >= 0)
            rows.append(a[both])
            cols.append(b[both])
            mean = 0.5 * (factor[0:cx - di, j0:j1][both] + factor[di:cx, j0 + dj:j1 + dj][both])
            weights.append(self.cell * math.hypot(di, dj) * mean)
        rows, cols, weights = np.concatenate(rows), np.concatenate(cols), np.concatenate(weights)
        # both ways of each edge, once: the search need not make the graph symmetric each time
        self.graph = coo_matrix((np.concatenate([weights, weights]),
                                 (np.concatenate([rows, cols]), np.concatenate([cols, rows]))),
                                shape=(self.count, self.count)).tocsr()
        #: Coarse cell centres along x and along y, m.
        self.xs = grid.origin[0] + self.cell * (np.arange(cx) + 0.5)
        self.ys = grid.origin[1] + self.cell * (np.arange(cy) + 0.5)

    def to_cell(self, x, y) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The coarse cells of world positions (m) and whether each is on the grid."""
        x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        fi = np.floor((x - self.grid.origin[0]) / self.cell)
        fj = np.floor((y - self.grid.origin[1]) / self.cell)
        cx, cy = self.free.shape
        inside = np.isfinite(fi) & np.isfinite(fj) & (fi >= 0) & (fi < cx) & (fj >= 0) & (fj < cy)
        return np.where(inside, fi, 0).astype(int), np.where(inside, fj, 0).astype(int), inside

    def seeds(self, x: float, y: float, reach: float = 0.0) -> np.ndarray:
        """The free cells within ``reach`` m (at least the cell's own) of ``(x, y)``, as ids."""
        near = np.hypot(self.xs[:, None] - x, self.ys[None, :] - y) <= max(reach, self.cell * 0.75)
        return self.ids[near & self.free]

    def distances(self, seeds: np.ndarray, limit: float = np.inf) -> np.ndarray:
        """Distance (m) over free ground from the nearest of ``seeds`` (cell ids) to every coarse
        cell, the coarse shape; infinite off the free cells, beyond ``limit``, or unreached."""
        out = np.full(self.free.shape, np.inf)
        if seeds.size and self.count:
            out[self.free] = dijkstra(self.graph, directed=True, indices=seeds, min_only=True, limit=limit)
        return out

    def at(self, field: np.ndarray, x, y) -> np.ndarray:
        """``field`` (the coarse shape) at world positions ``(x, y)`` (m): its cell's value,
        infinite off the grid."""
        i, j, inside = self.to_cell(x, y)
        return np.where(inside, field[i, j], np.inf)
