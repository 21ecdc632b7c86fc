"""Maneuver recognition: a human driving a chair through analytic worlds, and what the DL guesses.

Each test drives a unicycle chair with the human's demand alone (the human-only path) at the
stick's 50 Hz and asks the recogniser every sample. The worlds are clearance functions written
out by hand: the distance from the chair's reference point to the nearest obstacle, less the
chair's radius ``CHAIR``, as the DL's inflated distance field gives it.
"""
import math

import numpy as np
import pytest

from wheelchair_sim.config import ConfigError
from wheelchair_sim.drive.profile import DriveProfile
from wheelchair_sim.navigation.recognition import Maneuver, ManeuverRecognizer, RecognitionConfig, ctrv_path
from wheelchair_sim.plant.world import Dock, Doorway

CHAIR = 0.4  # m, the chair's footprint radius with its margin
PERIOD = 0.02  # s between stick samples


def box(cx, cy, half_x, half_y):
    """Clearance to an axis-aligned box centred at (cx, cy)."""
    def clearance(x, y):
        dx, dy = np.abs(x - cx) - half_x, np.abs(y - cy) - half_y
        outside = np.hypot(np.maximum(dx, 0.0), np.maximum(dy, 0.0))
        return outside + np.minimum(np.maximum(dx, dy), 0.0) - CHAIR
    return clearance


def disc(cx, cy, radius):
    return lambda x, y: np.hypot(x - cx, y - cy) - radius - CHAIR


def union(*parts):
    return lambda x, y: np.minimum.reduce([part(x, y) for part in parts])


def open_floor(x, y):
    return np.full_like(x, 50.0)


def drive(recognizer, clearance, demand, duration, start=(0.0, 0.0, 0.0)):
    """(time, pose, recognition) at every stick sample of the human-only drive."""
    pose, seen = np.array(start, dtype=float), []
    for k in range(int(round(duration / PERIOD))):
        t = k * PERIOD
        v, omega = demand(t, pose)
        seen.append((t, pose.copy(), recognizer.update(t, pose, v, omega, clearance)))
        pose += PERIOD * np.array([v * math.cos(pose[2]), v * math.sin(pose[2]), omega])
    return seen


def changes(seen):
    reported = [r.maneuver for _, _, r in seen if r.maneuver is not None]
    return sum(a != b for a, b in zip(reported, reported[1:]))


def test_the_ctrv_path_is_the_arc_the_demand_drives():
    path = ctrv_path((1.0, 2.0, 0.0), 0.5, 0.5, math.pi, 0.01)  # radius 1 m, half a circle
    assert path[-1] == pytest.approx([1.0, 4.0, math.pi], abs=1e-9)
    assert np.hypot(path[:, 0] - 1.0, path[:, 1] - 3.0) == pytest.approx(np.ones(len(path)))
    straight = ctrv_path((0.0, 0.0, 0.3), 1.0, 0.0, 2.0, 0.5)
    assert straight[-1] == pytest.approx([2 * math.cos(0.3), 2 * math.sin(0.3), 0.3])


def test_straight_driving_in_the_open_is_free_driving_with_high_confidence():
    seen = drive(ManeuverRecognizer(), open_floor, lambda t, pose: (1.0, 0.0), 10.0)
    assert {r.maneuver for _, _, r in seen} == {Maneuver.FREE_DRIVE}
    assert seen[-1][2].confidence > 0.9


@pytest.mark.parametrize("obstacle_y, turn, side", [
    (-0.2, 0.0, Maneuver.AVOID_LEFT),  # more room left of an obstacle a little to the right
    (0.2, 0.0, Maneuver.AVOID_RIGHT),
    (0.0, 0.05, Maneuver.AVOID_LEFT),  # the room even: the human's slight turn (from 8 s) decides
    (0.0, -0.05, Maneuver.AVOID_RIGHT),
    (0.0, 0.0, Maneuver.AVOID_RIGHT),  # nothing tells the sides apart: keep right
    (-0.001, 0.0, Maneuver.AVOID_RIGHT),  # nor a millimetre more room on the left
])
def test_driving_at_an_obstacle_at_speed_is_avoiding_it_on_the_side_with_room(obstacle_y, turn, side):
    world = box(12.0, obstacle_y, 0.3, 0.3)  # the paper's obstacle
    seen = drive(ManeuverRecognizer(), world, lambda t, pose: (1.0, turn if t > 8.0 else 0.0), 10.5)
    last = seen[-1][2]
    assert last.maneuver == side and last.confidence > 0.6
    assert all(r.maneuver == Maneuver.FREE_DRIVE for t, _, r in seen if t < 6.0)  # 6 s out: free


def docking_human(target_x, cruise=0.8, slow_distance=1.5, creep=0.1):
    """The careful human: time to arrival held at about 2 s from ``slow_distance`` out."""
    def demand(t, pose):
        left = target_x - pose[0]
        return (0.0 if left < 0.05 else min(cruise, max(creep, cruise * left / slow_distance)), 0.0)
    return demand


