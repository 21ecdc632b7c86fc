"""The BARN benchmark for the chair: how often shared control gets a human who never steers
through BARN's cluttered worlds (``benchmarks/barn/README.md``).

Each world, scaled (``--scale``, 2 by default: the chair is about twice a Jackal's length, so
its passages are at least 1.5 m; 1.5 gives 1.125 m passages), is a full lockstep scenario: the
posts in the chair's map, the chair at (0, 0) facing +x; plant (with the localisation fixes of
``doorway.yaml``), estimator, navigation in shared mode with the shipped defaults and its goal
at BARN's goal (10·scale, 0), and a scripted human who pushes straight ahead at 0.8 m/s (479 of
1000) from t = 1 s and never steers. A run succeeds with no collision and the chair within
1 m·scale of the goal (BARN's 1 m, scaled) within the time limit. The runs go on the sweep's
process pool (``wheelchair_sim.runtime.sweep``), one scenario file per world.

    .venv/bin/python benchmarks/barn.py --worlds 1-20 [--scale 1.5] [--workers 2] [--out DIR]

The time limit is 50·scale s from the push (100 s at scale 2). BARN's 100 s is 20 times its
10 m at the Jackal's 2 m/s top speed; the chair's pace is its human's 0.8 m/s, at which the
straight 10·scale m takes 12.5·scale s, and the limit is 4 times that: room for detours and
hesitations, while a chair that has stood for most of it has failed. The score's T_opt is
BARN's reference path's length over 0.8 m/s: BARN divides by the robot's top speed, but here
the human sets the pace (the score at the chair's top 1.67 m/s, BARN's own v, is printed
beside it). T runs from the push (t = 1 s) to the first time within the goal's radius. At
scale 2, T_opt is 25-34 s, so the limit is 3-4 T_opt and a success scores 0.25-0.5.

It prints a line per world as it finishes, then the success, collision and timeout rates, the
other failures (a failsafe holding the chair, by cause), BARN's score
``success · T_opt / clip(T, 2·T_opt, 8·T_opt)`` (at most 0.5), and each failed world with why;
the last line is a JSON object of the figures.
"""
from __future__ import annotations

import argparse
import csv
import json
import os
import sys
import tempfile
import time
from collections import Counter
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import yaml

sys.path.insert(0, str(Path(__file__).resolve().parent))
from barn_world import barn_goal, barn_indices, barn_world, optimal_path_length  # noqa: E402

HUMAN_SPEED = 0.8  # m/s: forward 479 of 1000 at the default profile's 1.67 m/s
HUMAN_FORWARD = 479
TOP_SPEED = 1.67  # m/s, the default profile's max_forward_speed (BARN's v is the robot's top speed)
PUSH_AT = 1.0  # s, when the human starts pushing
LIMIT_PER_SCALE = 50.0  # s of time limit per unit of scale, from the push
GOAL_RADIUS = 1.0  # m at scale 1 (BARN's)
SCALE = 2.0


class BarnError(ValueError):
    """A bad option, said as a person would (no traceback)."""


def time_limit(scale: float) -> float:
    """s from the push within which the goal must be reached."""
    return LIMIT_PER_SCALE * scale


def parse_worlds(text: str, available: Sequence[int] | None = None) -> list[int]:
    """``--worlds`` as world numbers, sorted: ``all``, ``1-20``, ``1,2,7``, ``1-5,9``; a bad
    item or a world not held is a BarnError naming the option."""
    available = list(barn_indices() if available is None else available)
    if text.strip().lower() == "all":
        return available
    chosen: set[int] = set()
    for item in text.split(","):
        item = item.strip()
        low, dash, high = item.partition("-")
        try:
            first, last = (int(low), int(high)) if dash else (int(item), int(item))
        except ValueError:
            raise BarnError(f"--worlds {text!r}: {item!r} is not a world number or a range "
                            "like 1-20 (give e.g. 1-20, 1,2,7 or all)") from None
        if first > last:
            raise BarnError(f"--worlds {text!r}: the range {item!r} is empty (low-high)")
        chosen.update(range(first, last + 1))
    held = set(available)
    # a range may span worlds that are not held (multiples of 6); a world named alone may not
    named = {int(item.strip()) for item in text.split(",") if "-" not in item.strip()}
    absent = sorted(n for n in named if n not in held)
    if absent:
        raise BarnError(f"--worlds {text!r}: no BARN world {', '.join(map(str, absent))} here "
                        f"(held: {available[0]}-{available[-1]}, not the multiples of 6)")
    worlds = sorted(chosen & held)
    if not worlds:
        raise BarnError(f"--worlds {text!r}: none of these worlds is held "
                        f"(held: {available[0]}-{available[-1]}, not the multiples of 6)")
    return worlds


