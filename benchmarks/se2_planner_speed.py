"""How long does one SE(2) (Hybrid A*) plan through a BARN field take, against the way-point planner?

For each of the first ``--worlds`` BARN worlds (``benchmarks/barn/``, scale 2: the chair starts
at (0, 0) facing +x, the goal is (20, 0)) builds the occupancy grid (``--resolution`` m, its
distance field computed before the clock starts, as the deliberative layer holds it), then
times one ``HybridAStarPlanner.plan`` from the start to the goal (any heading at the goal) and,
as the same-process baseline, one ``WaypointPlanner.plan`` (2D A* on the grid inflated by the
footprint's discs) on a grid of the same worlds. Prints each world's figures, the median and
worst plan time, the success count, the expansions and the ratio to the baseline; the last
line is a JSON object.

    .venv/bin/python benchmarks/se2_planner_speed.py [--worlds N | --all] [--resolution M]
"""
from __future__ import annotations

import argparse
import json
import statistics
import time

from barn_world import barn_goal, barn_indices, barn_world
from wheelchair_sim.navigation.hybrid_astar import HybridAStarPlanner
from wheelchair_sim.navigation.occupancy import OccupancyGrid, inflation_for
from wheelchair_sim.navigation.planner import WaypointPlanner
from wheelchair_sim.plant.chair import ChairSpec, DriveGeometry
from wheelchair_sim.plant.world import World

SCALE = 2.0
PADDING = 1.0  # m of floor round the field


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--worlds", type=int, default=20, help="the first N BARN worlds")
    parser.add_argument("--all", action="store_true", help="all the worlds held (250)")
    parser.add_argument("--resolution", type=float, default=0.025, help="m per grid cell")
    parser.add_argument("--baseline-margin", type=float, default=0.05,
                        help="m the way-point planner keeps between its discs and the posts")
    parser.add_argument("--config", type=json.loads, default={},
                        help="HybridAStarConfig fields as a JSON object, e.g. '{\"heuristic_weight\": 1.5}'")
    parser.add_argument("--no-baseline", action="store_true", help="skip the way-point planner")
    args = parser.parse_args()

    chair = DriveGeometry.of(ChairSpec())
    goal = barn_goal(SCALE)
    indices = barn_indices() if args.all else barn_indices()[:args.worlds]
    rows = []
    # One plan first, untimed: the first call imports and builds what every later one reuses.
    warm = OccupancyGrid.from_world(World.model_validate(barn_world(indices[0], SCALE)), args.resolution,
                                    covering=[goal], padding=PADDING)
    HybridAStarPlanner(warm, chair, args.config).plan([0.0, 0.0, 0.0], goal)
    for index in indices:
        world = World.model_validate(barn_world(index, SCALE))
        grid = OccupancyGrid.from_world(world, args.resolution, covering=[goal], padding=PADDING)
        grid.clearance_field  # noqa: B018 - the field is the grid's, kept up to date by the layer
        planner = HybridAStarPlanner(grid, chair, args.config)
        started = time.perf_counter()
        result = planner.plan([0.0, 0.0, 0.0], goal)
        seconds = time.perf_counter() - started

        if args.no_baseline:
            rows.append({"world": index, "found": result.found, "seconds": seconds,
                         "expansions": result.expansions, "clearance": result.clearance,
                         "baseline_found": False, "baseline_seconds": float("nan")})
            print(f"world {index:3d}: {result.outcome.value:15s} {seconds * 1e3:7.1f} ms "
                  f"{result.expansions:5d} expansions, gap {result.clearance:.3f} m", flush=True)
            continue
        inflated = OccupancyGrid.from_world(world, args.resolution, inflation_for(chair, args.baseline_margin),
                                            covering=[goal], padding=PADDING)
        inflated.clearance_field  # noqa: B018
        baseline = WaypointPlanner(inflated, chair, margin=args.baseline_margin)
        started = time.perf_counter()
        waypoints = baseline.plan((0.0, 0.0), goal)
        baseline_seconds = time.perf_counter() - started
        rows.append({"world": index, "found": result.found, "seconds": seconds,
                     "expansions": result.expansions, "clearance": result.clearance,
                     "baseline_found": waypoints.found, "baseline_seconds": baseline_seconds})
        print(f"world {index:3d}: {result.outcome.value:15s} {seconds * 1e3:7.1f} ms "
              f"{result.expansions:5d} expansions, gap {result.clearance:.3f} m | way-point planner "
              f"{waypoints.outcome.value:14s} {baseline_seconds * 1e3:7.1f} ms", flush=True)

    times = [row["seconds"] for row in rows]
    baseline_times = [row["baseline_seconds"] for row in rows]
    figures = {
        "worlds": len(rows), "resolution_m": args.resolution,
        "found": sum(row["found"] for row in rows),
        "median_ms": 1e3 * statistics.median(times), "worst_ms": 1e3 * max(times),
        "median_expansions": statistics.median(row["expansions"] for row in rows),
        "worst_expansions": max(row["expansions"] for row in rows),
        "baseline_found": sum(row["baseline_found"] for row in rows),
        "baseline_median_ms": 1e3 * statistics.median(baseline_times),
        "ratio_median": statistics.median(times) / statistics.median(baseline_times),
        "config": args.config,
    }
    print(f"SE(2) Hybrid A*: {figures['found']}/{len(rows)} found, median {figures['median_ms']:.1f} ms, "
          f"worst {figures['worst_ms']:.1f} ms, median {figures['median_expansions']:.0f} expansions; "
          f"way-point planner {figures['baseline_found']}/{len(rows)} found, median "
          f"{figures['baseline_median_ms']:.1f} ms (ratio {figures['ratio_median']:.2f})")
    print(json.dumps(figures))


if __name__ == "__main__":
    main()