def test_slowing_steadily_toward_a_table_is_approaching_it_not_avoiding_it():
    table = box(4.4, 0.0, 0.4, 0.6)
    place = Dock(type="dock", name="table_place", x=3.05, y=0.0, at="table")
    seen = drive(ManeuverRecognizer(targets=[place]), table, docking_human(3.05), 8.0)
    reported = [r.maneuver for _, _, r in seen]
    assert Maneuver.AVOID_LEFT not in reported and Maneuver.AVOID_RIGHT not in reported
    last = seen[-1][2]
    assert last.maneuver == Maneuver.APPROACH_OBSTACLE and last.confidence > 0.6
    assert last.features.dock == "table_place"


def test_slowing_toward_an_obstacle_with_no_target_marked_is_approaching_it_too():
    seen = drive(ManeuverRecognizer(), box(4.4, 0.0, 0.4, 0.6), docking_human(3.05), 8.0)
    assert seen[-1][2].maneuver == Maneuver.APPROACH_OBSTACLE
    assert not {Maneuver.AVOID_LEFT, Maneuver.AVOID_RIGHT} & {r.maneuver for _, _, r in seen}


def corridor(half_width=0.7):
    return lambda x, y: half_width - np.abs(y) - CHAIR


def test_a_wall_across_a_corridor_with_no_way_round_is_stop():
    world = union(corridor(), box(6.05, 0.0, 0.05, 0.8))
    seen = drive(ManeuverRecognizer(), world, lambda t, pose: (0.8, 0.0), 5.5)
    last = seen[-1][2]
    assert last.maneuver == Maneuver.STOP and last.confidence > 0.6
    assert math.isinf(last.features.room_left) and math.isinf(last.features.room_right)


def test_a_crate_against_one_wall_of_a_corridor_is_avoided_on_the_open_side():
    world = union(corridor(), box(5.0, -0.5, 0.3, 0.2))  # 0.4 m deep from the right wall
    seen = drive(ManeuverRecognizer(), world, lambda t, pose: (0.8, 0.0), 4.6)
    assert seen[-1][2].maneuver == Maneuver.AVOID_LEFT


def test_driving_toward_a_doorway_is_passing_the_door():
    jambs = union(box(5.0, -2.0, 0.05, 1.55), box(5.0, 2.0, 0.05, 1.55))  # 0.9 m opening
    door = Doorway(type="doorway", name="kitchen_door", x=5.0, y=0.0, theta=0.0, width=0.9)
    seen = drive(ManeuverRecognizer(targets=[door]), jambs, lambda t, pose: (0.8, 0.0), 5.0)
    last = seen[-1][2]
    assert last.maneuver == Maneuver.PASS_DOOR and last.confidence > 0.6
    assert last.features.doorway == "kitchen_door"


TREMOR_TURN = 100 / 1000 * DriveProfile().max_turn_rate  # ±100 thousandths of full-scale turn


def tremoring(t, pose):
    return 1.0, TREMOR_TURN * math.sin(2 * math.pi * 5.0 * t)


def posts_beside_the_way():
    """A minute's drive along a row of posts 0.75 m to either side of the line, every 6 m."""
    return union(*(disc(6.0 * k, 0.75 * (-1) ** k, 0.1) for k in range(1, 11)))


def test_a_tremoring_human_changes_maneuver_rarely_with_hysteresis():
    """Figures, 60 s at 1 m/s past ten posts the human does not steer round, a 5 Hz tremor of
    ±100 thousandths on the turn: with hysteresis the maneuver changes 3 times in the minute
    (the last posts, which the tremor's arcs do reach); without it (no margin, no dwell) 4 with
    the Bayesian recursion and 196 with none (each update's likelihood alone)."""
    without_hysteresis = {"switch_margin": 0.0, "dwell": 0.0}
    runs = {name: changes(drive(ManeuverRecognizer(settings), posts_beside_the_way(), tremoring, 60.0))
            for name, settings in (("hysteresis", {}), ("recursion only", without_hysteresis),
                                   ("neither", {**without_hysteresis, "evidence_time": 0.001}))}
    assert runs["hysteresis"] <= 3
    assert runs["recursion only"] >= runs["hysteresis"]
    assert runs["neither"] >= 100


def test_bad_settings_and_inputs_are_one_line_errors_naming_them():
    with pytest.raises(ConfigError, match="recognition: horizon: Input should be greater than 0"):
        ManeuverRecognizer({"horizon": -1})
    recognizer = ManeuverRecognizer()
    with pytest.raises(ConfigError, match="demand contains NaN"):
        recognizer.hear(0.0, float("nan"), 0.0)
    recognizer.hear(0.0, 1.0, 0.0)
    with pytest.raises(ConfigError, match="pose must be 3 numbers"):
        recognizer.recognise(0.0, (0.0, 0.0), open_floor)
    with pytest.raises(ConfigError, match="clearance"):
        recognizer.recognise(0.0, (0.0, 0.0, 0.0), lambda x, y: 1.0)
    assert isinstance(RecognitionConfig().dwell, float)
