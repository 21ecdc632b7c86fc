"""Bus profiles: shipped, validated, opened through python-can with its own conventions; frames
cross a virtual bus, and two processes talk over udp_multicast in a network namespace of their own."""
import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from wheelchair_sim.config import ConfigError
from wheelchair_sim.protocol import Receiver, Transmitter, bus
from wheelchair_sim.protocol import messages as m
from protocol_support import ManualClock

CAN_VARIABLES = ("CAN_INTERFACE", "CAN_CHANNEL", "CAN_BITRATE", "CAN_CONFIG")


@pytest.fixture(autouse=True)
def clean_can_environment(monkeypatch, tmp_path):
    for name in CAN_VARIABLES:
        monkeypatch.delenv(name, raising=False)
    monkeypatch.setenv("HOME", str(tmp_path))  # no ~/.canrc of the user's


def test_the_shipped_profiles_cover_the_buses_the_issue_names():
    assert {"virtual", "udp_multicast", "vcan0", "can0", "pcan"} <= set(bus.profile_names())
    expected = {"virtual": ("virtual", "wheelchair"), "udp_multicast": ("udp_multicast", "239.74.163.2"),
                "vcan0": ("socketcan", "vcan0"), "can0": ("socketcan", "can0"), "pcan": ("pcan", "PCAN_USBBUS1")}
    for name, (interface, channel) in expected.items():
        profile = bus.load_profile(name)
        assert (profile.interface, profile.channel, profile.bitrate) == (interface, channel, 500_000)
    assert "txqueuelen 1000" in bus.load_profile("vcan0").description


@pytest.mark.parametrize("text, complaint", [
    ("interface: sockectan\nchannel: vcan0\n", r"interface: .*unknown python-can interface 'sockectan'"),
    ("interface: socketcan\nbitrate: 5\n", r"bitrate: Input should be greater than or equal to 10000"),
    ("interface: socketcan\nchanel: vcan0\n", r"chanel: Extra inputs are not permitted"),
    ("interface: virtual\noptions: {fd: true}\n", r"options: .*classic 8-byte frames"),
    ("interface: virtual\noptions: {channel: x}\n", r"options: .*top level"),
])
def test_a_bad_profile_is_refused_naming_file_field_and_reason(tmp_path, text, complaint):
    path = tmp_path / "mine.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError, match=complaint) as raised:
        bus.load_profile(path)
    assert str(path) in str(raised.value)


def test_an_unknown_profile_name_lists_the_shipped_ones():
    with pytest.raises(ConfigError, match="no bus profile 'vcan9'.*can0.*virtual"):
        bus.load_profile("vcan9")


def test_a_profile_is_handed_to_python_can_as_keyword_arguments():
    assert bus.resolve("udp_multicast") == {"interface": "udp_multicast", "channel": "239.74.163.2",
                                            "bitrate": 500_000, "receive_own_messages": False,
                                            "port": 43113, "hop_limit": 1, "fd": False}


def test_python_cans_environment_variables_win_over_the_profile(monkeypatch):
    monkeypatch.setenv("CAN_INTERFACE", "socketcan")
    monkeypatch.setenv("CAN_CHANNEL", "can0")
    monkeypatch.setenv("CAN_BITRATE", "125000")
    resolved = bus.resolve("udp_multicast")
    assert resolved["interface"] == "socketcan" and resolved["channel"] == "can0" and resolved["bitrate"] == 125_000
    assert "hop_limit" not in resolved and "port" not in resolved  # those were udp_multicast's


def test_can_config_json_and_a_channel_alone_are_honoured(monkeypatch):
    monkeypatch.setenv("CAN_CHANNEL", "vcan1")
    assert bus.resolve("vcan0")["channel"] == "vcan1" and bus.resolve("vcan0")["interface"] == "socketcan"
    monkeypatch.delenv("CAN_CHANNEL")
    monkeypatch.setenv("CAN_CONFIG", json.dumps({"interface": "pcan", "channel": "PCAN_USBBUS2"}))
    resolved = bus.resolve("virtual")
    assert (resolved["interface"], resolved["channel"]) == ("pcan", "PCAN_USBBUS2")


def test_without_a_profile_python_cans_config_file_is_used_and_else_the_virtual_profile(tmp_path):
    assert bus.resolve(None)["interface"] == "virtual"
    (Path(tmp_path) / ".canrc").write_text("[default]\ninterface = socketcan\nchannel = vcan3\n")
    resolved = bus.resolve(None)
    assert (resolved["interface"], resolved["channel"]) == ("socketcan", "vcan3")


def test_frames_cross_a_virtual_bus_between_two_nodes():
    with bus.open_bus("virtual", channel="test-cross") as plant_side, \
            bus.open_bus("virtual", channel="test-cross") as navigation_side:
        sender = Transmitter(1)
        commands = [m.WheelCommand(0.5 * i, -0.5 * i) for i in range(5)]
        for command in commands:
            navigation_side.send(sender.encode(command))
        receiver = Receiver(ManualClock())
        got = [receiver.receive(plant_side.recv(timeout=2.0)) for _ in commands]
    assert [result.message for result in got] == commands
    assert receiver.link(1, "WHEEL_CMD").received == 5 and receiver.link(1, "WHEEL_CMD").lost == 0


def test_a_bus_that_is_not_there_is_reported_with_how_to_bring_it_up():
    with pytest.raises(bus.BusError, match=r"'socketcan' channel 'vcan-absent'.*ip link add dev vcan-absent type vcan"):
        bus.open_bus("vcan0", channel="vcan-absent")


def namespace_available() -> bool:
    if shutil.which("unshare") is None or shutil.which("ip") is None:
        return False
    return subprocess.run(["unshare", "-n", "true"], capture_output=True).returncode == 0


@pytest.mark.skipif(not namespace_available(), reason="needs unshare -n (root or user namespaces) and ip")
def test_two_processes_exchange_frames_over_udp_multicast_in_their_own_network_namespace():
    peer = Path(__file__).with_name("protocol_udp_peer.py")
    env = {"PATH": "/usr/sbin:/usr/bin:/sbin:/bin", "WHEELCHAIR_SIM_CAN_KEY": "5e" * 32,
           "PYTHONPATH": str(Path(__file__).parent)}
    done = subprocess.run(["unshare", "-n", sys.executable, str(peer), "pair"], capture_output=True, text=True,
                          env=env, timeout=120)
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)
    assert report["commands"] == [round(0.1 * i, 3) for i in range(20)]
    # The replayed first frame is rebuilt to a newer freshness than it was sent with, so its MAC
    # fails, as the forgery's does (docs/protocol.md, "BAD_MAC").
    assert report["rejections"] == {"BAD_MAC": 2}
    assert report["heartbeats"] == 10 and report["wheel_cmd_lost"] == 0
