"""Where the human is going: Bayesian inference over candidate destinations from the stick.

Goal prediction as Dragan & Srinivasa formalised it (2013, *A policy-blending formalism for
shared control*, IJRR 32(7), §4: the human is taken to approach their goal ``g`` near-optimally,
so ``P(ξ_{S→U} | g) ∝ exp(−C(ξ_{S→U}) − V_g(U)) / exp(−V_g(S))``), carried recursively and
driven by the stick rather than by the chair's own motion, which is the team's and not the
human's. At every update the human's demand ``(v, ω)`` is rolled out from the chair's pose for
``lookahead`` seconds (constant speed and turn rate, as far as free ground goes): ``ℓ`` m of
way to a point ``q``. Against each destination's cost-to-go ``V_g`` (the distance over free
ground, :mod:`~wheelchair_sim.navigation.cost_to_go`) that way wastes
``ℓ − (V_g(p) − V_g(q))`` m, zero when it runs along a shortest way to ``g``, ``2ℓ`` when it
runs straight away; the log-belief of ``g`` falls by ``β`` times the waste, at the rate the
roll-out is driven (``Δt / lookahead``), and leaks toward the prior with time constant
``switch_time`` (the human may change their mind)::

    b⁻(g) = (1 − λ) b(g) + λ p(g),                λ = 1 − exp(−Δt / switch_time)
    b(g) ∝ b⁻(g) · exp(−β · (Δt / lookahead) · waste_g)

The destinations (:class:`Destination`): the scenario's goal, or its route's end; the world's
marked targets (a dock's place, the far side of a doorway); the **openings** the map shows
(where the free ground at ``opening_radius`` m of way from the chair splits into separate
stretches: a corridor's continuation, each branch of a junction, a door, a gap: each
stretch's roomiest cell); and the **human's own line** ``line_length`` m ahead, when the
stick's path is free that far: it wastes nothing by construction, so it is charged
``line_waste`` per metre, and wins only where no other destination explains the stick. The
prior weighs a destination by its kind (``priors``: the scenario's goal forty times an opening,
which is only a way the map shows, not a place anyone named). A chair that stands, or a stick
at rest, gives no evidence. The estimate's most probable destination and its probability are the intent and the confidence that the deliberative
layer hands on (``docs/navigator.md``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pydantic
from scipy import ndimage

from ..config import StrictConfig
from ..plant.chair import DriveGeometry
from ..plant.world import Dock, Doorway
from .cost_to_go import FreeSpace
from .occupancy import OccupancyGrid
from .recognition import ctrv_path


_DOOR_NEAREST = 0.5  # m from a doorway the nearest a destination on either side of it lies
_DOOR_STEP = 0.05  # m: the steps from door_beyond toward it in which one is sought
KINDS = ("goal", "route", "dock", "doorway", "opening", "line")  # the kinds of destination


class IntentConfig(StrictConfig):
    """The intent estimator's settings (lengths in m, times in s)."""

    rationality: pydantic.PositiveFloat = pydantic.Field(
        2.0, description="β, 1/m: how sharply a metre of wasted way counts against a destination")
    lookahead: pydantic.PositiveFloat = pydantic.Field(
        1.0, description="s of the stick's demand rolled out to see where it leads")
    switch_time: pydantic.PositiveFloat = pydantic.Field(
        4.0, description="s: the belief leaks toward the prior (a change of mind)")
    still_speed: pydantic.PositiveFloat = pydantic.Field(
        0.1, description="m/s below which (and no turn) the stick gives no evidence")
    cell: pydantic.PositiveFloat = pydantic.Field(0.1, description="m, the cost-to-go's cells")
    opening_radius: pydantic.PositiveFloat = pydantic.Field(
        4.0, description="m of way from the chair at which the free ground's openings are read")
    opening_band: pydantic.PositiveFloat = pydantic.Field(
        0.3, description="m: the ring of free ground at opening_radius is this wide")
    opening_sector: pydantic.confloat(gt=0.0, le=math.pi) = pydantic.Field(
        1.75, description="rad either side of the chair's heading where openings are looked for")
    opening_depth: pydantic.PositiveFloat = pydantic.Field(
        2.0, description="m beyond opening_radius within which ways that join are one opening")
    opening_every: pydantic.PositiveFloat = pydantic.Field(
        0.5, description="m the chair moves before the openings are read afresh")
    opening_keep: pydantic.confloat(ge=0.0) = pydantic.Field(
        1.0, description="m an opening read afresh may lie from one read before and be that "
                         "one still (its place, and its cost-to-go, kept)")
    line_length: pydantic.PositiveFloat = pydantic.Field(
        4.0, description="m of the stick's own path taken as the human's line; the human leads "
                         "while it is free (the deliberative layer)")
    line_waste: pydantic.confloat(ge=0.0, le=1.0) = pydantic.Field(
        0.15, description="m of waste per m charged to the human's own line")
    priors: dict[str, pydantic.PositiveFloat] = pydantic.Field(
        {"goal": 4.0, "route": 4.0, "dock": 1.0, "doorway": 1.0, "opening": 0.1, "line": 1.0},
        description="prior weight of a destination by its kind: what the scenario names weighs "
                    "most, an opening the map merely shows least")
    @pydantic.field_validator("priors")
    @classmethod
    def _known_kinds(cls, priors: dict[str, float]) -> dict[str, float]:
        unknown = sorted(set(priors) - set(KINDS))
        if unknown:
            raise ValueError(f"unknown destination kind(s) {', '.join(unknown)}; known: {', '.join(KINDS)}")
        return priors

    door_beyond: pydantic.PositiveFloat = pydantic.Field(
        1.5, description="m beyond a marked doorway where its destination lies")


