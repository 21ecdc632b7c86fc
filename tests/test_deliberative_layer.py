"""The deliberative layer on the bus (lockstep, the whole stack, shared mode unless said): it
reads the human's stick and the map, recognises the maneuver, lays the way round, hands its
confidence down as R_a, and stops the chair short of what it cannot get round.

Figures the closing note quotes come from these runs (``docs/deliberative.md``)."""
import numpy as np
import pytest

from wheelchair_sim.config import ConfigError
from wheelchair_sim.navigation.recognition import Maneuver
from wheelchair_sim.protocol.messages import Failsafe, FailsafeCause
from wheelchair_sim.protocol.messages import Maneuver as StatusManeuver
from wheelchair_sim.runtime.lockstep import run_scenario
from wheelchair_sim.runtime.metrics import measure
from wheelchair_sim.runtime.scenario import load_scenario, scenario_from_data, scenario_path
from navigation_support import closed_loop, decoded, truth

STRAIGHT = [{"t": 0.0, "forward": 0}, {"t": 1.0, "forward": 479}, {"t": 27.0, "forward": 0}]  # 0.8 m/s


def box(name, x, y, sx=0.6, sy=0.6):
    return {"type": "box", "name": name, "x": x, "y": y, "size": [sx, sy, 0.8]}


def wall(name, start, end):
    return {"type": "wall", "name": name, "start": start, "end": end, "thickness": 0.1, "height": 1.0}


def drive(obstacles, navigation=None, script=STRAIGHT, seconds=30.0, targets=(), out=None):
    params = {"mode": "shared", "goal": [20, 0], **(navigation or {})}
    return closed_loop(params, script, seconds, world={"obstacles": obstacles, "targets": list(targets)},
                       out=out)


def detours(result):
    return result.node("navigation").deliberative.detours


@pytest.fixture(scope="module")
def paper():
    return {mode: run_scenario(load_scenario("paper_obstacle", (f"navigation.mode={mode}",)))
            for mode in ("shared", "manual")}


def test_the_paper_scenario_has_no_way_points_and_is_avoided(paper):
    result = paper["shared"]
    assert result.node("navigation").config.waypoints == ()
    report = measure(result)
    assert report.contact.collisions == 0 and report.contact.min_clearance_m >= 0.2
    assert report.goal.time_to_goal_s is not None  # B reached
    (laid, maneuver, detour), = detours(result)
    assert maneuver in (Maneuver.AVOID_LEFT, Maneuver.AVOID_RIGHT)
    track = truth(result)
    # back on the human's line (y = 0) once the detour has rejoined it
    assert np.max(np.abs(track[track[:, 1] > detour.path.waypoints[-1][0], 2])) < 0.15


def test_in_manual_mode_the_chair_hits_the_obstacle_as_the_human_alone_would(paper):
    report = measure(paper["manual"])
    assert report.contact.collided_with == ("obstacle",)
    assert report.deviations.from_human_m < 0.05
    assert detours(paper["manual"]) == []


def test_status_carries_the_recognised_maneuver_and_the_confidence(paper, tmp_path):
    result = drive([box("obstacle", 12, 0)], out=tmp_path)
    status = [m for t, m in decoded(result.log_path, "STATUS") if 14.0 <= t <= 16.0]
    assert status and all(m.maneuver in (StatusManeuver.AVOID_LEFT, StatusManeuver.AVOID_RIGHT) for m in status)
    assert all(m.confidence > 0.9 for m in status)
    assert all(m.r_a < 0.1 for m in status)  # high confidence: a light penalty on the ANM
    early = [m for t, m in decoded(result.log_path, "STATUS") if 2.0 <= t <= 6.0]
    assert all(m.maneuver is StatusManeuver.FREE_DRIVE for m in early)


@pytest.mark.parametrize("offset", [-0.6, -0.3, 0.3, 0.6])
def test_an_obstacle_moved_off_the_line_is_avoided_on_the_side_with_more_room(offset):
    result = drive([box("obstacle", 12, offset)])
    report = measure(result)
    assert report.contact.collisions == 0 and report.contact.min_clearance_m >= 0.2
    (_, maneuver, _), = detours(result)
    assert maneuver is (Maneuver.AVOID_LEFT if offset < 0 else Maneuver.AVOID_RIGHT)


