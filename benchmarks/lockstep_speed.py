"""Simulated seconds per wall second of a lockstep run, against the bare plant.

The run: the ``joystick_drive`` scenario stretched to 60 s (plant, manual drive, scripted
joystick and all their bus traffic: heartbeats, WHEEL_CMD, JOYSTICK, WHEEL_ODOM and IMU at
100 Hz, encoded, checked, arbitrated on the simulated wire, decoded, logged to a candump file),
or another shipped scenario (``--scenario paper_obstacle``: the estimator and the navigation
controller too). The baseline: a bare ``Plant`` in the same world stepping the same time
through the same wheel set-points (those the plant node applied, replayed at 20 Hz), in the
same process. Rounds alternate and medians are reported (noisy machines), of wall time and
of processor time (``time.process_time``, which other processes on a shared machine move
less: ``stack_process_s``, ``cost_ratio_process_time``).

Then one more run, timed per stage, gives where the stack's time goes: ``physics``
(``Plant.step``), ``sensors`` (encoders, IMU, contacts, clearances), ``encode``
(``Transmitter.frame``), ``decode`` (``Receiver.receive``, every check), ``wire``
(arbitration and wire time), ``log`` (the recorder), each node type's ``handlers``
(``on_message``) and ``tasks`` (``run_due``), and ``runner`` (the rest: the event loop and
frame dispatch). Each stage's time is exclusive (a task's time excludes the physics, encoding
and sensing it calls); the timers cost about 1 µs a call, so this run is slower than the
others, and its shares, not its total, are the figures (``stages_share``).

With ``--instructions`` (valgrind needed) the stack and the bare plant are compared in machine
instructions instead, which a busy machine does not move (``benchmarks/instructions.py``): one
run of each in one process under callgrind (``instructions_ratio_lockstep_to_bare``).

    python benchmarks/lockstep_speed.py [--seconds 60] [--rounds 3] [--scenario NAME] [--instructions]

The last line printed is a JSON object of the figures.
"""
from __future__ import annotations

import argparse
import collections
import json
import statistics
import tempfile
import time

import instructions
from wheelchair_sim.nodes.base import Node
from wheelchair_sim.plant.simulation import Plant
from wheelchair_sim.protocol.link import Receiver, Transmitter
from wheelchair_sim.runtime.lockstep import LockstepRun, run_scenario
from wheelchair_sim.runtime.recorder import RunRecorder
from wheelchair_sim.runtime.scenario import load_scenario


class StageTimes:
    """Exclusive wall time per stage of methods wrapped while it is in a ``with`` block."""

    def __init__(self) -> None:
        self.seconds: dict[str, float] = collections.defaultdict(float)
        self._children = [0.0]  # time of the calls nested in each open call
        self._patches = []

    def wrap(self, owner: type, name: str, stage) -> None:
        """Time ``owner.name`` as ``stage`` (a name, or a function of the instance)."""
        original = getattr(owner, name)
        seconds, children, clock = self.seconds, self._children, time.perf_counter

        def timed(instance, *args, **kwargs):
            children.append(0.0)
            start = clock()
            try:
                return original(instance, *args, **kwargs)
            finally:
                elapsed = clock() - start
                label = stage if isinstance(stage, str) else stage(instance)
                seconds[label] += elapsed - children.pop()
                children[-1] += elapsed
        self._patches.append((owner, name, original))
        setattr(owner, name, timed)

    def __enter__(self) -> "StageTimes":
        return self

    def __exit__(self, *exc) -> None:
        for owner, name, original in reversed(self._patches):
            setattr(owner, name, original)


