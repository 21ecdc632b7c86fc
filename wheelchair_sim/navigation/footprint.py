"""The chair's footprint rectangle and its clearance on an occupancy grid.

The footprint is the rectangle ``[−rear, front] × [−half_width, half_width]`` in ``base_link``
(the drive axle's midpoint; x ahead, y left, m; REP 103). :func:`clearance` gives, for many
poses ``[x, y, θ]`` at once (world frame, m, m, rad), the least gap between that rectangle and
the grid's obstacles: positive when clear, ≤ 0 when an obstacle overlaps it (by as much as
the obstacle reaches in). How it is computed, fastest first, as Nav2 Smac's collision checker
does (the centre first, then the outline):

1. **the centre**: the grid's clearance ``c`` at ``base_link`` (capped by the distance to the
   map's edge: off the map is unknown): the disc of radius ``c`` is free, so
   ``c − circumscribed_radius`` bounds the gap from below;
2. **covering discs**: 8 discs along the centre line, each covering a strip of the rectangle:
   ``min(c_k − r_k)`` bounds the gap from below (within 7 mm at the sides; loose at the ends,
   by up to ``r_k − strip/2`` = 0.27 m);
3. **the outline**: the edges sampled every ``spacing`` m; between two samples ``a``, ``b`` a
   point's distance is at least ``(c_a + c_b − spacing)/2`` (distances are 1-Lipschitz), so the
   least of that over the edges bounds the gap from below, and is the gap when nothing lies
   *inside* the rectangle (the distance to a set, over a convex region that does not meet it,
   is least on the region's boundary);
4. **the inside**: vouched for where each strip's disc is free (``c_k ≥ r_k``), or else each of
   the strip's small discs (squares of about 8 cm); what is still unsure (an obstacle within
   a few cm of an end, or inside) is settled by
5. **the occupied cells** under the rectangle, one by one: every obstacle point lies within
   ``h`` (half a cell diagonal) of an occupied cell centre, so the least signed distance of
   those centres to the rectangle, less ``h``, bounds the signed gap from below (negative: the
   depth an obstacle reaches in).

The answer is the largest of these bounds that applies.

**How exact.** Never more than the true gap to the obstacles the grid holds: every step above
is a lower bound built on the grid's clearance, itself never more than the truth. Where the
rectangle is near an obstacle (steps 3–5 answer) it is less than the truth by at most the
grid's own error (up to ``4h``, two cell diagonals; between ``h`` and ``h + resolution`` for a
wall along the grid's axes) plus ``spacing/2`` (the outline samples): at 0.025 m cells, at most
8.3 cm, typically 3–6 cm. Steps 1 and 2 alone answer only for gaps beyond the caller's
``needed``, and are looser there, by design (:func:`clearance`). ``docs/planner.md`` has the
measured figures.
"""
from __future__ import annotations

import math
import weakref

import numpy as np

from ..plant.chair import DriveGeometry
from .occupancy import OccupancyGrid

DEFAULT_DISCS = 8  # covering discs along the centre line: 8 lose 7 mm at the sides
SMALL_SIDE = 0.08  # m, the side of the small squares that vouch for the inside near an end