def test_a_human_who_steers_takes_the_chair_back_from_a_detour_and_the_guard_stays():
    # the layer goes right; from 14 s the human steers left hard for 2 s
    script = [{"t": 0.0, "forward": 0}, {"t": 1.0, "forward": 479},
              {"t": 14.0, "forward": 479, "turn": 400}, {"t": 16.0, "forward": 479}, {"t": 27.0, "forward": 0}]
    result = drive([box("obstacle", 12, 0)], script=script)
    dl = result.node("navigation").deliberative
    assert dl.overrides == 1 and dl.detour is None
    assert any("the human steers" in e.text for e in result.node("navigation").stats.events)
    assert measure(result).contact.collisions == 0


def test_two_staggered_obstacles_are_passed_in_one_detour():
    result = drive([box("first", 10, 0.3), box("second", 14.5, -0.3)])
    report = measure(result)
    assert report.contact.collisions == 0 and report.contact.min_clearance_m >= 0.2
    assert len(detours(result)) == 1


def test_way_points_through_the_obstacle_are_a_hint_the_layer_detours_from():
    result = drive([box("obstacle", 12, 0)], navigation={"waypoints": [[0, 0], [10, 0], [20, 0]]})
    report = measure(result)
    assert report.contact.collisions == 0 and report.contact.min_clearance_m >= 0.2
    assert report.goal.time_to_goal_s is not None
    assert len(detours(result)) == 1


def test_free_driving_leaves_the_chair_where_the_human_alone_would_go():
    script = [{"t": 0.0, "forward": 0}, {"t": 1.0, "forward": 500}, {"t": 4.0, "forward": 500, "turn": 300},
              {"t": 7.0, "forward": 600, "turn": -200}, {"t": 11.0, "forward": 400}, {"t": 14.0, "forward": 0}]
    result = drive([box("far", 3, 8)], navigation={"goal": None}, script=script, seconds=16.0)
    report = measure(result)
    # steering included: the tracker's lag through his turns (5.0 cm; 4.8 cm with twice the
    # lateral gain, which weaves in clutter: docs/navigator.md)
    assert report.deviations.from_human_m < 0.06
    assert detours(result) == [] and result.node("navigation").guard_cuts == 0


DEAD_END = [wall("left", [-1, 1.2], [12, 1.2]), wall("right", [-1, -1.2], [12, -1.2]),
            wall("end", [9, -1.25], [9, 1.25])]


def test_a_wall_across_the_corridor_stops_the_chair_short_of_it():
    result = drive(DEAD_END, navigation={"goal": None})
    report = measure(result)
    assert report.contact.collisions == 0 and report.contact.min_clearance_m >= 0.2
    track = truth(result)
    assert abs(track[-1, 4]) < 0.01  # standing, the stick still pushed
    assert result.node("navigation").deliberative.recognizer.current is Maneuver.STOP


def test_stopped_short_of_the_wall_the_human_can_back_away():
    script = [{"t": 0.0, "forward": 0}, {"t": 1.0, "forward": 479}, {"t": 16.0, "forward": 0},
              {"t": 17.0, "forward": -400}, {"t": 20.0, "forward": 0}]
    result = drive(DEAD_END, navigation={"goal": None}, script=script, seconds=22.0)
    track = truth(result)
    stood = track[np.searchsorted(track[:, 0], 16.0), 1]
    assert stood > 7.0 and track[-1, 1] < stood - 0.5  # the guard never holds a chair backing off


DOOR = {"type": "doorway", "name": "door", "x": 6.0, "y": 0.0, "theta": 0.0, "width": 0.9}
DOOR_WALLS = [wall("left", [-1, 2], [12, 2]), wall("right", [-1, -2], [12, -2]),
              wall("door_left", [6, 0.45], [6, 2.05]), wall("door_right", [6, -2.05], [6, -0.45])]
TO_THE_DOOR = [{"t": 0.0, "forward": 0}, {"t": 1.0, "forward": 479}, {"t": 14.0, "forward": 0}]


def test_a_doorway_of_0_9_m_is_passed_through_its_middle():
    # the chair is 0.65 m wide: 12.5 cm each side; a finer grid and footprint cover it
    fine = {"discs": 7, "resolution": 0.025}
    result = drive(DOOR_WALLS, navigation={"goal": [10, 0], "deliberative": fine}, script=TO_THE_DOOR,
                   seconds=18.0, targets=[DOOR])
    report = measure(result)
    assert report.contact.collisions == 0 and report.goal.time_to_goal_s is not None
    assert [m for _, m, _ in detours(result)] == [Maneuver.PASS_DOOR]