def staged(scenario: str, seconds: float, folder: str) -> tuple[dict[str, float], float]:
    """Exclusive seconds per stage of one run, and its wall time."""
    with StageTimes() as stages:
        stages.wrap(Plant, "step", "physics")
        for sensor in ("encoder_ticks", "imu_sample", "contacts", "clearances"):
            stages.wrap(Plant, sensor, "sensors")
        stages.wrap(Transmitter, "frame", "encode")
        stages.wrap(Receiver, "receive", "decode")
        stages.wrap(LockstepRun, "_start_transmission", "wire")
        stages.wrap(LockstepRun, "_offer", "wire")
        stages.wrap(RunRecorder, "record", "log")
        stages.wrap(RunRecorder, "close_log", "log")
        for node_type in {type(node) for node in _node_classes()}:
            if "on_message" in vars(node_type):
                stages.wrap(node_type, "on_message", lambda node: f"handlers {type(node).__name__}")
        stages.wrap(Node, "run_due", lambda node: f"tasks {type(node).__name__}")
        stages.wrap(LockstepRun, "run", "runner")
        loaded = load_scenario(scenario, duration=seconds)
        start = time.perf_counter()
        run_scenario(loaded, folder)
        wall = time.perf_counter() - start
    return dict(stages.seconds), wall


def _node_classes():
    from wheelchair_sim.nodes.registry import node_types
    return [cls.__new__(cls) for cls in node_types().values()]


def lockstep(scenario: str, seconds: float, folder: str):
    """Wall and processor seconds of one run, its frames and the plant's set-points."""
    loaded = load_scenario(scenario, duration=seconds)
    start, cpu = time.perf_counter(), time.process_time()
    result = run_scenario(loaded, folder)
    wall, cpu = time.perf_counter() - start, time.process_time() - cpu
    # the set-points the plant applied, to drive the bare plant through the same motion
    schedule = [(s.truth.time, s.set_points) for s in result.node("plant").truth]
    return wall, cpu, result.bus.frames, schedule


def bare(scenario: str, seconds: float, schedule) -> tuple[float, float]:
    """Wall and processor seconds of the bare plant through ``schedule``."""
    loaded = load_scenario(scenario)
    with Plant(loaded.world) as plant:
        start, cpu = time.perf_counter(), time.process_time()
        _drive(plant, seconds, schedule)
        return time.perf_counter() - start, time.process_time() - cpu


def _drive(plant: Plant, seconds: float, schedule) -> None:
    """Step ``plant`` to ``seconds`` through the set-points of ``schedule``."""
    for (when, set_points), (until, _) in zip(schedule, schedule[1:] + [(seconds, None)]):
        plant.set_wheel_speeds(*set_points)
        plant.step(round(until / plant.dt) - plant.steps)


def counted_phases(scenario: str, seconds: float) -> None:
    """The phases ``--instructions`` counts: one lockstep run, then the bare plant through its
    motion (run under callgrind by :func:`instructions_main`)."""
    with tempfile.TemporaryDirectory() as folder:
        # a short run first, as a timed round follows others: the run's first-time imports
        # (filterpy, scipy's parts) and caches are its set-up, not its cost per simulated second
        run_scenario(load_scenario(scenario, duration=min(seconds, 1.0)), folder)
        loaded = load_scenario(scenario, duration=seconds)
        instructions.mark("set-up")
        result = run_scenario(loaded, folder)
        instructions.mark("stack")
        schedule = [(s.truth.time, s.set_points) for s in result.node("plant").truth]
        with Plant(load_scenario(scenario).world) as plant:
            instructions.mark("the bare plant built")
            _drive(plant, seconds, schedule)
            instructions.mark("bare")
    instructions.phases_done()


def instructions_main(scenario: str, seconds: float) -> None:
    counts = instructions.rerun_counted(
        [__file__, "--scenario", scenario, "--seconds", str(seconds)])
    figures = {
        "scenario": scenario,
        "simulated_s": seconds,
        "instructions_ratio_lockstep_to_bare": round(counts["stack"] / counts["bare"], 3),
        "instructions_stack": counts["stack"],
        "instructions_bare": counts["bare"],
    }
    print(f"{scenario}, {seconds:g} simulated s: the stack {counts['stack'] / 1e9:.2f} G instructions, "
          f"the bare plant {counts['bare'] / 1e9:.2f} G: "
          f"{figures['instructions_ratio_lockstep_to_bare']:.3f}× (aim: at most 1.3×)")
    print(json.dumps(figures))


