"""What the deliberative layer costs a BARN run in lockstep: the same world, the same human,
with the layer on (shared mode, the shipped defaults, or ``--navigator``) and off (manual mode:
no plan, no guard, no collision monitor), timed in this process, alternating, in processor
time (what other processes on a shared machine move least) and wall time; their ratio.

    .venv/bin/python benchmarks/navigation_cost.py [--worlds 1,2,3] [--seconds 30] [--rounds 3] [--navigator]

Each run is ``--seconds`` of simulated time of the world's scenario (``benchmarks/barn.py``'s,
scale 2), long enough to reach the obstacle field and plan through it. The last line is a
JSON object of the figures.
"""
from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from barn import scenario_document  # noqa: E402
import yaml  # noqa: E402

from wheelchair_sim.runtime.lockstep import run_scenario  # noqa: E402
from wheelchair_sim.runtime.scenario import load_scenario  # noqa: E402


def timed(path: Path, settings: tuple[str, ...], seconds: float) -> tuple[float, float]:
    """(processor s, wall s) of one lockstep run."""
    loaded = load_scenario(path, settings, duration=seconds)
    cpu, wall = time.process_time(), time.perf_counter()
    run_scenario(loaded)
    return time.process_time() - cpu, time.perf_counter() - wall


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--worlds", default="1,2,3", help="BARN world numbers, comma-separated")
    parser.add_argument("--seconds", type=float, default=30.0, help="simulated seconds a run")
    parser.add_argument("--rounds", type=int, default=3, help="alternating rounds of both")
    parser.add_argument("--navigator", action="store_true", help="the layer on is the navigator")
    args = parser.parse_args(argv)
    if not (args.seconds > 0 and args.rounds > 0):
        parser.error("--seconds and --rounds must be positive")
    try:
        worlds = [int(w) for w in args.worlds.split(",")]
    except ValueError:
        parser.error(f"--worlds: {args.worlds!r} is not a comma-separated list of world numbers")
    on = ("navigation.deliberative.navigator=true",) if args.navigator else ()
    off = ("navigation.mode=manual",)
    cpu_ratio, wall_ratio = [], []
    with tempfile.TemporaryDirectory() as folder:
        for world in worlds:
            path = Path(folder) / f"barn_{world}.yaml"
            path.write_text(yaml.safe_dump(scenario_document(world, 2.0, seed=1)))
            layer, bare = [], []
            for _ in range(args.rounds):
                layer.append(timed(path, on, args.seconds))
                bare.append(timed(path, off, args.seconds))
            cpu = statistics.median(a[0] for a in layer) / statistics.median(b[0] for b in bare)
            wall = statistics.median(a[1] for a in layer) / statistics.median(b[1] for b in bare)
            cpu_ratio.append(cpu)
            wall_ratio.append(wall)
            print(f"world {world}: layer on / off {cpu:.2f}x processor time, {wall:.2f}x wall time "
                  f"(medians of {args.rounds}; on {statistics.median(a[0] for a in layer):.2f} s, "
                  f"off {statistics.median(b[0] for b in bare):.2f} s processor)", flush=True)
    figures = {"worlds": worlds, "seconds": args.seconds, "rounds": args.rounds,
               "navigator": args.navigator,
               "ratio_processor_median": round(statistics.median(cpu_ratio), 3),
               "ratio_wall_median": round(statistics.median(wall_ratio), 3),
               "ratio_processor_worst": round(max(cpu_ratio), 3)}
    print(json.dumps(figures))
    return 0


if __name__ == "__main__":
    sys.exit(main())
