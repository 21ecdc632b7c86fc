"""The frame campaign: 10^6 genuine, mutated and random frames over every node type, with and
without a key, counted by rejection reason and by node.

Each node type of the registry is built as on the fuzzed bus of ``tests/robustness_support.py``
and fed by ``wheelchair_sim.nodes.checker.BusFuzzer`` through ``fuzz_node`` (its fast path,
``node.handle(frame)``, with ``node.run_due()`` every 10 ms of its simulated clock, in storms of
corrupt frames and calms), under the same safety watches as the robustness tests, but counting
failures instead of stopping at the first. Every case has its own seed from ``--seed`` (numpy
SeedSequence), printed beside its figures, so any case reproduces alone.

    python benchmarks/frame_campaign.py [--frames N] [--seed S]

It prints, per node type and key setting, the frames fed, the frames accepted, the rejections by
reason, the exceptions raised out of the node (must be 0) and the safety violations with the
first of them in words; then the totals and the throughput (frames per second of wall time,
generation and checks included). The last line is a JSON object of the figures. Exit status 1
if anything raised or a watch complained.
"""
from __future__ import annotations

import argparse
import collections
import json
import logging
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))  # the safety watches

from robustness_support import SCHEDULE, build_fuzzed, watches_for  # noqa: E402
from wheelchair_sim.nodes.checker import BusFuzzer, fuzz_node  # noqa: E402
from wheelchair_sim.nodes.registry import NODE_TYPES  # noqa: E402
from wheelchair_sim.protocol import secoc  # noqa: E402

KEY = secoc.SecretKey(bytes(range(32)))  # a test key: the campaign says nothing of any real one


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=1_000_000, help="frames in all (default 10^6)")
    parser.add_argument("--seed", type=int, default=1, help="campaign seed (each case's derives from it)")
    args = parser.parse_args(argv)
    if args.frames < 1 or args.seed < 0:
        parser.error("--frames must be at least 1 and --seed not negative")
    logging.basicConfig(level=logging.ERROR)  # the nodes' once-per-kind warnings: counted below
    cases = [(type_name, keyed) for type_name in sorted(NODE_TYPES) for keyed in (False, True)]
    per_case = -(-args.frames // len(cases))
    reasons: collections.Counter = collections.Counter()
    kinds: collections.Counter = collections.Counter()
    rows = []
    started = time.perf_counter()
    for index, (type_name, keyed) in enumerate(cases):
        key = KEY if keyed else None
        seed = int(np.random.SeedSequence([args.seed, index]).generate_state(1)[0])
        node, clock = build_fuzzed(type_name, key)
        try:
            fuzzer = BusFuzzer(node, seed, key)
            case_start = time.perf_counter()
            report = fuzz_node(node, clock, fuzzer, per_case, watches=watches_for(type_name, node, fuzzer),
                               mutations_per_tick=SCHEDULE, stop_on_failure=False)
            seconds = time.perf_counter() - case_start
        finally:
            node.close()
        reasons.update(report.rejections)
        kinds.update(report.by_kind)
        rows.append({
            "node": type_name, "key": keyed, "seed": seed, "frames": report.frames,
            "accepted": report.received, "echoes": report.echoes, "rejections": report.rejections,
            "exceptions": report.exceptions, "violations": report.violations,
            "handler_errors": node.stats.handler_errors, "task_errors": node.stats.task_errors,
            "encode_errors": node.stats.encode_errors, "simulated_s": round(report.simulated, 2),
            "frames_per_s": round(report.frames / seconds), "first_failures": report.failures[:3],
        })
    wall = time.perf_counter() - started
    every_reason = sorted(reasons)
    print(f"{'node':<18} {'key':<4} {'seed':>10} {'frames':>8} {'accepted':>8} "
          + " ".join(f"{reason:>14}" for reason in every_reason) + f" {'exceptions':>10} {'violations':>10}")
    for row in rows:
        print(f"{row['node']:<18} {'yes' if row['key'] else 'no':<4} {row['seed']:>10} {row['frames']:>8} "
              f"{row['accepted']:>8} " + " ".join(f"{row['rejections'].get(reason, 0):>14}" for reason in every_reason)
              + f" {row['exceptions']:>10} {row['violations']:>10}")
        for failure in row["first_failures"]:
            print(f"    {failure}")
    frames = sum(row["frames"] for row in rows)
    exceptions = sum(row["exceptions"] for row in rows)
    violations = sum(row["violations"] for row in rows)
    print(f"\n{frames} frames in {wall:.1f} s ({frames / wall:,.0f} frames/s, generation and checks included); "
          f"accepted {sum(row['accepted'] for row in rows)}; rejected {sum(reasons.values())}: "
          + ", ".join(f"{reason} {count}" for reason, count in reasons.most_common()))
    print("frames by kind: " + ", ".join(f"{kind} {count}" for kind, count in kinds.most_common()))
    print(f"exceptions {exceptions} (must be 0), safety violations {violations}")
    print(json.dumps({
        "frames": frames, "seconds": round(wall, 1), "frames_per_s": round(frames / wall),
        "seed": args.seed, "exceptions": exceptions, "violations": violations,
        "rejections": dict(reasons.most_common()), "by_kind": dict(kinds.most_common()),
        "by_node": [{key: value for key, value in row.items() if key != "first_failures"} for row in rows],
    }))
    return 1 if exceptions or violations else 0


if __name__ == "__main__":
    sys.exit(main())
