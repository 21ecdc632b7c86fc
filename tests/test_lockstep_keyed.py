"""`wheelchair-sim run` and `replay` with a configured key: SecOC on the bus, deterministic."""
import pytest

from wheelchair_sim.cli import main
from wheelchair_sim.nodes.replay_node import read_frames
from wheelchair_sim.protocol import Received, Receiver, Rejected, dbc, secoc

KEY_HEX = "5a" * 32
OTHER_KEY_HEX = "a5" * 32


@pytest.fixture
def keyed(monkeypatch):
    monkeypatch.delenv(secoc.KEY_FILE_ENV, raising=False)
    monkeypatch.setenv(secoc.KEY_ENV, KEY_HEX)
    return secoc.parse_key(KEY_HEX, "test")


def verdicts(log, key_hex):
    """What a receiver holding that key makes of each WHEEL_CMD and JOYSTICK frame of ``log``
    (fed the log's SECOC_SYNC frames too, in order)."""
    catalog = dbc.default_catalog()
    commands = {catalog.by_name[name].function_code for name in ("WHEEL_CMD", "JOYSTICK")}
    now = [0.0]
    receiver = Receiver(lambda: now[0], key=secoc.parse_key(key_hex, "test"))
    checked = []
    for frame in read_frames(log, ["SECOC_SYNC", "WHEEL_CMD", "JOYSTICK"]):
        now[0] = frame.timestamp
        result = receiver.receive(frame)
        if frame.arbitration_id >> dbc.FUNCTION_SHIFT in commands:
            checked.append(result)
    return checked


def test_a_keyed_run_authenticates_its_commands_drives_and_repeats(keyed, capsys, tmp_path):
    assert main(["run", "joystick_drive", "--out", str(tmp_path / "a"), "--quiet"]) == 0
    out = capsys.readouterr().out
    assert f"keyed: SecOC key {keyed.fingerprint} (fingerprint)" in out
    assert KEY_HEX not in out and KEY_HEX not in (tmp_path / "a" / "summary.json").read_text()
    assert "no contact" in out and "drove 5." in out  # down the hallway, as without a key
    log = tmp_path / "a" / "bus.log"
    syncs = read_frames(log, ["SECOC_SYNC"])
    assert {f.arbitration_id & dbc.NODE_MASK for f in syncs} == {1, 2, 3}  # every node syncs its ESTOP link
    good = [r for r in verdicts(log, KEY_HEX) if isinstance(r, Received)]
    forged = verdicts(log, OTHER_KEY_HEX)
    # 10 s of WHEEL_CMD and JOYSTICK at 100 Hz, every MAC right; a link's first frame may be
    # refused as "freshness unknown" if it wins the wire before its first SECOC_SYNC
    assert 1998 <= len(good) <= 2000
    assert forged and all(isinstance(r, Rejected) for r in forged)  # under another key: none
    assert main(["run", "joystick_drive", "--out", str(tmp_path / "b"), "--quiet"]) == 0
    assert (tmp_path / "b" / "bus.log").read_bytes() == log.read_bytes()


def test_a_keyed_log_replays_under_its_key(keyed, capsys, tmp_path):
    assert main(["run", "joystick_drive", "--out", str(tmp_path / "run"), "--duration", "3",
                 "--quiet"]) == 0
    capsys.readouterr()
    assert main(["replay", str(tmp_path / "run" / "bus.log"), "--only", "JOYSTICK", "--quiet"]) == 0
    out = capsys.readouterr().out
    assert "keyed: SecOC key" in out and "drive: sent" in out
    replayed = tmp_path / "run" / "replay" / "bus.log"
    assert [(f.arbitration_id, bytes(f.data)) for f in read_frames(replayed, ["JOYSTICK"])] == \
        [(f.arbitration_id, bytes(f.data)) for f in read_frames(tmp_path / "run" / "bus.log", ["JOYSTICK"])]
    assert "rejected 0" in out.split("drive: sent")[1].splitlines()[0]


def test_a_keyless_log_is_not_replayed_under_a_key(monkeypatch, capsys, tmp_path):
    monkeypatch.delenv(secoc.KEY_ENV, raising=False)
    monkeypatch.delenv(secoc.KEY_FILE_ENV, raising=False)
    assert main(["run", "joystick_drive", "--out", str(tmp_path / "run"), "--duration", "1",
                 "--quiet"]) == 0
    monkeypatch.setenv(secoc.KEY_ENV, KEY_HEX)
    assert main(["replay", str(tmp_path / "run" / "bus.log"), "--only", "JOYSTICK", "--quiet"]) == 2
    assert "no SECOC_SYNC from node(s) 2: the log was recorded without a key" in capsys.readouterr().err


def test_a_bad_key_stops_the_run_before_it_starts(monkeypatch, capsys, tmp_path):
    monkeypatch.delenv(secoc.KEY_FILE_ENV, raising=False)
    monkeypatch.setenv(secoc.KEY_ENV, "not hex")
    assert main(["run", "joystick_drive", "--out", str(tmp_path / "run"), "--quiet"]) == 2
    assert f"environment variable {secoc.KEY_ENV}: a key must be hexadecimal digits" \
        in capsys.readouterr().err
    assert not (tmp_path / "run").exists()