@dataclass(frozen=True)
class Destination:
    """A place the human may be going: ``kind`` (goal, route, dock, doorway, opening, line),
    a ``name``, its ``position`` ``(x, y)`` m in the world frame and, for a dock, the
    ``heading`` (rad) the chair stands at there."""

    kind: str
    name: str
    position: tuple[float, float]
    heading: float | None = None


@dataclass(frozen=True)
class Intent:
    """The estimate: the most probable ``destination`` (None: no candidate), its probability
    ``confidence``, and every candidate's belief."""

    destination: Destination | None
    confidence: float
    beliefs: tuple[tuple[Destination, float], ...] = ()


def stick_path(pose, v: float, omega: float, length: float, step: float) -> np.ndarray:
    """The way a constant demand ``(v, ω)`` (m/s, rad/s) drives the chair from ``pose`` for
    ``length`` m: (n, 3) poses every ``step`` m, backwards when ``v < 0``."""
    if v >= 0:
        return ctrv_path(pose, max(v, 1e-6), omega, length, step)
    x, y, theta = (float(value) for value in pose)
    path = ctrv_path((x, y, theta + math.pi), -v, omega, length, step)
    path[:, 2] -= math.pi
    return path


class IntentEstimator:
    """Infers the human's destination on ``grid`` for ``chair`` (see the module).

    ``fixed``: the destinations known in advance (the goal or route end, the world's targets;
    :func:`fixed_destinations`)."""

    def __init__(self, grid: OccupancyGrid, chair: DriveGeometry, config: IntentConfig | None = None,
                 fixed: tuple[Destination, ...] = ()) -> None:
        self.grid, self.chair = grid, chair
        self.config = config or IntentConfig()
        self.fixed = tuple(fixed)
        # a coarse cell is free ground where the grid's clearance, which may read up to two
        # cell diagonals low, leaves room for the chair's half-width: a passage the chair
        # fits through is open here (the planner decides whether it really fits)
        self._needed = chair.footprint_half_width - 2 * grid.resolution * math.sqrt(2)
        self._space: FreeSpace | None = None
        self._space_version = -1
        self._fields: dict[Destination, np.ndarray] = {}
        self._openings: list[Destination] = []
        self._ways_through: dict[Destination, np.ndarray] = {}  # an opening's annulus, coarse cells
        self._openings_at: np.ndarray | None = None
        self._ways: list = []  # (time s, Δt s, start (x, y), end (x, y), length m) the stick led
        self._updated: float | None = None
        self.intent = Intent(None, 0.0)

    # --- the destinations -------------------------------------------------------------------

    @property
    def space(self) -> FreeSpace:
        if self._space is None or self._space_version != self.grid.version:
            self._space_version = self.grid.version
            self._space = FreeSpace(self.grid, self._needed, self.config.cell)
            self._fields = {}
            self._openings_at = None
        return self._space

    def field(self, destination: Destination) -> np.ndarray:
        """The cost-to-go to ``destination``, m, on the free space's coarse cells."""
        space = self.space
        field = self._fields.get(destination)
        if field is None:
            x, y = destination.position
            field = space.distances(space.seeds(x, y, self.chair.footprint_half_width))
            self._fields[destination] = field
        return field

    def openings(self, pose: np.ndarray) -> list[Destination]:
        """Where the free ground ``opening_radius`` m of way from the chair splits into ways
        apart: the stretches of the annulus from there to ``opening_depth`` m farther that do
        not join (ways round a post join behind it, a junction's branches do not) and lead on
        half that depth at least (a pocket is no way on), each represented by its roomiest
        cell ``opening_radius`` m away; nearest the chair first."""
        c = self.config
        space = self.space
        if self._openings_at is not None and math.dist(self._openings_at, pose[:2]) < c.opening_every:
            return self._openings
        self._openings_at = np.array(pose[:2], dtype=float)
        seeds = space.seeds(pose[0], pose[1], self.chair.footprint_half_width)
        distance = space.distances(seeds, limit=c.opening_radius + c.opening_depth)
        ring = np.abs(distance - c.opening_radius) <= c.opening_band / 2
        # ways on, not back: the ring's cells within ``opening_sector`` of the chair's heading
        bearing = np.arctan2(space.ys[None, :] - pose[1], space.xs[:, None] - pose[0])
        off = np.abs(np.angle(np.exp(1j * (bearing - pose[2]))))
        ring &= off <= c.opening_sector
        annulus = (distance >= c.opening_radius - c.opening_band / 2) & np.isfinite(distance)
        labels, count = ndimage.label(annulus, structure=np.ones((3, 3), dtype=bool))
        openings, self._ways_through = [], {}
        for label in range(1, count + 1):
            cells = np.argwhere((labels == label) & ring)
            if not len(cells):
                continue
            if float(np.max(distance[labels == label])) < c.opening_radius + c.opening_depth / 2:
                continue  # a pocket (the end of a corridor walled across): no way on
            # the roomiest cell, the nearest ahead of two about as roomy (open floor: ahead)
            score = space.clearance[cells[:, 0], cells[:, 1]] - 0.5 * off[cells[:, 0], cells[:, 1]]
            best = cells[int(np.argmax(score))]
            position = (round(float(space.xs[best[0]]), 3), round(float(space.ys[best[1]]), 3))
            opening = Destination("opening", f"opening ({position[0]:.1f}, {position[1]:.1f})", position)
            # the same way on, read from a little farther along: the one it was (fewer plans
            # to a place that moves, and its cost-to-go is known)
            before = [d for d in self._openings if d not in self._ways_through
                      and math.dist(d.position, position) <= c.opening_keep]
            if before:
                opening = min(before, key=lambda d: math.dist(d.position, position))
            openings.append(opening)
            self._ways_through[opening] = labels == label
        openings.sort(key=lambda d: math.dist(d.position, pose[:2]))
        for gone in set(self._openings) - set(openings):
            self._fields.pop(gone, None)  # a field is 8 bytes a cell: only the openings seen now
        self._openings = openings
        return openings

    def leads_through(self, opening: Destination, points: np.ndarray) -> bool:
        """Whether any of ``points`` (n, 2), m, lies in the stretch of free ground that
        ``opening`` stands for (a way through it, whichever cell of it the way crosses)."""
        cells = self._ways_through.get(opening)
        if cells is None:
            return False
        i, j, inside = self.space.to_cell(points[:, 0], points[:, 1])
        return bool(np.any(cells[i[inside], j[inside]]))

    def _line(self, pose: np.ndarray, v: float, omega: float, free: bool | None) -> Destination | None:
        """The human's own line: the stick's path ``line_length`` m on, if free that far."""
        c = self.config
        path = stick_path(pose, math.copysign(max(abs(v), c.still_speed), v), omega, c.line_length, 0.1)
        if free is None:
            free = bool(np.all(self.grid.clearance(path[:, 0], path[:, 1], math.inf) >= self.chair.footprint_half_width))
        if not free:
            return None
        return Destination("line", "the human's line", (round(float(path[-1, 0]), 2), round(float(path[-1, 1]), 2)))

    # --- the estimate -----------------------------------------------------------------------

    def update(self, t: float, pose, demand: tuple[float, float], line_free: bool | None = None) -> Intent:
        """The estimate at time ``t`` (s) for the chair at ``pose`` ``[x, y, θ]`` (m, rad)
        whose human demands ``(v, ω)`` (m/s, rad/s, body frame). ``line_free``: whether the
        stick's own path is free along the human's line (the deliberative layer checks it
        with the footprint); None: judged here by the chair's half-width at its centre."""
        c = self.config
        pose = np.asarray(pose, dtype=float)
        v, omega = (float(value) for value in demand)
        dt = 0.0 if self._updated is None else max(t - self._updated, 0.0)
        self._updated = t
        if dt > 0.0 and (abs(v) >= c.still_speed or abs(omega) >= c.still_speed):
            way = self._way(pose, v, omega)
            if way is not None:
                self._ways.append((t, dt, *way))
        horizon = t - 4 * c.switch_time  # older evidence weighs under 2 %
        while self._ways and self._ways[0][0] < horizon:
            self._ways.pop(0)
        candidates = [*self.fixed, *self.openings(pose)]
        line = self._line(pose, v, omega, line_free)
        if line is not None:
            candidates.append(line)
        return self._estimate(t, candidates)

    def _way(self, pose: np.ndarray, v: float, omega: float):
        """Where the stick leads from ``pose``: the start and end ``(x, y)`` of its roll-out
        over ``lookahead`` s as far as free ground goes, and its length (m); None if none."""
        c = self.config
        space = self.space
        speed = max(abs(v), c.still_speed)
        path = stick_path(pose, math.copysign(speed, v), omega, speed * c.lookahead, 0.05)
        i, j, inside = space.to_cell(path[:, 0], path[:, 1])
        free = inside & space.free[i, j]
        if not free.any():
            return None
        first = int(np.argmax(free))
        run = free[first:]
        last = first + (int(np.argmin(run)) - 1 if not run.all() else len(run) - 1)
        if last <= first:
            return None
        way = path[first:last + 1, :2]
        length = float(np.sum(np.hypot(*np.diff(way, axis=0).T)))
        return (float(way[0, 0]), float(way[0, 1])), (float(way[-1, 0]), float(way[-1, 1])), length

    def _estimate(self, t: float, candidates: list[Destination]) -> Intent:
        """The beliefs over ``candidates`` from the ways the stick led (see the module): each
        way's waste toward each, weighed by its share of the time (``Δt / lookahead``) and
        forgotten with time constant ``switch_time``."""
        c = self.config
        if not candidates:
            self.intent = Intent(None, 0.0)
            return self.intent
        logs = np.log([c.priors.get(d.kind, 1.0) for d in candidates])
        if self._ways:
            times, dts, starts, ends, lengths = zip(*self._ways)
            weight = (np.array(dts) / c.lookahead) * np.exp(-(t - np.array(times)) / c.switch_time)
            starts, ends, lengths = np.array(starts), np.array(ends), np.array(lengths)
            for k, destination in enumerate(candidates):
                if destination.kind == "line":
                    waste = c.line_waste * lengths
                else:
                    field = self.field(destination)
                    gain = self.space.at(field, starts[:, 0], starts[:, 1]) - self.space.at(field, ends[:, 0], ends[:, 1])
                    with np.errstate(invalid="ignore"):
                        waste = np.where(np.isfinite(gain), np.clip(lengths - gain, 0.0, 2 * lengths), 2 * lengths)
                logs[k] -= c.rationality * float(np.sum(weight * waste))
        beliefs = np.exp(logs - logs.max())
        beliefs /= beliefs.sum()
        best = int(np.argmax(beliefs))  # the first of equals: the order of the candidates
        self.intent = Intent(candidates[best], float(beliefs[best]),
                             tuple(zip(candidates, beliefs.tolist())))
        return self.intent


