"""Two processes on python-can's udp_multicast bus, for test_protocol_bus (run inside ``unshare -n``).

``pair``: make ``lo`` carry IPv4 multicast, start ``receive``, wait for it to say it is ready,
run ``send``, print the receiver's JSON report. The key comes from WHEELCHAIR_SIM_CAN_KEY.
"""
import json
import subprocess
import sys

from wheelchair_sim.protocol import Receiver, Transmitter, bus, secoc
from wheelchair_sim.protocol import messages as m

NAV, PLANT = 1, 3


def pair() -> int:
    for command in (["ip", "link", "set", "lo", "up"], ["ip", "link", "set", "lo", "multicast", "on"],
                    ["ip", "route", "add", "239.0.0.0/8", "dev", "lo"]):
        subprocess.run(command, check=True)
    receiver = subprocess.Popen([sys.executable, __file__, "receive"], stdout=subprocess.PIPE, text=True)
    if receiver.stdout.readline().strip() != "ready":
        return 3
    subprocess.run([sys.executable, __file__, "send"], check=True, timeout=60)
    report = receiver.stdout.read()
    receiver.wait(timeout=60)
    print(report, end="")
    return receiver.returncode


def send() -> None:
    key = secoc.load_key()
    with bus.open_bus("udp_multicast") as channel:
        nav = Transmitter(NAV, key=key, sends=("WHEEL_CMD",), freshness_start=1000)
        for frame in nav.sync_frames():
            channel.send(frame)
        captured = None
        for i in range(20):
            frame = nav.encode(m.WheelCommand(0.1 * i, -0.1 * i))
            captured = captured or frame
            channel.send(frame)
        channel.send(captured)  # a replay
        forged = Transmitter(NAV, key=secoc.SecretKey(bytes(32)), freshness_start=1020)
        channel.send(forged.encode(m.WheelCommand(16.0, 16.0)))  # right layout, wrong key
        plant = Transmitter(PLANT)
        for uptime in range(10):
            channel.send(plant.encode(m.Heartbeat(m.NodeType.PLANT, m.NodeState.OPERATIONAL, m.Health.OK, uptime)))
        channel.send(nav.encode(m.EmergencyStop(m.StopReason.TEST)))  # the end


def receive() -> int:
    clock_now = [0.0]
    receiver = Receiver(lambda: clock_now[0], key=secoc.load_key())
    with bus.open_bus("udp_multicast") as channel:
        print("ready", flush=True)
        commands = []
        while True:
            frame = channel.recv(timeout=30)
            if frame is None:
                return 4
            clock_now[0] += 0.01
            result = receiver.receive(frame)
            if result.accepted and isinstance(result.message, m.WheelCommand):
                commands.append(round(result.message.left, 3))
            if result.accepted and isinstance(result.message, m.EmergencyStop):
                break
    print(json.dumps({
        "commands": commands,
        "rejections": {reason.name: count for reason, count in receiver.rejections.items()},
        "heartbeats": receiver.link(PLANT, "HEARTBEAT").received,
        "wheel_cmd_lost": receiver.link(NAV, "WHEEL_CMD").lost,
    }))
    return 0


if __name__ == "__main__":
    role = sys.argv[1]
    sys.exit({"pair": pair, "send": lambda: send() or 0, "receive": receive}[role]())