def scenario_document(index: int, scale: float = SCALE, seed: int = 1, navigator: bool = False) -> dict[str, Any]:
    """World ``index`` at ``scale`` as a scenario document (what a scenario file holds);
    ``navigator``: with the navigator as the deliberative layer (``docs/navigator.md``)."""
    limit = PUSH_AT + time_limit(scale)
    goal = [round(v, 6) for v in barn_goal(scale)]
    navigation = {"mode": "shared", "goal": goal}
    if navigator:
        navigation["deliberative"] = {"navigator": True}
    return {
        "description": f"BARN world {index} at scale {scale:g}: the human pushes straight ahead "
                       "at 0.8 m/s and never steers; shared control",
        "seed": seed,
        "duration": limit,
        "world": barn_world(index, scale),
        "nodes": [
            {"name": "plant", "type": "plant", "node_id": 3,
             "params": {"localization": {"rate_hz": 2.0, "position_sigma": 0.02, "heading_sigma": 0.01}}},
            {"name": "estimator", "type": "estimator", "node_id": 4},
            {"name": "navigation", "type": "navigation", "node_id": 1,
             "params": navigation},
            {"name": "joystick", "type": "scripted_joystick", "node_id": 2,
             "params": {"script": [{"t": 0.0, "forward": 0, "turn": 0},
                                   {"t": PUSH_AT, "forward": HUMAN_FORWARD, "turn": 0}]}},
        ],
        "criteria": [{"criterion": "no_collision"},
                     {"criterion": "goal", "tolerance": GOAL_RADIUS * scale, "within": limit}],
    }


def write_scenarios(folder: Path, worlds: Iterable[int], scale: float, seed: int,
                    navigator: bool = False) -> dict[int, Path]:
    """Each world's scenario file in ``folder`` (``barn_NNN.yaml``)."""
    folder.mkdir(parents=True, exist_ok=True)
    paths = {}
    for index in worlds:
        path = folder / f"barn_{index:03d}.yaml"
        path.write_text(yaml.safe_dump(scenario_document(index, scale, seed, navigator), sort_keys=False))
        paths[index] = path
    return paths


def run_id(index: int) -> str:
    return f"w{index:03d}"


def world_of(row: dict[str, Any]) -> int:
    return int(str(row["run_id"]).removeprefix("w"))


# -- judging a run -----------------------------------------------------------------------------

def _goal_time(row: dict[str, Any]) -> float | None:
    """When the goal criterion saw the chair in the goal's radius (s of the run), or None."""
    actual = row.get("goal.actual")
    if isinstance(actual, str):  # the row holds the criterion's {'time_s': t} as text
        actual = yaml.safe_load(actual.replace("None", "null"))
    if isinstance(actual, dict):
        return actual.get("time_s")
    return None


def outcome(row: dict[str, Any], causes: Sequence[str] = ()) -> str:
    """A run's outcome: ``success``, ``collision``, ``timeout``, ``failsafe`` (a failsafe stop
    held it short of the goal: ``causes``), or ``error`` (the run raised)."""
    if row.get("error"):
        return "error"
    if (row.get("collisions") or 0) > 0:
        return "collision"
    if row.get("goal.ok"):
        return "success"
    return "failsafe" if causes else "timeout"


def score(row: dict[str, Any], t_opt: float, causes: Sequence[str] = ()) -> float:
    """BARN's score of a run: ``T_opt / clip(T, 2·T_opt, 8·T_opt)`` on success, else 0; T
    from the push."""
    if outcome(row, causes) != "success":
        return 0.0
    t = _goal_time(row) - PUSH_AT
    return t_opt / min(max(t, 2 * t_opt), 8 * t_opt)