def fixed_destinations(goal, route_end, targets, config: IntentConfig | None = None,
                       fits=None) -> tuple[Destination, ...]:
    """The destinations a scenario names: its ``goal`` (or else its route's end, ``(x, y)``
    m), its docks (their places) and its doorways (each side, ``door_beyond`` m from it, or
    nearer, down to ``_DOOR_NEAREST``, where the chair fits there: ``fits(x, y)``, true when
    not given; a side where it fits nowhere is none: a door off a corridor has no near side
    1.5 m back, in the corridor's far wall)."""
    c = config or IntentConfig()
    out = []
    if goal is not None:
        out.append(Destination("goal", "goal", (float(goal[0]), float(goal[1]))))
    elif route_end is not None:
        out.append(Destination("route", "route's end", (float(route_end[0]), float(route_end[1]))))
    for target in targets:
        if isinstance(target, Dock):
            out.append(Destination("dock", target.name, (target.x, target.y), target.theta))
        elif isinstance(target, Doorway):
            across = np.array([math.cos(target.theta), math.sin(target.theta)])
            for sense, side in ((1.0, "far"), (-1.0, "near")):
                for beyond in np.arange(c.door_beyond, _DOOR_NEAREST - 1e-9, -_DOOR_STEP):
                    point = np.array([target.x, target.y]) + sense * beyond * across
                    if fits is None or fits(float(point[0]), float(point[1])):
                        out.append(Destination("doorway", f"{target.name} ({side} side)",
                                               (round(float(point[0]), 3), round(float(point[1]), 3))))
                        break
    return tuple(out)