def test_a_doorway_too_narrow_for_the_settings_stops_the_chair_and_says_why():
    result = drive(DOOR_WALLS, navigation={"goal": [10, 0]}, script=TO_THE_DOOR, seconds=18.0, targets=[DOOR])
    report = measure(result)
    assert report.contact.collisions == 0 and report.goal.time_to_goal_s is None
    failures = result.node("navigation").deliberative.plan_failures
    assert failures and "doorway door" in failures[0][1]


def test_a_crate_against_one_wall_of_a_1_4_m_corridor_is_passed():
    corridor = [wall("left", [-1, 0.75], [14, 0.75]), wall("right", [-1, -0.75], [14, -0.75]),
                box("crate", 7, -0.5, 0.6, 0.4)]
    narrow = {"discs": 7, "resolution": 0.025, "margin": 0.1, "guard_margin": 0.08}
    result = drive(corridor, navigation={"goal": [12, 0], "deliberative": narrow}, seconds=20.0,
                   script=[{"t": 0.0, "forward": 0}, {"t": 1.0, "forward": 479}, {"t": 16.0, "forward": 0}])
    report = measure(result)
    assert report.contact.collisions == 0 and report.goal.time_to_goal_s is not None
    assert [m for _, m, _ in detours(result)] == [Maneuver.AVOID_LEFT]


def docking_run(mode):
    data = {"seed": 1, "duration": 15.0, "world": "worlds/dining_room.yaml", "nodes": [
        {"name": "plant", "type": "plant", "node_id": 3,
         "params": {"localization": {"rate_hz": 20.0, "position_sigma": 0.01, "heading_sigma": 0.005}}},
        {"name": "estimator", "type": "estimator", "node_id": 4},
        {"name": "navigation", "type": "navigation", "node_id": 1, "params": {"mode": mode}},
        {"name": "human", "type": "human", "node_id": 2, "params": {
            "pose_node_id": 4, "model": {"type": "docking", "waypoints": [[1.5, 0.0]], "target": [3.05, 0.0]}}}]}
    return run_scenario(scenario_from_data(data, str(scenario_path("docking"))))  # worlds/ beside it


def test_a_careful_human_docks_at_the_table_and_no_avoidance_is_forced():
    result = docking_run("shared")
    report = measure(result)
    assert report.contact.collisions == 0 and report.contact.min_clearance_m <= 0.3
    dl = result.node("navigation").deliberative
    assert dl.detours == [] and dl.plan_failures == []  # not even tried
    notes = [e.text for e in result.node("navigation").stats.events]
    assert any("APPROACH_OBSTACLE" in text for text in notes)


def tremor_run(recognition):
    data = {"seed": 1, "duration": 60.0, "world": {"obstacles": [box("obstacle", 12, 0)]}, "nodes": [
        {"name": "plant", "type": "plant", "node_id": 3,
         "params": {"localization": {"rate_hz": 2.0, "position_sigma": 0.02, "heading_sigma": 0.01}}},
        {"name": "estimator", "type": "estimator", "node_id": 4},
        {"name": "navigation", "type": "navigation", "node_id": 1,
         "params": {"mode": "shared", "deliberative": {"recognition": recognition}}},
        {"name": "human", "type": "human", "node_id": 2, "params": {
            "model": {"type": "timetable", "script": [
                {"t": 0, "forward": 0}, {"t": 1, "forward": 479}, {"t": 27, "forward": 300, "turn": 400},
                {"t": 35, "forward": 400}, {"t": 58, "forward": 0}]},
            "layers": [{"type": "tremor", "amplitude": 50, "frequency": 6.0}]}}]}
    return run_scenario(scenario_from_data(data))


def test_under_a_tremor_the_maneuver_changes_seldom():
    far = {"horizon": 6.0, "threat_time": 4.5, "threat_spread": 0.75}  # the layer's defaults
    steady = tremor_run(far)
    jittery = tremor_run({**far, "switch_margin": 0.0, "dwell": 0.0, "evidence_time": 0.01})
    assert measure(steady).contact.collisions == 0
    # per minute (the runs last one): the layer's recognizer, against one that neither filters
    # the evidence nor holds its report
    assert steady.node("navigation").deliberative.maneuver_changes <= 3
    assert jittery.node("navigation").deliberative.maneuver_changes >= 2 * max(
        1, steady.node("navigation").deliberative.maneuver_changes)