def braking_causes(metrics: dict[str, Any] | None) -> list[str]:
    """The failsafe stops' causes in a run's ``metrics.json`` document, in order, each once."""
    causes: list[str] = []
    for event in (metrics or {}).get("failsafe_events", []):
        if event.get("event") == "braking" and event["cause"] not in causes:
            causes.append(event["cause"])
    return causes


def held_causes(metrics: dict[str, Any] | None, summary: dict[str, Any] | None,
                rest: dict[str, Any] | None) -> list[str]:
    """The failsafes that stopped the chair or held it: the causes of the stops (``braking``
    events) and, when a failsafe still held it at the end (``trajectory.csv``), its cause:
    NO_PATH if the deliberative layer had a problem (``summary.json``), else the holds
    (``no pose yet``, ...) never cleared; ``unnamed (STATE)`` if none is found."""
    causes = braking_causes(metrics)
    if rest is None or rest.get("failsafe") in (None, "NONE"):
        return causes
    navigation = ((summary or {}).get("nodes") or {}).get("navigation") or {}
    holding: list[str] = []
    if (navigation.get("deliberative") or {}).get("problem"):  # the latch's start-up hold stays behind it
        return causes + ["NO_PATH"] if "NO_PATH" not in causes else causes
    for event in (metrics or {}).get("failsafe_events", []):
        if event.get("event") == "cleared":
            holding.clear()
        elif event["cause"] not in holding:
            holding.append(event["cause"])
    return causes + [c for c in holding if c not in causes] or [f"unnamed ({rest['failsafe']})"]


def navigation_notes(summary: dict[str, Any] | None, last: int = 3) -> list[str]:
    """The navigation node's last ``last`` notes that say what it did (not a peer's being alive)."""
    events = (((summary or {}).get("nodes") or {}).get("navigation") or {}).get("events") or []
    said = [e for e in events if " alive" not in e and "ready:" not in e]
    return said[-last:]


def summarise(rows: Sequence[dict[str, Any]], scale: float,
              causes: dict[int, Sequence[str]] | None = None,
              ends: dict[int, str] | None = None) -> dict[str, Any]:
    """The figures of a benchmark's rows: rates over the worlds run, BARN's mean score, the
    failures by cause (a failsafe's ``causes``; a timeout by how it ended, ``ends``: the
    maneuver it stood under, or that it was still moving), and the failed worlds."""
    causes, ends = causes or {}, ends or {}
    n = len(rows)
    outcomes = {world_of(row): outcome(row, causes.get(world_of(row), ())) for row in rows}
    counts = Counter(outcomes.values())
    def mean_score(speed: float) -> float:
        scores = [score(row, optimal_path_length(world_of(row), scale) / speed,
                        causes.get(world_of(row), ())) for row in rows]
        return round(sum(scores) / n, 4) if n else 0.0

    others = Counter(cause for world, kind in outcomes.items() if kind == "failsafe"
                     for cause in causes.get(world, ()))
    timeouts = Counter(ends.get(world, "?") for world, kind in outcomes.items() if kind == "timeout")
    rate = (lambda k: round(counts[k] / n, 4) if n else 0.0)
    return {"success": rate("success"), "collisions": rate("collision"), "timeouts": rate("timeout"),
            "failsafes": rate("failsafe"), "errors": rate("error"),
            "failsafe_causes": dict(sorted(others.items())), "timeout_ends": dict(sorted(timeouts.items())),
            "score": mean_score(HUMAN_SPEED), "score_at_top_speed": mean_score(TOP_SPEED),
            "failed": sorted(w for w, kind in outcomes.items() if kind != "success"),
            "scale": scale, "worlds_run": n}


def at_rest(trajectory: Path, still: float = 0.01) -> dict[str, Any] | None:
    """From a run's ``trajectory.csv``: since when the chair stood for good (|v| < ``still``
    m/s to the end, after the push; None: it was moving at the end), and the deliberative
    layer's maneuver and the failsafe in force at the end. None without the file."""
    if not trajectory.is_file():
        return None
    with trajectory.open(newline="") as file:
        rows = list(csv.DictReader(file))
    if not rows:
        return None
    since = None
    for line in rows:
        moving = abs(float(line["v_mps"] or 0)) >= still or float(line["time_s"]) <= PUSH_AT
        since = None if moving else (since if since is not None else float(line["time_s"]))
    return {"still_from_s": since, "maneuver": rows[-1].get("maneuver") or None,
            "failsafe": rows[-1].get("failsafe") or None}


