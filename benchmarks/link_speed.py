"""Frames encoded and decoded per second through the link layer, against plain cantools.

Both encode and decode the same messages of the default set (one of each cyclic message, a
STATUS and a HEARTBEAT) in this process. The baseline is bare cantools: ``Message.encode`` of a
signal dict (counter, CRC and MAC signals included, all zero) and ``Message.decode`` of the
bytes. The link layer is ``Transmitter.encode`` (typed message -> ``can.Message`` with counter,
CRC-8 and, keyed, the truncated HMAC) and ``Receiver.receive`` (every check of the one decode
path, typed message out, link statistics updated); ``link_frames`` is the same with
``Transmitter.frame`` (the light ``Frame`` record a node's outbox holds in lockstep) instead of
a ``can.Message``. Rounds alternate between the variants and the median is reported, since
the machines here are noisy.

    python benchmarks/link_speed.py [--frames N] [--rounds K]

The issue's bar: the layer costs at most 2x plain cantools. The last line printed is a JSON
object of the figures.
"""
from __future__ import annotations

import argparse
import json
import statistics
import time

from wheelchair_sim.protocol import Receiver, Transmitter, dbc, secoc
from wheelchair_sim.protocol import messages as m

MESSAGES = [
    m.WheelCommand(1.234, -0.567),
    m.Joystick(640, -125, 1),
    m.WheelOdometry(123_456, 654_321),
    m.Imu(0.52, 0.98, -0.25),
    m.Pose(12.345, -6.789),
    m.PoseHeading(-2.7183, 0.012, 0.034, 0.005),
    m.Status(m.DriveMode.SHARED, m.Maneuver.AVOID_LEFT, m.Failsafe.NONE, m.FailsafeCause.NONE, 2.5e-3),
    m.Heartbeat(m.NodeType.PLANT, m.NodeState.OPERATIONAL, m.Health.OK, 12.5),
]


def cantools_round(frames: int) -> float:
    catalog = dbc.default_catalog()
    work = []
    for message in MESSAGES:
        spec = catalog.by_class[type(message)]
        signals = {name: int(getattr(message, name)) if name in dict(spec.enums) else getattr(message, name)
                   for name in spec.fields}
        signals.update({field: 0 for field in dbc.LINK_FIELDS if getattr(spec, field) is not None})
        work.append((spec.dbc, signals))
    count = len(work)
    start = time.perf_counter()
    for i in range(frames):
        message, signals = work[i % count]
        message.decode(message.encode(signals))
    return frames / (time.perf_counter() - start)


def link_round(frames: int, key: secoc.SecretKey | None, light: bool = False) -> float:
    now = [0.0]
    clock = lambda: now[0]  # noqa: E731 - the receiver's injected clock
    sender = Transmitter(1, key=key, sends=("WHEEL_CMD", "JOYSTICK"))
    receiver = Receiver(clock, key=key)
    for sync in sender.sync_frames():
        receiver.receive(sync)
    count = len(MESSAGES)
    encode, receive = (sender.frame if light else sender.encode), receiver.receive
    start = time.perf_counter()
    for i in range(frames):
        now[0] += 0.001
        result = receive(encode(MESSAGES[i % count]))
    elapsed = time.perf_counter() - start
    assert result.accepted and receiver.received == frames + len(sender.sync_frames()) * bool(key)
    return frames / elapsed


def main() -> None:
    options = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    options.add_argument("--frames", type=int, default=16_000, help="frames a round")
    options.add_argument("--rounds", type=int, default=7)
    args = options.parse_args()
    key = secoc.SecretKey(b"benchmark key, not a secret!....")

    cantools_round(2000), link_round(2000, None), link_round(2000, key)  # warm up
    rates = {"cantools": [], "link": [], "link_keyed": [], "link_frames": []}
    for _ in range(args.rounds):
        rates["cantools"].append(cantools_round(args.frames))
        rates["link"].append(link_round(args.frames, None))
        rates["link_keyed"].append(link_round(args.frames, key))
        rates["link_frames"].append(link_round(args.frames, None, light=True))
    # cost ratio = time per frame through the layer / time per frame through bare cantools
    ratios = [c / l for c, l in zip(rates["cantools"], rates["link"])]
    keyed_ratios = [c / l for c, l in zip(rates["cantools"], rates["link_keyed"])]
    light_ratios = [c / l for c, l in zip(rates["cantools"], rates["link_frames"])]
    median = {name: statistics.median(values) for name, values in rates.items()}
    figures = {
        "cantools_frames_per_s": round(median["cantools"]),
        "link_frames_per_s": round(median["link"]),
        "link_keyed_frames_per_s": round(median["link_keyed"]),
        "cost_ratio_link_to_cantools": round(statistics.median(ratios), 3),
        "cost_ratio_keyed_to_cantools": round(statistics.median(keyed_ratios), 3),
        "link_frames_per_s_light_records": round(median["link_frames"]),
        "cost_ratio_light_records_to_cantools": round(statistics.median(light_ratios), 3),
        "cost_ratio_min": round(min(ratios), 3),
        "cost_ratio_max": round(max(ratios), 3),
        "frames_per_round": args.frames,
        "rounds": args.rounds,
    }
    print(f"plain cantools encode+decode: {figures['cantools_frames_per_s']:>8} frames/s")
    print(f"link layer, no key:           {figures['link_frames_per_s']:>8} frames/s  "
          f"(costs {figures['cost_ratio_link_to_cantools']}x cantools)")
    print(f"link layer, keyed (HMAC):     {figures['link_keyed_frames_per_s']:>8} frames/s  "
          f"(costs {figures['cost_ratio_keyed_to_cantools']}x cantools)")
    print(f"link layer, Frame records:    {figures['link_frames_per_s_light_records']:>8} frames/s  "
          f"(costs {figures['cost_ratio_light_records_to_cantools']}x cantools)")
    print(json.dumps(figures))


if __name__ == "__main__":
    main()