def main() -> None:
    options = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    options.add_argument("--seconds", type=float, default=60.0, help="simulated seconds a round")
    options.add_argument("--rounds", type=int, default=3)
    options.add_argument("--scenario", default="joystick_drive", help="a shipped scenario with a plant")
    options.add_argument("--instructions", action="store_true",
                         help="count machine instructions under callgrind instead of timing rounds")
    args = options.parse_args()
    if not 0 < args.seconds < float("inf") or args.rounds < 1:
        options.error(f"--seconds {args.seconds}, --rounds {args.rounds}: give a positive number of "
                      "seconds and 1 or more rounds")
    if instructions.counting():
        return counted_phases(args.scenario, args.seconds)
    if args.instructions:
        return instructions_main(args.scenario, args.seconds)
    stack, plain, stack_cpu, plain_cpu, frames = [], [], [], [], 0
    with tempfile.TemporaryDirectory() as folder:
        for _ in range(args.rounds):
            wall, cpu, frames, schedule = lockstep(args.scenario, args.seconds, folder)
            stack.append(wall)
            stack_cpu.append(cpu)
            wall, cpu = bare(args.scenario, args.seconds, schedule)
            plain.append(wall)
            plain_cpu.append(cpu)
        stages, staged_wall = staged(args.scenario, args.seconds, folder)
    ratios = [s / p for s, p in zip(stack, plain)]
    cpu_ratios = [s / p for s, p in zip(stack_cpu, plain_cpu)]
    total = sum(stages.values())
    share = {name: round(value / total, 3) for name, value in sorted(stages.items(), key=lambda kv: -kv[1])}
    per_frame = {name: round(1e6 * value / frames, 2) for name, value in share.items() for value in [stages[name]]}
    figures = {
        "scenario": args.scenario,
        "simulated_s": args.seconds,
        "lockstep_sim_s_per_wall_s": round(args.seconds / statistics.median(stack), 2),
        "bare_plant_sim_s_per_wall_s": round(args.seconds / statistics.median(plain), 2),
        "cost_ratio_lockstep_to_bare": round(statistics.median(ratios), 3),
        "ratio_min": round(min(ratios), 3),
        "ratio_max": round(max(ratios), 3),
        "stack_process_s": round(statistics.median(stack_cpu), 3),
        "stack_process_s_min": round(min(stack_cpu), 3),
        "stack_process_s_max": round(max(stack_cpu), 3),
        "bare_process_s": round(statistics.median(plain_cpu), 3),
        "cost_ratio_process_time": round(statistics.median(cpu_ratios), 3),
        "frames": frames,
        "rounds": args.rounds,
        "stages_share": share,
        "stages_us_per_frame_timed_run": per_frame,
        "stack_to_physics_timed_run": round(total / stages["physics"], 3),
    }
    print(f"lockstep stack: {figures['lockstep_sim_s_per_wall_s']:.1f} simulated s per wall s "
          f"({frames} frames in {args.seconds:.0f} s)")
    print(f"bare plant:     {figures['bare_plant_sim_s_per_wall_s']:.1f} simulated s per wall s")
    print(f"the stack costs {figures['cost_ratio_lockstep_to_bare']:.2f}× the bare physics "
          f"(rounds {figures['ratio_min']:.2f}–{figures['ratio_max']:.2f}; aim: at most 1.3×)")
    print(f"processor time: the stack {figures['stack_process_s']:.2f} s "
          f"({figures['stack_process_s_min']:.2f}–{figures['stack_process_s_max']:.2f}), the bare plant "
          f"{figures['bare_process_s']:.2f} s: {figures['cost_ratio_process_time']:.2f}×")
    print(f"where the time goes (one timed run, {staged_wall:.2f} s wall):")
    for name, part in share.items():
        print(f"  {name:<28} {100 * part:5.1f} %  {per_frame[name]:7.2f} µs per frame")
    print(json.dumps(figures))


if __name__ == "__main__":
    main()