def end_label(rest: dict[str, Any] | None) -> str:
    """How a run ended, for grouping timeouts: ``stood under STOP``, ``still moving``."""
    if rest is None:
        return "?"
    if rest["still_from_s"] is None:
        return "still moving"
    return f"stood under {rest['maneuver'] or 'no maneuver'}"


def why(row: dict[str, Any], metrics: dict[str, Any] | None, scale: float,
        rest: dict[str, Any] | None = None, summary: dict[str, Any] | None = None) -> str:
    """Why a world failed, in a line: its failing criteria's values, failsafes, where it stopped."""
    if row.get("error"):
        return f"the run raised: {row['error']}"
    parts = []
    if (row.get("collisions") or 0) > 0:
        parts.append(f"{row['collisions']} collision(s) with {row.get('collided_with') or '?'}")
    if not row.get("goal.ok"):
        t = _goal_time(row)
        parts.append(f"goal not reached within {time_limit(scale):g} s" if t is None else
                     f"goal reached {t - PUSH_AT:.1f} s after the push, past {time_limit(scale):g} s")
    stops = [e for e in (metrics or {}).get("failsafe_events", []) if e.get("event") == "braking"]
    if stops:
        parts.append("failsafe stop(s): " + ", ".join(f"{e['cause']} at {e['time_s']:.1f} s" for e in stops))
    held = [c for c in held_causes(metrics, summary, rest) if c not in {e["cause"] for e in stops}]
    if held:
        parts.append(f"held by a failsafe at the end: {', '.join(held)}")
    goal_x = barn_goal(scale)[0]
    x, y = row.get("final_x"), row.get("final_y")
    if x is not None:
        parts.append(f"ended at ({x:.2f}, {y:.2f}), {goal_x - x:.1f} m short of the goal's x, "
                     f"path {row.get('path_length_m') or 0:.1f} m, clearance "
                     f"{row.get('min_clearance_m') if row.get('min_clearance_m') is not None else float('nan'):.2f} m")
    if rest:
        state = f"maneuver {rest['maneuver'] or '-'}, failsafe {rest['failsafe'] or '-'} at the end"
        parts.append(f"stood from {rest['still_from_s']:.1f} s ({state})" if rest["still_from_s"] is not None
                     else f"still moving at the end ({state})")
    notes = navigation_notes(summary)
    if notes:
        parts.append("navigation's last notes: " + " | ".join(notes))
    return "; ".join(parts)


def world_line(row: dict[str, Any], kind: str, scale: float) -> str:
    t = _goal_time(row)
    facts = f"goal {t - PUSH_AT:.1f} s" if t is not None else "goal not reached"
    if row.get("final_x") is not None:
        facts += f", ended ({row['final_x']:.2f}, {row['final_y']:.2f})"
    if row.get("collisions"):
        facts += f", {row['collisions']} collision(s)"
    return f"world {world_of(row):3d}: {kind.upper():9} {facts} [{row.get('wall_time_s', 0):.0f} s wall]"


# -- the command line --------------------------------------------------------------------------

def options(argv: Sequence[str] | None = None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="barn.py", description=__doc__.split("\n")[0])
    parser.add_argument("--worlds", default="all", help="e.g. 1-20 (a range skips the multiples of 6, not held), 1,2,7 or all (default)")
    parser.add_argument("--scale", type=float, default=SCALE, help="BARN's worlds scaled (default 2)")
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1,
                        help="worker processes (default: the cores)")
    parser.add_argument("--out", type=Path, help="keep runs.csv and each run's files here")
    parser.add_argument("--seed", type=int, default=1, help="the runs' seed (default 1)")
    parser.add_argument("--navigator", action="store_true",
                        help="the navigator as the deliberative layer (docs/navigator.md)")
    args = parser.parse_args(argv)
    if not args.scale > 0 or args.scale != args.scale or args.scale == float("inf"):
        parser.error(f"--scale {args.scale:g}: must be a positive number")
    if args.workers < 1:
        parser.error(f"--workers {args.workers}: must be at least 1")
    if args.seed < 0:
        parser.error(f"--seed {args.seed}: must not be negative")
    if args.out is not None and (args.out / "runs.csv").is_file():
        parser.error(f"--out {args.out}: holds a benchmark's runs.csv already; give another folder")
    if args.out is not None and args.out.exists() and not args.out.is_dir():
        parser.error(f"--out {args.out}: is a file, not a folder")
    try:
        args.world_list = parse_worlds(args.worlds)
    except BarnError as error:
        parser.error(str(error))
    return args


