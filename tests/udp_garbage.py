"""Garbage on python-can's udp_multicast bus: ``RATE`` random datagrams a second for ``SECONDS``
to the group and port of ``configs/bus/udp_multicast.yaml``, as another program on the group
would send them. Seeded; prints how many it sent as JSON. Run it in the test's own network
namespace (tests/launch_in_namespace.sh), never on a shared network.

    python tests/udp_garbage.py RATE SECONDS [SEED]

SECONDS may be ``inf``: then it sends until SIGTERM, and prints its count then.
"""
import json
import random
import signal
import socket
import sys
import time

from wheelchair_sim.protocol.bus import load_profile


class Stopped(Exception):
    pass


def stop(*_signal) -> None:
    raise Stopped


def main(rate: float, seconds: float, seed: int = 0) -> int:
    signal.signal(signal.SIGTERM, stop)
    profile = load_profile("udp_multicast")
    group, port = profile.channel, int(profile.options["port"])
    noise = random.Random(seed)
    sender = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sender.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_TTL, 1)
    sent, start = 0, time.monotonic()
    try:
        while (elapsed := time.monotonic() - start) < seconds:
            due = int(elapsed * rate) + 1 - sent  # datagrams behind the schedule, in bursts
            for _ in range(due):
                sender.sendto(noise.randbytes(noise.randrange(1, 96)), (group, port))
                sent += 1
            time.sleep(1.0 / rate)  # pacing a sender, not synchronising a test
    except Stopped:
        pass
    print(json.dumps({"sent": sent, "seconds": round(time.monotonic() - start, 3)}), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(float(sys.argv[1]), float(sys.argv[2]), *(int(a) for a in sys.argv[3:4])))
