"""BARN's worlds (``benchmarks/barn/``) in the chair's frame, at a scale.

A world's posts become the project's cylinders; BARN's ``(x, y)`` becomes
``(s·(y − 3), −s·(x + 2.25))`` at scale ``s``, so the chair starts at (0, 0) facing +x and the
goal, BARN's (−2.25, 13), is ``(10·s, 0)`` (``benchmarks/barn/README.md``).

    from barn_world import barn_indices, barn_world, barn_goal, optimal_path_length
"""
from __future__ import annotations

import functools
import json
import math
from pathlib import Path

DATA = Path(__file__).resolve().parent / "barn" / "barn_worlds.json"
POST_HEIGHT = 1.0  # m
BARN_START = (-2.25, 3.0)  # BARN's frame, m
BARN_GOAL = (-2.25, 13.0)


@functools.lru_cache(maxsize=1)
def _data() -> dict:
    return json.loads(DATA.read_text())


def barn_indices() -> list[int]:
    """The world numbers held, in order."""
    return sorted(int(key) for key in _data()["worlds"])


def _to_chair(x: float, y: float, scale: float) -> tuple[float, float]:
    return scale * (y - BARN_START[1]), -scale * (x - BARN_START[0]) + 0.0  # no -0.0


def barn_goal(scale: float) -> tuple[float, float]:
    """The goal in the chair's frame, m."""
    return _to_chair(*BARN_GOAL, scale)


def barn_world(index: int, scale: float = 2.0) -> dict:
    """World ``index`` as a world document (``wheelchair_sim.plant.world.World``'s fields)."""
    data = _data()
    world = data["worlds"].get(str(index))
    if world is None:
        raise KeyError(f"no BARN world {index} in {DATA} (it holds {len(data['worlds'])})")
    cell, radius = data["cell_m"], data["post_radius_m"]
    posts = []
    for col, row in world["occupied"]:
        x, y = _to_chair(-(radius + cell * col), radius + cell * row, scale)
        posts.append({"type": "cylinder", "name": f"post_{col}_{row}", "x": round(x, 6),
                      "y": round(y, 6), "radius": radius * scale, "height": POST_HEIGHT})
    return {"floor": {"friction": 0.9}, "start": {"x": 0.0, "y": 0.0, "theta": 0.0},
            "obstacles": posts}


def optimal_path_length(index: int, scale: float = 2.0) -> float:
    """BARN's reference path (start, the generator's path, goal) in the chair's frame, m."""
    world = _data()["worlds"][str(index)]
    points = [_to_chair(*BARN_START, scale)]
    points += [_to_chair(0.15 * px - 4.575, 0.15 * py + 5.075, scale) for px, py in world["path"]]
    points.append(barn_goal(scale))
    return sum(math.dist(a, b) for a, b in zip(points[:-1], points[1:]))