ENCLOSED_GOAL = [wall("a", [18, -1], [22, -1]), wall("b", [18, 1], [22, 1]),
                 wall("c", [18, -1.05], [18, 1.05]), wall("d", [22, -1.05], [22, 1.05])]


@pytest.mark.parametrize("case, obstacles, navigation, says", [
    ("start in an obstacle", [], {"deliberative": {"stale": [box("cupboard", 0.3, 0.0, 1.0, 1.0)]}}, "inside an obstacle"),
    ("goal in an obstacle", [box("obstacle", 20, 0)], {}, "is inside an obstacle"),
    ("unreachable goal", ENCLOSED_GOAL, {}, "no path from"),
])
def test_no_way_for_the_chair_is_said_on_status_and_the_chair_stands(case, obstacles, navigation, says, tmp_path):
    result = drive(obstacles, navigation=navigation, seconds=6.0, out=tmp_path)
    node = result.node("navigation")
    assert says in node.deliberative.problem
    assert any(says in e.text for e in node.stats.events)  # in the run's output
    status = [m for t, m in decoded(result.log_path, "STATUS") if t > 2.0]
    assert status and all(m.failsafe_cause is FailsafeCause.NO_PATH and m.failsafe is Failsafe.STOPPED
                          for m in status)
    track = truth(result)
    assert np.max(np.hypot(track[:, 1] - track[0, 1], track[:, 2] - track[0, 2])) < 0.01
    assert node.summary()["deliberative"]["problem"] == node.deliberative.problem


def test_in_manual_mode_no_way_to_the_goal_does_not_hold_the_human():
    result = drive(ENCLOSED_GOAL, navigation={"mode": "manual"}, seconds=6.0)
    assert "no path from" in result.node("navigation").deliberative.problem
    assert truth(result)[-1, 1] > 2.0  # the human drives


def test_a_start_inside_an_obstacle_of_the_world_is_refused_naming_it():
    with pytest.raises(ConfigError, match="inside obstacle 'cupboard'"):
        drive([box("cupboard", 0.3, 0.0, 1.0, 1.0)], seconds=1.0)


# --- the layer's own checks -----------------------------------------------------------------

def layer(obstacles=(), **settings):
    from wheelchair_sim import config
    from wheelchair_sim.navigation.deliberative import DeliberativeConfig, DeliberativeLayer
    from wheelchair_sim.plant.chair import ChairSpec, DriveGeometry
    from wheelchair_sim.plant.world import World
    world = config.validate(World, {"obstacles": list(obstacles)}, "world")
    return DeliberativeLayer(world, DriveGeometry.of(ChairSpec()), config.validate(
        DeliberativeConfig, settings, "deliberative"), goal=(20.0, 0.0))


def test_the_guard_cuts_a_plan_into_an_obstacle_and_never_one_away_from_it():
    dl = layer([box("obstacle", 3.0, 0.0)])
    toward = np.column_stack([np.linspace(0.5, 2.5, 11), np.zeros(11), np.zeros(11)])
    cut, halt = dl.plan_guard.cut(toward, 0.2)
    assert halt is not None and halt[0] < 2.5
    assert np.all(cut[:, 0] <= halt[0] + 1e-12)
    away = toward[::-1] - [0.4, 0.0, 0.0]  # the same stages, driven backwards from near the box
    kept, none = dl.plan_guard.cut(away, 0.2)
    assert none is None and np.array_equal(kept, away)
    assert dl.plan_guard.cut(toward, None) == (toward, None)  # manual mode: no guard


@pytest.mark.parametrize("settings, field", [
    ({"dock_margin": 0.3}, "dock_margin"), ({"door_margin": 0.5}, "door_margin"),
    ({"obstacles": "sensors"}, "obstacles"), ({"margin": -0.1}, "margin"),
    ({"resolution": 0.0}, "resolution"), ({"confidence": {"no_confidence": 0.001}}, "full_confidence"),
])
def test_a_bad_setting_is_refused_naming_it(settings, field):
    with pytest.raises(ConfigError, match=field):
        layer(**settings)


def test_a_pose_that_is_not_finite_is_refused():
    dl = layer()
    dl.hear(0.0, 0.5, 0.0)
    with pytest.raises(ConfigError, match="pose"):
        dl.update(0.1, [0.0, float("nan"), 0.0])
