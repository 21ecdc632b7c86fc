"""The estimator node on the bus, in lockstep with the plant: POSE follows the true pose."""
import math

import numpy as np
import pytest

from wheelchair_sim.nodes.pose_pairing import PosePairing
from wheelchair_sim.nodes.replay_node import read_frames
from wheelchair_sim.protocol import Receiver
from wheelchair_sim.protocol.messages import Health
from wheelchair_sim.runtime.lockstep import run_scenario
from wheelchair_sim.runtime.scenario import load_scenario, scenario_from_data

ESTIMATOR = 4


def poses_on_the_bus(log):
    """(time, x, y, θ) of every whole POSE the estimator put on the bus, as a receiver sees it."""
    clock = [0.0]
    receiver, pairing, poses = Receiver(lambda: clock[0]), PosePairing(), []
    for frame in read_frames(log, ["POSE", "POSE_HEADING"]):
        clock[0] = frame.timestamp
        result = receiver.receive(frame)
        if result.accepted and result.node_id == ESTIMATOR:
            pose = pairing.add(result)
            if pose is not None:
                poses.append((frame.timestamp, pose.x, pose.y, pose.theta))
    return np.array(poses)


def errors(result, poses):
    """Position and heading errors of the bus poses against the plant's ground truth."""
    truth = result.node("plant").truth
    times = np.array([s.truth.time for s in truth])
    position, heading = [], []
    for t, x, y, theta in poses:
        sample = truth[int(np.argmin(abs(times - t)))].truth
        if abs(sample.time - t) > 0.011:
            continue
        position.append(math.hypot(x - sample.x, y - sample.y))
        heading.append(math.remainder(theta - sample.theta, 2 * math.pi))
    return np.array(position), np.array(heading)


def path_length(result):
    truth = result.node("plant").truth
    return sum(math.dist((a.truth.x, a.truth.y), (b.truth.x, b.truth.y)) for a, b in zip(truth, truth[1:]))


@pytest.fixture(scope="module")
def with_fixes(tmp_path_factory):
    return run_scenario(load_scenario("estimator_drive"), tmp_path_factory.mktemp("fixes"))


def test_with_fixes_the_pose_on_the_bus_is_within_5_cm_and_1_degree_rms(with_fixes):
    poses = poses_on_the_bus(with_fixes.log_path)
    assert len(poses) > 900  # 50 Hz for 20 s
    position, heading = errors(with_fixes, poses)
    assert math.sqrt(np.mean(position ** 2)) < 0.05
    assert math.degrees(math.sqrt(np.mean(heading ** 2))) < 1.0
    assert with_fixes.node("estimator").filter.pose_fix["accepted"] > 30  # 2 Hz, 20 s


def test_without_fixes_the_drift_stays_under_two_percent_of_the_distance(tmp_path):
    loaded = load_scenario("estimator_drive")
    data = loaded.scenario.model_dump()
    data["nodes"][0]["params"] = {}  # no localisation source on the plant
    data["world"] = loaded.world.model_dump()
    result = run_scenario(scenario_from_data(data), tmp_path)
    position, _ = errors(result, poses_on_the_bus(result.log_path))
    distance = path_length(result)
    assert distance > 7.0
    assert position[-1] < 0.02 * distance and position.max() < 0.02 * distance
    assert result.node("estimator").filter.pose_fix["accepted"] == 0


def test_a_stale_odometry_link_shows_on_the_estimators_heartbeat(tmp_path):
    loaded = load_scenario("estimator_drive", duration=2.0)
    data = loaded.scenario.model_dump()
    data["world"] = loaded.world.model_dump()
    data["impairments"] = [{"sender": "plant", "message": "WHEEL_ODOM", "loss": 1.0}]
    result = run_scenario(scenario_from_data(data), tmp_path)
    estimator = result.node("estimator")
    assert any("stale: odometry" in event.text for event in estimator.stats.events)
    clock = [0.0]
    receiver = Receiver(lambda: clock[0])
    health = [receiver.receive(f).message.health for f in read_frames(result.log_path, ["HEARTBEAT"])
              if f.arbitration_id & 0x7F == ESTIMATOR]
    assert health[-1] is Health.WARNING
    poses = poses_on_the_bus(result.log_path)
    assert np.isfinite(poses).all() and len(poses) > 90  # it goes on publishing, coasting
