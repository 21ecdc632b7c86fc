"""Link impairments do what their configuration says, measured at the receiving end.

The runs here have no plant: a scripted joystick sends 100 frames a second to a manual drive,
so 10,000 frames take 100 simulated seconds and a second or two of computing.
"""
import math

import numpy as np
import pytest

from wheelchair_sim.config import ConfigError
from wheelchair_sim.protocol import Reason
from wheelchair_sim.runtime.lockstep import run_scenario
from wheelchair_sim.runtime.scenario import scenario_from_data

FRAMES = 10_000


def joystick_link(impairment: dict, seconds: float = FRAMES / 100, seed: int = 3, **protocol):
    """Run joystick → drive for ``seconds`` with ``impairment`` on the joystick's frames."""
    loaded = scenario_from_data({
        "seed": seed, "duration": seconds - 0.005,  # frames at 0, 0.01, ... seconds - 0.01
        "protocol": protocol or None,
        "nodes": [{"name": "drive", "type": "manual_drive", "node_id": 1},
                  {"name": "joystick", "type": "scripted_joystick", "node_id": 20,
                   "params": {"script": [{"t": 0.0, "forward": 300}]}}],
        "impairments": [{"sender": "joystick", "message": "JOYSTICK", **impairment}],
    })
    result = run_scenario(loaded)
    return result, result.node("drive").receiver.link(20, "JOYSTICK"), result.links["joystick/JOYSTICK"]


def measured_loss(monitor) -> float:
    """Loss as the receiver sees it: frames missing from counter gaps (and the resyncs after
    gaps too long to count) over all frames the sender numbered."""
    missing = monitor.lost + monitor.rejected[Reason.STALE]
    return missing / (monitor.received + missing)


def test_ten_percent_loss_over_ten_thousand_frames_measures_ten_percent(tmp_path):
    result, monitor, link = joystick_link({"loss": 0.10})
    assert link.counts.offered == FRAMES
    assert measured_loss(monitor) == pytest.approx(0.10, abs=0.02)
    assert link.counts.lost / FRAMES == pytest.approx(0.10, abs=0.02)


def test_latency_and_jitter_match_their_configuration():
    result, monitor, link = joystick_link({"latency": 0.020, "jitter": 0.004})
    delays = np.array(link.counts.delays)
    assert delays.mean() == pytest.approx(0.020, abs=0.0005)
    assert delays.std() == pytest.approx(0.004, rel=0.1)
    assert delays.min() >= 0
    # the receiver sees the jitter in the arrival gaps: a 10 ms period plus the difference of
    # two delays, whose mean absolute deviation is 2σ/√π (RFC 3550 smoothing, so ±25 %)
    assert monitor.jitter == pytest.approx(2 * 0.004 / math.sqrt(math.pi), rel=0.25)
    # nothing lost, nothing reordered (the last few frames may still be on their way)
    assert monitor.lost == 0 and not monitor.rejected and monitor.received >= FRAMES - 3


def test_burst_loss_is_a_gilbert_elliott_channel():
    result, monitor, link = joystick_link({"burst": {"p_enter": 0.01, "p_exit": 0.25}})
    share_bad = 0.01 / (0.01 + 0.25)
    assert link.counts.lost / FRAMES == pytest.approx(share_bad, rel=0.25)
    # bursts of 1/p_exit = 4 frames on average: most gaps are too long for the counter window
    assert monitor.rejected[Reason.STALE] + monitor.lost > 0
    assert monitor.max_gap >= 0.04


def test_corrupted_frames_are_rejected_by_the_receiver():
    result, monitor, link = joystick_link({"corruption": 0.05}, seconds=20)
    assert link.counts.corrupted == pytest.approx(0.05 * 2000, rel=0.3)
    assert monitor.rejected[Reason.BAD_CRC] == link.counts.corrupted  # a flipped bit never passes
    assert result.node("drive").stats.handler_errors == 0


def test_duplicated_frames_are_rejected_as_replays():
    result, monitor, link = joystick_link({"duplication": 0.05}, seconds=20)
    assert link.counts.duplicated == pytest.approx(0.05 * 2000, rel=0.3)
    assert monitor.rejected[Reason.REPLAYED] == link.counts.duplicated


def test_impairments_are_seeded():
    _, first, _ = joystick_link({"loss": 0.2, "jitter": 0.003, "latency": 0.01}, seconds=5, seed=8)
    _, again, _ = joystick_link({"loss": 0.2, "jitter": 0.003, "latency": 0.01}, seconds=5, seed=8)
    _, other, _ = joystick_link({"loss": 0.2, "jitter": 0.003, "latency": 0.01}, seconds=5, seed=9)
    assert first.summary() == again.summary() and first.summary() != other.summary()


def test_an_impairment_of_an_unknown_sender_is_refused():
    with pytest.raises(ConfigError, match="impairment sender 'radio' is not a node"):
        scenario_from_data({"duration": 1, "nodes": [{"name": "drive", "type": "manual_drive", "node_id": 1}],
                            "impairments": [{"sender": "radio", "loss": 0.5}]}, "s.yaml")


def test_a_loss_above_one_is_refused():
    with pytest.raises(ConfigError, match=r"s.yaml: impairments.0.loss: Input should be less than or equal to 1"):
        scenario_from_data({"duration": 1, "nodes": [{"name": "drive", "type": "manual_drive", "node_id": 1}],
                            "impairments": [{"sender": "drive", "loss": 1.5}]}, "s.yaml")


def test_an_impairment_acts_only_between_its_start_and_end():
    """A cable that dies at 1 s and comes back at 2 s: exactly the frames sent in between go."""
    result, monitor, link = joystick_link({"loss": 1.0, "start": 1.0, "end": 2.0}, seconds=3)
    assert link.counts.offered == 300
    assert link.counts.lost == 100
    assert monitor.max_gap == pytest.approx(1.01, abs=1e-6)  # the last frame before 1 s, the first at 2 s


def test_an_impairment_ending_before_it_starts_is_refused():
    with pytest.raises(ConfigError, match=r"impairments.0: .*end \(1.0 s\) must be after start \(2.0 s\)"):
        scenario_from_data({"duration": 3, "nodes": [{"name": "drive", "type": "manual_drive", "node_id": 1}],
                            "impairments": [{"sender": "drive", "loss": 1.0, "start": 2.0, "end": 1.0}]},
                           "s.yaml")
