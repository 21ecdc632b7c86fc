"""Start-up: seconds from a new Python process to a run's first physics step, and a node
process's start, against the bare interpreter's start on the same machine.

Each round starts a fresh interpreter that runs ``wheelchair-sim run SCENARIO`` and stops it at
the first ``Plant.step`` (the run's time zero, after the nodes are built and the chair has
settled); the time is read on the monotonic clock the parent shares with it. The node process
is ``python -m wheelchair_sim.runtime.node_process --help``: what every node that ``launch``
starts pays for its imports before it parses its arguments, and the same with the paper
scenario read (what each node process of ``launch paper_obstacle`` pays before it builds its
node: the scenario's node types, not the estimator's filter). The baseline is ``python -c pass``.
Medians of the rounds, and their spread, since the machines here are noisy; the disk cache and
the bytecode cache are warmed by one unmeasured round of each (bytecode is cached as an
installed package has it, even where ``PYTHONDONTWRITEBYTECODE`` is set, in a folder of the
benchmark's own so that the source tree stays clean).

    python benchmarks/start_speed.py [--rounds K] [--scenario NAME ...]

The last line printed is a JSON object of the figures.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

#: the run, stopped at its first physics step; prints the step's clock reading and whether the
#: heavy modules a run should not need were imported by then
CHILD = """
import os, sys, time
from wheelchair_sim.plant.simulation import Plant

def first_step(self, count=1):
    heavy = [name for name in ("scipy.stats", "filterpy", "matplotlib") if name in sys.modules]
    print("FIRST_STEP", time.perf_counter(), len(sys.modules), ",".join(heavy) or "-", flush=True)
    os._exit(0)

Plant.step = first_step
from wheelchair_sim.cli import main
sys.exit(main(sys.argv[1:]))
"""


def _environment(cache: str) -> dict[str, str]:
    """This process's environment, with bytecode cached under ``cache``."""
    environment = {name: value for name, value in os.environ.items()
                   if name != "PYTHONDONTWRITEBYTECODE"}
    return {**environment, "PYTHONPYCACHEPREFIX": cache}


def _started(argv: list[str], environment: dict[str, str]) -> float:
    """Seconds from starting ``argv`` to its end."""
    start = time.perf_counter()
    subprocess.run(argv, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                   env=environment)
    return time.perf_counter() - start


def _first_step(scenario: str, out: str, environment: dict[str, str]) -> tuple[float, int, str]:
    """Seconds from starting a run of ``scenario`` to its first physics step, the modules
    imported by then, and which of the heavy ones."""
    start = time.perf_counter()
    done = subprocess.run([sys.executable, "-c", CHILD, "run", scenario, "--out", out, "--quiet"],
                          check=True, capture_output=True, text=True, env=environment)
    line = next(line for line in done.stdout.splitlines() if line.startswith("FIRST_STEP"))
    _, at, modules, heavy = line.split()
    return float(at) - start, int(modules), heavy


def _spread(times: list[float]) -> dict[str, float]:
    return {"median": round(statistics.median(times), 3), "min": round(min(times), 3),
            "max": round(max(times), 3)}


def main() -> None:
    options = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    options.add_argument("--rounds", type=int, default=5)
    options.add_argument("--scenario", action="append",
                         help="shipped scenario name; repeatable (default: paper_obstacle, "
                              "joystick_drive)")
    args = options.parse_args()
    scenarios = args.scenario or ["paper_obstacle", "joystick_drive"]
    bare = [sys.executable, "-c", "pass"]
    node = [sys.executable, "-m", "wheelchair_sim.runtime.node_process", "--help"]
    node_reading = [sys.executable, "-c", "import wheelchair_sim.runtime.node_process\n"
                    "from wheelchair_sim.runtime.scenario import load_scenario\n"
                    "load_scenario('paper_obstacle')"]

    figures: dict[str, object] = {"rounds": args.rounds}
    with tempfile.TemporaryDirectory() as out, tempfile.TemporaryDirectory() as cache:
        environment = _environment(cache)
        _started(bare, environment), _started(node, environment)  # warm the disk cache
        for scenario in scenarios:
            _first_step(scenario, out, environment)
        python = [_started(bare, environment) for _ in range(args.rounds)]
        figures["python_start_s"] = _spread(python)
        print(f"bare interpreter start: {figures['python_start_s']['median']:.3f} s")
        process = [_started(node, environment) for _ in range(args.rounds)]
        figures["node_process_start_s"] = _spread(process)
        print(f"node process --help:    {figures['node_process_start_s']['median']:.3f} s "
              f"({min(process):.3f}–{max(process):.3f})")
        reading = [_started(node_reading, environment) for _ in range(args.rounds)]
        figures["node_process_paper_scenario_s"] = _spread(reading)
        print(f"node process, paper scenario read: "
              f"{figures['node_process_paper_scenario_s']['median']:.3f} s "
              f"({min(reading):.3f}–{max(reading):.3f})")
        for scenario in scenarios:
            rounds = [_first_step(scenario, out, environment) for _ in range(args.rounds)]
            times = [seconds for seconds, _, _ in rounds]
            figures[f"{scenario}_first_step_s"] = _spread(times)
            figures[f"{scenario}_modules"] = rounds[-1][1]
            figures[f"{scenario}_heavy_modules"] = rounds[-1][2]
            print(f"{scenario}: first physics step after {statistics.median(times):.3f} s "
                  f"({min(times):.3f}–{max(times):.3f}); {rounds[-1][1]} modules imported, "
                  f"heavy: {rounds[-1][2]}")
    print(json.dumps(figures))


if __name__ == "__main__":
    main()
