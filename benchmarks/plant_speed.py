"""Steps per second of the plant with its sensors, against a bare pybullet loop.

Both run the same URDF in the same world (the demo hallway) in this process, the chair turning
on the spot: the plant through ``Plant.step`` with encoder and IMU reads at 100 Hz and a
clearance query at 20 Hz, as a plant node would; the baseline as bare ``stepSimulation`` calls
on an identical scene with the motors set once. Rounds alternate between the two and the
median of each is reported, since the machines here are noisy; each round is timed in
processor time (``time.process_time``), which leaves out the time another process holds the
core. One more timed round gives
each part's cost per call as it runs between physics steps (``per_call_us``: ``Plant.step``,
the encoder and IMU reads, the clearance query; the bare step for comparison).

The plant cannot be faster than the pybullet calls it makes: one round of the plant loop is
recorded call by call (each pybullet function the plant called, with its arguments, step by
step) and replayed against bare stepping in the same alternating rounds, with no plant code
around the calls (``ratio_pybullet_calls_to_bare``: the ceiling of ``ratio_plant_to_bare``
with these reads, whatever the plant's Python costs).

With ``--instructions`` (valgrind needed) the same comparison is made in machine instructions,
which a busy machine does not move (``benchmarks/instructions.py``): one process under callgrind
counts the plant loop, the bare loop and the replayed calls over the same steps, and each
pybullet function's replayed calls on their own (``instructions_per_step``).

    python benchmarks/plant_speed.py [--steps N] [--rounds K] [--instructions]

The last line printed is a JSON object of the figures.
"""
from __future__ import annotations

import argparse
import collections
import json
import statistics
import time

import pybullet as pb

import instructions
from wheelchair_sim.plant.simulation import Plant
from wheelchair_sim.resources import config_path
from wheelchair_sim.plant.world import load_world

LEFT, RIGHT = -3.0, 3.0  # rad/s: turning on the spot stays clear of the walls


def plant_loop(plant: Plant, steps: int) -> float:
    sensor_every = round(plant.config.physics_rate_hz / 100)
    clearance_every = round(plant.config.physics_rate_hz / 20)
    start = time.process_time()
    for step in range(1, steps + 1):
        plant.step()
        if step % sensor_every == 0:
            plant.encoder_ticks()
            plant.imu_sample()
        if step % clearance_every == 0:
            plant.min_clearance()
    return steps / (time.process_time() - start)


def per_call(plant: Plant, bare: Plant, steps: int) -> dict[str, float]:
    """Mean µs per call of each part of :func:`plant_loop`, timed one by one in the loop."""
    sensor_every = round(plant.config.physics_rate_hz / 100)
    clearance_every = round(plant.config.physics_rate_hz / 20)
    clock = time.perf_counter
    totals = {"plant_step": 0.0, "encoder_ticks": 0.0, "imu_sample": 0.0, "min_clearance": 0.0}
    calls = dict.fromkeys(totals, 0)
    for step in range(1, steps + 1):
        parts = [("plant_step", plant.step)]
        if step % sensor_every == 0:
            parts += [("encoder_ticks", plant.encoder_ticks), ("imu_sample", plant.imu_sample)]
        if step % clearance_every == 0:
            parts.append(("min_clearance", plant.min_clearance))
        for name, part in parts:
            start = clock()
            part()
            totals[name] += clock() - start
            calls[name] += 1
    figures = {name: round(totals[name] / calls[name] * 1e6, 2) for name in totals if calls[name]}
    figures["bare_step"] = round(1e6 / bare_loop(bare, steps), 2)
    return figures


def bare_loop(plant: Plant, steps: int) -> float:
    client = plant.client
    step_simulation = pb.stepSimulation
    start = time.process_time()
    for _ in range(steps):
        step_simulation(physicsClientId=client)
    return steps / (time.process_time() - start)


def record_calls(plant: Plant, steps: int) -> list[list[tuple]]:
    """The pybullet calls :func:`plant_loop` makes in ``steps`` steps, step by step: for each
    physics step (from its ``stepSimulation`` up to the next), ``(function, args, kwargs)``."""
    calls: list[list[tuple]] = []
    names = [name for name in dir(pb) if callable(getattr(pb, name)) and not name.startswith("_")]
    originals = {name: getattr(pb, name) for name in names}

    def recorder(name):
        function = originals[name]

        def record(*args, **kwargs):
            if name == "stepSimulation":
                calls.append([])
            calls[-1].append((function, args, kwargs))
            return function(*args, **kwargs)
        return record

    try:
        for name in names:
            setattr(pb, name, recorder(name))
        plant_loop(plant, steps)
    finally:
        for name, function in originals.items():
            setattr(pb, name, function)
    return calls


def replay_loop(calls: list[list[tuple]]) -> float:
    """Steps per processor second of the recorded calls made again, and nothing else."""
    start = time.process_time()
    for step in calls:
        for function, args, kwargs in step:
            function(*args, **kwargs)
    return len(calls) / (time.process_time() - start)


def _plants():
    """The measured plant and the bare one in the demo hallway, turning on the spot, warmed up."""
    world = load_world(config_path("worlds/demo.yaml"))
    ours, bare = Plant(world), Plant(world)
    ours.set_wheel_speeds(LEFT, RIGHT)
    bare.set_wheel_speeds(LEFT, RIGHT)
    for motor in bare.motors:
        motor.target = motor.set_point  # no ramp: the bare loop sets its motors once
    bare._apply_motors()
    plant_loop(ours, 240)  # warm up both
    bare_loop(bare, 240)
    return ours, bare