class Footprint:
    """The chair's footprint rectangle about ``base_link``: ``front``, ``rear`` (m ahead of and
    behind the axle; their sum > 0) and ``half_width`` (m, > 0).

    ``circumscribed_radius`` (m): the farthest corner from ``base_link`` (a pose whose
    clearance at ``base_link`` exceeds it is clear at any heading); ``inscribed_radius`` (m): the
    largest disc the rectangle holds (its half-width), centred ``centre_offset`` m ahead of
    ``base_link``: any passage the chair passes, that disc passes too.
    """

    def __init__(self, front: float, rear: float, half_width: float, discs: int = DEFAULT_DISCS):
        if not all(math.isfinite(v) for v in (front, rear, half_width)):
            raise ValueError("the footprint's sides must be finite numbers of metres")
        if front + rear <= 0 or half_width <= 0:
            raise ValueError(f"the footprint must have an area: front {front}, rear {rear}, "
                             f"half_width {half_width} m")
        self.front, self.rear, self.half_width = float(front), float(rear), float(half_width)
        self.length = self.front + self.rear
        self.centre_offset = (self.front - self.rear) / 2
        self.half_length = self.length / 2
        self.circumscribed_radius = math.hypot(max(abs(self.front), abs(self.rear)), self.half_width)
        self.inscribed_radius = min(self.half_width, self.half_length)
        strip = self.length / discs
        #: Body-frame x (m) of the covering discs' centres and their common radius (m).
        self.disc_x = -self.rear + strip * (np.arange(discs) + 0.5)
        self.disc_radius = math.hypot(strip / 2, self.half_width)
        # Each strip split again into small squares of about SMALL_SIDE m: their discs
        # vouch for the inside where a strip's disc cannot (an obstacle near an end).
        along = max(1, int(math.ceil(strip / SMALL_SIDE)))
        across = max(1, int(math.ceil(2 * self.half_width / SMALL_SIDE)))
        sa, sc = strip / along, 2 * self.half_width / across
        u = (np.arange(along) + 0.5) * sa - strip / 2
        v = (np.arange(across) + 0.5) * sc - self.half_width
        uu, vv = np.meshgrid(u, v, indexing="ij")
        #: Body-frame centres (discs · along · across, 2) of the small discs, strip by strip.
        self.small_discs = np.column_stack([(self.disc_x[:, None] + uu.ravel()[None, :]).ravel(),
                                            np.tile(vv.ravel(), discs)])
        self.small_radius = math.hypot(sa / 2, sc / 2)
        self._edges: dict[float, tuple[np.ndarray, np.ndarray]] = {}

    @classmethod
    def of(cls, chair: DriveGeometry, discs: int = DEFAULT_DISCS) -> "Footprint":
        """The footprint of a chair's drive geometry."""
        return cls(chair.footprint_front, chair.footprint_rear, chair.footprint_half_width, discs)

    def corners(self, poses) -> np.ndarray:
        """The rectangle's corners (N, 4, 2) in the world frame, m, for poses (N, 3)."""
        poses = np.atleast_2d(np.asarray(poses, dtype=float))
        body = np.array([[self.front, self.half_width], [-self.rear, self.half_width],
                         [-self.rear, -self.half_width], [self.front, -self.half_width]])
        return _to_world(poses, body)

    def edges(self, spacing: float) -> tuple[np.ndarray, np.ndarray]:
        """Outline samples in the body frame: points (M, 2), m, every at most ``spacing`` m
        along the closed outline (the corners included), and the length (M,) of the piece of
        outline from each point to the next."""
        held = self._edges.get(spacing)
        if held is None:
            held = self._edges[spacing] = self._make_edges(spacing)
        return held

    def _make_edges(self, spacing: float) -> tuple[np.ndarray, np.ndarray]:
        corners = np.array([[self.front, self.half_width], [-self.rear, self.half_width],
                            [-self.rear, -self.half_width], [self.front, -self.half_width]])
        points, pieces = [], []
        for a, b in zip(corners, np.roll(corners, -1, axis=0)):
            count = max(1, int(math.ceil(math.dist(a, b) / spacing - 1e-9)))
            points.append(a + np.arange(count)[:, None] / count * (b - a))
            pieces.append(np.full(count, math.dist(a, b) / count))
        return np.vstack(points), np.concatenate(pieces)

    def signed_distance(self, points_body) -> np.ndarray:
        """Signed distance (m) from body-frame points (..., 2) to the rectangle: positive
        outside, negative inside (minus the distance to the nearest edge)."""
        p = np.asarray(points_body, dtype=float)
        qx = np.abs(p[..., 0] - self.centre_offset) - self.half_length
        qy = np.abs(p[..., 1]) - self.half_width
        return np.hypot(np.maximum(qx, 0.0), np.maximum(qy, 0.0)) + np.minimum(np.maximum(qx, qy), 0.0)

    def to_body(self, poses, points_world) -> np.ndarray:
        """World points (N, M, 2) in the body frames of poses (N, 3)."""
        poses = np.atleast_2d(np.asarray(poses, dtype=float))
        c, s = np.cos(poses[:, 2])[:, None], np.sin(poses[:, 2])[:, None]
        dx = points_world[..., 0] - poses[:, 0:1]
        dy = points_world[..., 1] - poses[:, 1:2]
        return np.stack([c * dx + s * dy, -s * dx + c * dy], axis=-1)


def _to_world(poses: np.ndarray, body: np.ndarray) -> np.ndarray:
    """Body-frame points (M, 2) at poses (N, 3): world points (N, M, 2)."""
    c, s = np.cos(poses[:, 2])[:, None], np.sin(poses[:, 2])[:, None]
    x = poses[:, 0:1] + c * body[None, :, 0] - s * body[None, :, 1]
    y = poses[:, 1:2] + s * body[None, :, 0] + c * body[None, :, 1]
    return np.stack([x, y], axis=-1)


