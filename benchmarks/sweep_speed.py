"""A sweep's speed-up on the process pool and on a local Dask cluster, against serial runs.

The sweep: 16 runs of ``joystick_drive`` over ``--duration`` s (30 s: about 1.2 s of work a
run on this machine, so that starting the workers does not dominate; ``--duration 10`` gives
about 0.45 s), two stick speeds x two turns x four seeds. Each round runs it three times in
this process tree, each from the same sweep file into its own folder: serially in this process
(the baseline), on a ``concurrent.futures`` pool of ``--workers`` spawned processes, and on a
Dask ``LocalCluster`` of as many worker processes (one thread each). Each time includes
starting its workers and closing them (importing ``distributed`` too), as a user's sweep pays
them. The order of the three turns round by round (machines here are noisy); the speed-ups
are the medians of the rounds, with their spread. The three give the same rows bar the run's
own columns (checked).

Then ``--memory-runs`` (200) one-second runs on the pool: each worker's resident memory after
its first run, its 10th, its 25th, its middle one, its last but 25 and its last (in run-id
order, which is the order the pool hands runs out), and the growth over its second half.

    python benchmarks/sweep_speed.py [--duration 30] [--workers 2] [--rounds 5] [--memory-runs 200]

The last line printed is a JSON object of the figures.
"""
from __future__ import annotations

import argparse
import json
import statistics
import tempfile
import time
from pathlib import Path

import yaml

from wheelchair_sim.runtime import sweep

WAYS = ("serial", "pool", "dask")


def write_sweep(folder: Path, duration: float, seeds: int, forwards: list, turns: list) -> Path:
    path = folder / "sweep.yaml"
    path.write_text(yaml.safe_dump({"base": "joystick_drive", "duration": duration, "seeds": seeds,
                                    "parameters": {"joystick.script.1.forward": forwards,
                                                   "joystick.script.1.turn": turns}}))
    return path


def timed(plan: sweep.Sweep, out: Path, **how) -> tuple[float, list[dict]]:
    out.mkdir()
    started = time.perf_counter()
    results, _ = sweep.execute(plan, out, **how)
    return time.perf_counter() - started, results.sorted_rows()


def memory_figures(rows: list[dict]) -> dict[str, dict]:
    """Each worker's resident memory (MiB) after some of its runs, in the order it ran them."""
    by_worker: dict = {}
    for row in sorted(rows, key=lambda r: r["run_id"]):  # run ids are submission order
        by_worker.setdefault(row["worker"], []).append(row["rss_mb"])
    figures = {}
    for pid, rss in by_worker.items():
        n = len(rss)
        figures[str(pid)] = {"runs": n, "first_rss_mb": rss[0], "tenth_rss_mb": rss[min(9, n - 1)],
                             "25th_rss_mb": rss[min(24, n - 1)], "middle_rss_mb": rss[n // 2],
                             "last_but_25_rss_mb": rss[max(0, n - 26)], "last_rss_mb": rss[-1],
                             "max_rss_mb": max(rss),
                             "second_half_growth_mb": round(rss[-1] - rss[n // 2], 1)}
    return figures


def main() -> None:
    options = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    options.add_argument("--duration", type=float, default=30.0)
    options.add_argument("--workers", type=int, default=2)
    options.add_argument("--rounds", type=int, default=5)
    options.add_argument("--memory-runs", type=int, default=200)
    args = options.parse_args()
    how = {"serial": {"workers": 1}, "pool": {"workers": args.workers},
           "dask": {"workers": args.workers, "dask": "local"}}
    seconds: dict[str, list[float]] = {way: [] for way in WAYS}
    same, work = True, []
    with tempfile.TemporaryDirectory() as folder:
        folder = Path(folder)
        plan = sweep.load_sweep(write_sweep(folder, args.duration, 4, [400, 600], [0, 100]))
        for round_ in range(args.rounds):
            rows = {}
            for way in WAYS[round_ % 3:] + WAYS[:round_ % 3]:
                elapsed, rows[way] = timed(plan, folder / f"{way}{round_}", **how[way])
                seconds[way].append(elapsed)
            same = same and len({json.dumps([sweep.comparable(r) for r in rows[way]], sort_keys=True)
                                 for way in WAYS}) == 1
            work.append(statistics.mean(row["wall_time_s"] for row in rows["serial"]))
            print(f"round {round_ + 1}: " + "   ".join(f"{way} {seconds[way][-1]:.2f} s" for way in WAYS) +
                  f"   speed-ups: pool {seconds['serial'][-1] / seconds['pool'][-1]:.2f}x, "
                  f"Dask {seconds['serial'][-1] / seconds['dask'][-1]:.2f}x")
        speedups = {way: [s / t for s, t in zip(seconds["serial"], seconds[way])] for way in ("pool", "dask")}
        print(f"{len(plan.runs)} runs of {args.duration:g} s, {statistics.median(work):.2f} s of work each "
              f"(serial), {args.rounds} rounds")
        for way, label in (("pool", f"pool of {args.workers}"), ("dask", f"Dask local of {args.workers}")):
            print(f"{label:<16} speed-up {statistics.median(speedups[way]):.2f}x "
                  f"(rounds {min(speedups[way]):.2f}-{max(speedups[way]):.2f})")
        print(f"same rows bar {', '.join(sweep.RUN_COLUMNS)}: {same}")

        memory = {}
        if args.memory_runs:
            many = sweep.load_sweep(write_sweep(folder, 1.0, max(1, args.memory_runs // 4), [400, 600], [0, 100]))
            _, rows = timed(many, folder / "memory", workers=args.workers)
            memory = memory_figures(rows)
            print(f"{len(rows)} runs of 1 s on {args.workers} workers, resident memory per worker (MiB):")
            for pid, f in memory.items():
                print(f"  worker {pid}: {f['runs']} runs; after the 1st {f['first_rss_mb']}, the 10th "
                      f"{f['tenth_rss_mb']}, the 25th {f['25th_rss_mb']}, the middle one {f['middle_rss_mb']}, "
                      f"the last but 25 {f['last_but_25_rss_mb']}, the last {f['last_rss_mb']} "
                      f"(second half {f['second_half_growth_mb']:+.1f})")
    print(json.dumps({"runs": len(plan.runs), "duration_s": args.duration, "rounds": args.rounds,
                      "work_per_run_s": round(statistics.median(work), 3),
                      **{f"{way}_s": [round(s, 2) for s in seconds[way]] for way in WAYS},
                      "pool_speedup": round(statistics.median(speedups["pool"]), 2),
                      "pool_speedup_range": [round(min(speedups["pool"]), 2), round(max(speedups["pool"]), 2)],
                      "dask_speedup": round(statistics.median(speedups["dask"]), 2),
                      "dask_speedup_range": [round(min(speedups["dask"]), 2), round(max(speedups["dask"]), 2)],
                      "same_rows": same, "workers": args.workers, "memory": memory}))


if __name__ == "__main__":
    main()