def main(argv: Sequence[str] | None = None) -> dict[str, Any]:
    args = options(argv)
    from wheelchair_sim.runtime import sweep  # noqa: PLC0415

    started = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="barn-") as scratch:
        out = args.out if args.out is not None else Path(scratch)
        out.mkdir(parents=True, exist_ok=True)
        results = sweep.Results.open(out, resume=False)
        files = write_scenarios(out / "scenarios", args.world_list, args.scale, args.seed, args.navigator)
        todo = [sweep.RunTask(sweep.Run(run_id(index), {}, args.seed), str(path.resolve()),
                              keep_dir=str(out / "runs" / run_id(index)))
                for index, path in files.items()]
        print(f"BARN at scale {args.scale:g}: {len(todo)} world(s), {args.workers} worker(s), "
              f"limit {time_limit(args.scale):g} s from the push, goal radius {GOAL_RADIUS * args.scale:g} m",
              flush=True)
        rows = (sweep.serial_rows(todo) if args.workers == 1 or len(todo) <= 1
                else sweep.pool_rows(todo, min(args.workers, len(todo))))
        metrics: dict[int, dict] = {}
        rests: dict[int, dict | None] = {}
        summaries: dict[int, dict] = {}
        causes: dict[int, list[str]] = {}
        try:
            for row in rows:
                results.add(row)
                index = world_of(row)
                path = out / "runs" / run_id(index) / "metrics.json"
                metrics[index] = json.loads(path.read_text()) if path.is_file() else {}
                rests[index] = at_rest(path.with_name("trajectory.csv"))
                beside = path.with_name("summary.json")
                summaries[index] = json.loads(beside.read_text()) if beside.is_file() else {}
                causes[index] = held_causes(metrics[index], summaries[index], rests[index])
                print(world_line(row, outcome(row, causes[index]), args.scale), flush=True)
        finally:
            rows.close()
            results.finish()
        ordered = results.sorted_rows()
        ends = {index: end_label(rest) for index, rest in rests.items()}
        figures = summarise(ordered, args.scale, causes, ends)
        failures = {world_of(row): why(row, metrics.get(world_of(row)), args.scale, rests.get(world_of(row)),
                                       summaries.get(world_of(row)))
                    for row in ordered if world_of(row) in figures["failed"]}
    figures["wall_time_s"] = round(time.perf_counter() - started, 1)
    n = figures["worlds_run"]
    print(f"\n{n} world(s) at scale {args.scale:g} in {figures['wall_time_s']:.0f} s")
    print(f"success    {figures['success']:.1%}")
    print(f"collisions {figures['collisions']:.1%}")
    print(f"timeouts   {figures['timeouts']:.1%} (goal not reached in {time_limit(args.scale):g} s, no collision, "
          "no failsafe stop)" + (": " + ", ".join(f"{end}: {k}" for end, k in figures["timeout_ends"].items())
                                 if figures["timeout_ends"] else ""))
    print(f"other      {figures['failsafes']:.1%} held by a failsafe"
          + (f" ({', '.join(f'{c}: {k}' for c, k in figures['failsafe_causes'].items())})"
             if figures["failsafe_causes"] else "")
          + (f", {figures['errors']:.1%} raised" if figures["errors"] else ""))
    print(f"score      {figures['score']:.4f} (BARN's, T_opt at {HUMAN_SPEED} m/s, the human's speed; "
          f"{figures['score_at_top_speed']:.4f} at the chair's top {TOP_SPEED} m/s, BARN's own v)")
    if failures:
        print("failed:")
        for index, text in failures.items():
            print(f"  world {index:3d}: {text}")
    print(json.dumps(figures))
    return figures


if __name__ == "__main__":
    main()