def counted_phases(steps: int) -> None:
    """The phases ``--instructions`` counts (run under callgrind by :func:`instructions_main`)."""
    ours, bare = _plants()
    with ours, bare:
        calls = record_calls(ours, steps)
        alone = {name: [[call for call in step if call[0].__name__ == name] for step in calls]
                 for name in {call[0].__name__ for step in calls for call in step}}
        instructions.mark("set-up")
        plant_loop(ours, steps)
        instructions.mark("plant")
        bare_loop(bare, steps)
        instructions.mark("bare")
        replay_loop(calls)
        instructions.mark("pybullet calls")
        for name, only in sorted(alone.items()):
            replay_loop(only)
            instructions.mark(name)
    instructions.phases_done()


def instructions_main(steps: int) -> None:
    counts = instructions.rerun_counted([__file__, "--steps", str(steps)])
    per_step = {name: round(count / steps) for name, count in counts.items()}
    figures = {
        "instructions_ratio_plant_to_bare": round(counts["bare"] / counts["plant"], 4),
        "instructions_ratio_pybullet_calls_to_bare": round(counts["bare"] / counts["pybullet calls"], 4),
        "instructions_per_step": per_step,
        "steps": steps,
    }
    bare = per_step["bare"]
    print(f"instructions a step: plant {per_step['plant']:,}, bare {bare:,}, "
          f"the plant's pybullet calls replayed {per_step['pybullet calls']:,}")
    print(f"ratio plant/bare: {figures['instructions_ratio_plant_to_bare']:.4f}; its pybullet calls "
          f"alone/bare: {figures['instructions_ratio_pybullet_calls_to_bare']:.4f}")
    for name, count in per_step.items():
        if name not in ("plant", "bare", "pybullet calls"):
            print(f"  {name:<32} {count:9,} a step ({100 * count / bare:5.2f} % of a bare step)")
    print(json.dumps(figures))


def main() -> None:
    options = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    options.add_argument("--steps", type=int, default=2400, help="physics steps a round")
    options.add_argument("--rounds", type=int, default=7)
    options.add_argument("--instructions", action="store_true",
                         help="count machine instructions under callgrind instead of timing rounds")
    args = options.parse_args()
    if args.steps < 1 or args.rounds < 1:
        options.error(f"--steps {args.steps}, --rounds {args.rounds}: give 1 or more of each")
    if instructions.counting():
        return counted_phases(args.steps)
    if args.instructions:
        return instructions_main(args.steps)

    ours, bare = _plants()
    with ours, bare:
        calls = record_calls(ours, args.steps)
        plant_rates, bare_rates, replay_rates, replay_bare_rates = [], [], [], []
        for _ in range(args.rounds):
            plant_rates.append(plant_loop(ours, args.steps))
            bare_rates.append(bare_loop(bare, args.steps))
            replay_rates.append(replay_loop(calls))
            replay_bare_rates.append(bare_loop(bare, args.steps))
        parts = per_call(ours, bare, args.steps)
    plant_rate, bare_rate = statistics.median(plant_rates), statistics.median(bare_rates)
    ratios = [p / b for p, b in zip(plant_rates, bare_rates)]
    replay_ratios = [p / b for p, b in zip(replay_rates, replay_bare_rates)]
    per_step = collections.Counter(function.__name__ for step in calls for function, *_ in step)
    figures = {
        "plant_steps_per_s": round(plant_rate),
        "bare_pybullet_steps_per_s": round(bare_rate),
        "ratio_plant_to_bare": round(statistics.median(ratios), 3),
        "ratio_min": round(min(ratios), 3),
        "ratio_max": round(max(ratios), 3),
        "ratio_pybullet_calls_to_bare": round(statistics.median(replay_ratios), 3),
        "ratio_pybullet_calls_min": round(min(replay_ratios), 3),
        "ratio_pybullet_calls_max": round(max(replay_ratios), 3),
        "pybullet_calls_per_step": {name: round(count / len(calls), 3) for name, count in per_step.items()},
        "real_time_factor_plant": round(plant_rate / 240, 1),
        "per_call_us": parts,
        "steps_per_round": args.steps,
        "rounds": args.rounds,
    }
    print(f"plant with sensors: {plant_rate:,.0f} steps/s ({plant_rate / 240:.1f}× real time at 240 Hz)")
    print(f"bare pybullet loop: {bare_rate:,.0f} steps/s")
    print(f"ratio plant/bare:   {figures['ratio_plant_to_bare']:.3f} "
          f"(rounds from {figures['ratio_min']:.3f} to {figures['ratio_max']:.3f})")
    print(f"its pybullet calls alone/bare: {figures['ratio_pybullet_calls_to_bare']:.3f} "
          f"(rounds from {figures['ratio_pybullet_calls_min']:.3f} to "
          f"{figures['ratio_pybullet_calls_max']:.3f})")
    print("per call between steps (µs): " + ", ".join(f"{name} {us:.1f}" for name, us in parts.items()))
    print(json.dumps(figures))


if __name__ == "__main__":
    main()