def field_lookup(grid: OccupancyGrid, x: np.ndarray, y: np.ndarray, outside: float = 0.0) -> np.ndarray:
    """The grid's clearance (m) at world points, as :meth:`OccupancyGrid.clearance` reads it
    (bilinear between cell centres, ``outside`` off the grid) but quicker: the field is held
    with a ring two cells deep reading ``min(edge, outside)`` round it, so no point needs a
    bounds test. Within half a cell of the grid's edge, on either side, the value blends the
    edge's with that ring's: never more than the edge cell's."""
    field = _padded_field(grid, outside)
    if field is None:  # nothing occupied: the field is inf on the grid
        return np.where(grid.contains(x, y), np.inf, outside)
    nx, ny = field.shape
    u = np.clip((x - grid.origin[0]) / grid.resolution + 1.5, 0.0, nx - 1.0)
    v = np.clip((y - grid.origin[1]) / grid.resolution + 1.5, 0.0, ny - 1.0)
    i0, j0 = np.minimum(u.astype(np.intp), nx - 2), np.minimum(v.astype(np.intp), ny - 2)
    tu, tv = u - i0, v - j0
    flat = field.ravel()
    base = i0 * ny + j0
    a, b = flat[base], flat[base + ny]
    c, d = flat[base + 1], flat[base + ny + 1]
    return (a + (b - a) * tu) * (1 - tv) + (c + (d - c) * tu) * tv


_PADDED: "weakref.WeakKeyDictionary[OccupancyGrid, tuple]" = weakref.WeakKeyDictionary()


def _padded_field(grid: OccupancyGrid, outside: float) -> np.ndarray | None:
    field = grid.clearance_field
    held = _PADDED.get(grid)
    if held is not None and held[0] == grid.version and held[1] == outside:
        return held[2]
    if np.isinf(field.flat[0]):  # all inf when nothing is occupied, else all finite
        padded = None
    else:
        padded = np.pad(field, 2, mode="edge")
        for ring in (padded[:2], padded[-2:], padded[:, :2], padded[:, -2:]):
            np.minimum(ring, outside, out=ring)
    _PADDED[grid] = (grid.version, outside, padded)
    return padded


def clearance(grid: OccupancyGrid, poses, outside: float = 0.0, footprint: Footprint | None = None,
              chair: DriveGeometry | None = None, needed: float = math.inf, floor: float = -math.inf,
              spacing: float | None = None) -> np.ndarray:
    """The least gap (m) between the footprint rectangle at each pose and the grid's obstacles.

    ``poses`` (N, 3) ``[x, y, θ]`` (m, m, rad; ``base_link`` in the world frame). Positive:
    clear by that much; ≤ 0: an obstacle overlaps the rectangle (minus how far it reaches in),
    including one wholly inside it. Grid cells off the map read ``outside`` (0: unknown ground is
    an obstacle). ``footprint`` (or ``chair``, default the standard chair's) is the rectangle.

    Never more than the true gap to the grid's obstacles; less by at most the grid's own error
    plus ``spacing/2`` (default ``spacing``: the grid's resolution) where the gap is at most
    ``needed`` and at least ``floor`` (the module says how). The two bounds are for speed:
    a gap above ``needed`` may be reported as any lower bound that is itself ≥ ``needed``
    (the quick centre and disc checks), and one below ``floor`` as any value below ``floor``
    (the inside of the rectangle is not examined). The defaults ask for the full answer.
    """
    if footprint is None:
        footprint = Footprint.of(chair if chair is not None else _default_chair())
    poses = np.atleast_2d(np.asarray(poses, dtype=float))
    if poses.shape[-1] != 3:
        raise ValueError(f"poses must have shape (N, 3), got {poses.shape}")
    n = len(poses)
    result = np.full(n, -math.inf)
    bad = ~np.all(np.isfinite(poses), axis=1)
    todo = np.flatnonzero(~bad)
    if todo.size == 0:
        return result
    p = poses[todo]
    # 1. The centre: its free disc holds the whole rectangle when it reaches the farthest corner.
    centre = _free_radius(grid, p[:, 0], p[:, 1], outside)
    bound = centre - footprint.circumscribed_radius
    done = bound >= needed
    result[todo[done]] = bound[done]
    todo, p, centre, quick = todo[~done], p[~done], centre[~done], bound[~done]
    if todo.size == 0:
        return result
    # 2. The covering discs along the centre line.
    c, s = np.cos(p[:, 2])[:, None], np.sin(p[:, 2])[:, None]
    dx, dy = p[:, 0:1] + c * footprint.disc_x[None, :], p[:, 1:2] + s * footprint.disc_x[None, :]
    discs = _free_radius(grid, dx, dy, outside)
    bound = np.min(discs, axis=1) - footprint.disc_radius
    done = bound >= needed
    result[todo[done]] = bound[done]
    keep = ~done
    todo, p, centre, discs = todo[keep], p[keep], centre[keep], discs[keep]
    quick = np.maximum(quick[keep], bound[keep])  # both bound the gap from below, whatever is inside
    if todo.size == 0:
        return result
    # 3. The outline: the Lipschitz bound between consecutive samples.
    step = float(spacing) if spacing else grid.resolution
    body, pieces = footprint.edges(step)
    points = _to_world(p, body)
    ca = field_lookup(grid, points[..., 0], points[..., 1], outside)
    cb = np.roll(ca, -1, axis=1)
    outline = np.min(np.minimum(np.minimum(ca, cb), 0.5 * (ca + cb - pieces[None, :])), axis=1)
    result[todo] = np.maximum(outline, quick)
    # 4. The inside, where the answer matters (>= floor): free where every strip's disc, or
    #    else every one of its small discs, reaches over it (its centre's free disc holds it).
    strip_free = discs >= footprint.disc_radius
    ask = (outline >= floor) & ~np.all(strip_free, axis=1) & (centre < footprint.circumscribed_radius)
    if not ask.any():
        return result
    k = np.flatnonzero(ask)
    small = _to_world(p[k], footprint.small_discs)
    small_free = field_lookup(grid, small[..., 0], small[..., 1], outside) >= footprint.small_radius
    small_free = small_free.reshape(len(k), len(footprint.disc_x), -1).all(axis=2)
    unsure = ~np.all(strip_free[k] | small_free, axis=1)
    # 5. What is still unsure: the occupied cells under the rectangle, one by one.
    for m in k[unsure]:
        result[todo[m]] = max(min(outline[m], _cells_inside(grid, footprint, p[m], outside)), quick[m])
    return result


def _free_radius(grid: OccupancyGrid, x: np.ndarray, y: np.ndarray, outside: float) -> np.ndarray:
    """The radius (m) of the disc round each point that is free of the grid's obstacles and,
    when unknown ground counts as an obstacle (``outside`` small), stays on the map."""
    value = field_lookup(grid, x, y, outside)
    if outside < math.inf:
        edge = np.minimum(np.minimum(x - grid.origin[0], grid.origin[0] + grid.shape[0] * grid.resolution - x),
                          np.minimum(y - grid.origin[1], grid.origin[1] + grid.shape[1] * grid.resolution - y))
        value = np.minimum(value, np.maximum(edge, 0.0) + outside)
    return value


def _cells_inside(grid: OccupancyGrid, footprint: Footprint, pose: np.ndarray, outside: float) -> float:
    """A lower bound on the signed gap from the occupied cells under the rectangle at ``pose``:
    the least signed distance of an occupied centre within ``h`` of it, less ``h`` (inf: none).
    Every obstacle point lies within ``h`` of an occupied centre, and the signed distance is
    1-Lipschitz, so no obstacle point inside the rectangle reaches deeper than this says."""
    h = grid.resolution * math.sqrt(2) / 2
    x, y, theta = pose
    c, s = math.cos(theta), math.sin(theta)
    reach_x = footprint.half_length * abs(c) + footprint.half_width * abs(s) + h
    reach_y = footprint.half_length * abs(s) + footprint.half_width * abs(c) + h
    cx, cy = x + footprint.centre_offset * c, y + footprint.centre_offset * s
    (i0, i1), (j0, j1) = grid.to_cell([cx - reach_x, cx + reach_x], [cy - reach_y, cy + reach_y])
    nx, ny = grid.shape
    if (i0 < 0 or j0 < 0 or i1 >= nx or j1 >= ny) and outside <= 0:
        return min(outside, 0.0)  # the rectangle may reach off the map, into unknown ground
    i0, j0, i1, j1 = max(int(i0), 0), max(int(j0), 0), min(int(i1), nx - 1), min(int(j1), ny - 1)
    if i0 > i1 or j0 > j1:
        return math.inf
    ii, jj = np.nonzero(_occupied(grid)[i0:i1 + 1, j0:j1 + 1])
    if ii.size == 0:
        return math.inf
    dx = grid.origin[0] + grid.resolution * (ii + i0 + 0.5) - x
    dy = grid.origin[1] + grid.resolution * (jj + j0 + 0.5) - y
    distance = footprint.signed_distance(np.stack([c * dx + s * dy, -s * dx + c * dy], axis=-1))
    near = distance <= h
    if not near.any():
        return math.inf
    return float(np.min(distance[near]) - h)


_OCCUPIED: "weakref.WeakKeyDictionary[OccupancyGrid, tuple[int, np.ndarray]]" = weakref.WeakKeyDictionary()


def _occupied(grid: OccupancyGrid) -> np.ndarray:
    """The grid's occupied cells, kept per grid version (``OccupancyGrid.occupied`` copies)."""
    held = _OCCUPIED.get(grid)
    if held is None or held[0] != grid.version:
        held = (grid.version, grid.occupied)
        _OCCUPIED[grid] = held
    return held[1]


_CHAIR: DriveGeometry | None = None


def _default_chair() -> DriveGeometry:
    global _CHAIR
    if _CHAIR is None:
        from ..plant.chair import ChairSpec
        _CHAIR = DriveGeometry.of(ChairSpec())
    return _CHAIR
