"""The BARN benchmark (``benchmarks/barn.py``, ``benchmarks/barn_world.py``): the worlds in the
chair's frame, the scenario each becomes, the summary's arithmetic and the options. Cheap: no
run is simulated."""
from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

BENCHMARKS = Path(__file__).resolve().parent.parent / "benchmarks"
sys.path.insert(0, str(BENCHMARKS))

import barn  # noqa: E402
from barn_world import barn_goal, barn_indices, barn_world, optimal_path_length  # noqa: E402

from wheelchair_sim.drive.profile import DriveProfile, stick_to_velocity  # noqa: E402
from wheelchair_sim.runtime.scenario import load_scenario, scenario_from_data  # noqa: E402

DATA = json.loads((BENCHMARKS / "barn" / "barn_worlds.json").read_text())


# -- the worlds in the chair's frame ------------------------------------------------------------

def test_250_worlds_none_a_multiple_of_6():
    indices = barn_indices()
    assert len(indices) == 250 and indices[0] == 1 and indices[-1] == 299
    assert all(index % 6 for index in indices)


def test_a_known_cell_becomes_a_post_where_the_readme_says():
    # cell [0, 0]: BARN (-0.075, 0.075) -> (2·(0.075 - 3), -2·(-0.075 + 2.25)) = (-5.85, -4.35)
    posts = {post["name"]: post for post in barn_world(1, 2.0)["obstacles"]}
    assert (posts["post_0_0"]["x"], posts["post_0_0"]["y"]) == pytest.approx((-5.85, -4.35))
    assert posts["post_0_0"]["radius"] == pytest.approx(0.15)
    # and any cell [col, row] at scale 1.5: x = 1.5·(0.075 + 0.15·row − 3), y = 1.5·(0.075 + 0.15·col − 2.25)
    col, row = DATA["worlds"]["1"]["occupied"][-1]
    post = {p["name"]: p for p in barn_world(1, 1.5)["obstacles"]}[f"post_{col}_{row}"]
    assert post["x"] == pytest.approx(1.5 * (0.075 + 0.15 * row - 3))
    assert post["y"] == pytest.approx(1.5 * (0.075 + 0.15 * col - 2.25))
    assert post["radius"] == pytest.approx(0.1125)


def test_the_goal_is_ten_times_the_scale_ahead():
    assert barn_goal(2.0) == pytest.approx((20.0, 0.0))
    assert barn_goal(1.5) == pytest.approx((15.0, 0.0))
    assert barn.scenario_document(7, 1.5)["nodes"][2]["params"]["goal"] == [15.0, 0.0]


@pytest.mark.parametrize("index", [1, 2, 143, 299])
def test_one_post_per_occupied_cell_none_at_the_start_or_goal(index):
    posts = barn_world(index, 2.0)["obstacles"]
    assert len(posts) == len(DATA["worlds"][str(index)]["occupied"]) > 0
    assert len({p["name"] for p in posts}) == len(posts)
    for point in ((0.0, 0.0), barn_goal(2.0)):  # the chair (0.65 m wide) fits at both
        assert min(math.dist(point, (p["x"], p["y"])) - p["radius"] for p in posts) > 0.5


def test_the_reference_path_is_plausible():
    for index in barn_indices():
        length = optimal_path_length(index, 2.0)
        assert 20.0 <= length < 40.0, index  # at least the straight 20 m, not a maze
        assert optimal_path_length(index, 1.5) == pytest.approx(0.75 * length)


# -- the scenario ---------------------------------------------------------------------------------

def test_the_human_pushes_at_0_8_m_s_of_the_profile_s_top_speed():
    assert stick_to_velocity(barn.HUMAN_FORWARD, 0, DriveProfile())[0] == pytest.approx(barn.HUMAN_SPEED, abs=0.001)
    assert DriveProfile().max_forward_speed == barn.TOP_SPEED


def test_the_scenario_validates_and_is_what_the_benchmark_says(tmp_path):
    path = barn.write_scenarios(tmp_path, [3], 2.0, seed=5)[3]
    loaded = load_scenario(path)  # as a sweep's worker loads it
    scenario = loaded.scenario
    assert scenario.seed == 5 and scenario.duration == pytest.approx(101.0)
    assert len(loaded.world.obstacles) == len(DATA["worlds"]["3"]["occupied"])
    assert loaded.world.start.x == 0 and loaded.world.start.theta == 0
    navigation = loaded.params["navigation"]
    assert navigation.mode == "shared" and navigation.destination == pytest.approx((20.0, 0.0))
    assert navigation.joystick_node_id == 2  # obeys the scripted human
    plant = loaded.params["plant"]
    assert plant.localization.rate_hz == 2.0
    script = loaded.params["joystick"].script
    assert [(row.t, row.forward, row.turn) for row in script] == [(0.0, 0, 0), (1.0, 479, 0)]
    criteria = {c.criterion: c for c in scenario.criteria}
    assert set(criteria) == {"no_collision", "goal"}
    assert criteria["goal"].tolerance == pytest.approx(2.0) and criteria["goal"].within == pytest.approx(101.0)
    small = scenario_from_data(barn.scenario_document(3, 1.5))
    assert small.scenario.duration == pytest.approx(76.0)
    assert {c.criterion: c for c in small.scenario.criteria}["goal"].tolerance == pytest.approx(1.5)


# -- the summary ----------------------------------------------------------------------------------

def row(world, collisions=0, goal_time=None, error=None, within=101.0):
    ok = goal_time is not None and goal_time <= within
    return {"run_id": barn.run_id(world), "seed": 1, "collisions": collisions,
            "collided_with": "post_3_40" if collisions else "", "goal.ok": ok,
            "goal.actual": str({"time_s": goal_time}), "final_x": 19.0, "final_y": 0.2,
            "path_length_m": 20.5, "min_clearance_m": 0.3, "error": error, "wall_time_s": 10.0}


def test_the_score_is_barns():
    t_opt = optimal_path_length(1, 2.0) / 0.8
    fast, slow = row(1, goal_time=1.0 + 1.5 * t_opt), row(1, goal_time=1.0 + 3 * t_opt)
    assert barn.score(fast, t_opt) == pytest.approx(0.5)  # T clipped up to 2·T_opt
    assert barn.score(slow, t_opt) == pytest.approx(1 / 3)  # T from the push (t = 1 s)
    assert barn.score(row(1, goal_time=1.0 + 9 * t_opt, within=1e9), t_opt) == pytest.approx(1 / 8)
    assert barn.score(row(1, collisions=1, goal_time=1.0 + 3 * t_opt), t_opt) == 0.0
    assert barn.score(row(1), t_opt) == 0.0


def test_the_rates_and_the_failed_worlds():
    t_opt = optimal_path_length(2, 2.0) / 0.8
    rows = [row(1, goal_time=1.0 + 3 * optimal_path_length(1, 2.0) / 0.8),
            row(2, goal_time=1.0 + 1.0 * t_opt),
            row(3, collisions=2, goal_time=30.0),   # reached, but touched: a collision
            row(4),                                 # not reached, no failsafe: a timeout
            row(5, goal_time=120.0),                # reached too late: a timeout
            row(7),                                 # held by a failsafe
            row(8, error="RuntimeError: boom")]
    causes = {7: ["NO_PATH", "BLOCKED"]}
    figures = barn.summarise(rows, 2.0, causes, {4: "stood under STOP", 5: "still moving", 1: "stood under FREE_DRIVE"})
    assert figures["success"] == pytest.approx(2 / 7, abs=1e-4)
    assert figures["collisions"] == pytest.approx(1 / 7, abs=1e-4)
    assert figures["timeouts"] == pytest.approx(2 / 7, abs=1e-4)
    assert figures["failsafes"] == pytest.approx(1 / 7, abs=1e-4)
    assert figures["errors"] == pytest.approx(1 / 7, abs=1e-4)
    assert figures["failsafe_causes"] == {"BLOCKED": 1, "NO_PATH": 1}
    assert figures["timeout_ends"] == {"stood under STOP": 1, "still moving": 1}
    assert figures["score"] == pytest.approx((1 / 3 + 0.5) / 7, abs=1e-4)
    # BARN's own v, the chair's top speed: T_opt shorter, so world 1's T is 3·1.67/0.8 of it
    # and world 2's 1.67/0.8 (both unclipped)
    assert figures["score_at_top_speed"] == pytest.approx((0.8 / (3 * 1.67) + 0.8 / 1.67) / 7, abs=1e-4)
    assert figures["failed"] == [3, 4, 5, 7, 8] and figures["worlds_run"] == 7
    assert barn.outcome(rows[5], causes[7]) == "failsafe" and barn.outcome(rows[5]) == "timeout"
    text = barn.why(rows[2], None, 2.0)
    assert "2 collision(s) with post_3_40" in text and "ended at (19.00, 0.20)" in text
    stopped = barn.why(rows[5], {"failsafe_events": [
        {"time_s": 12.34, "cause": "NO_PATH", "event": "braking"}]}, 2.0)
    assert "goal not reached within 100 s" in stopped and "NO_PATH at 12.3 s" in stopped
    assert "reached 119.0 s after the push, past 100 s" in barn.why(rows[4], None, 2.0)


def test_braking_causes_once_each_in_order():
    events = [{"time_s": 1, "cause": "NO_PATH", "event": "braking"},
              {"time_s": 2, "cause": "NO_PATH", "event": "cleared"},
              {"time_s": 3, "cause": "BLOCKED", "event": "braking"},
              {"time_s": 4, "cause": "NO_PATH", "event": "braking"}]
    assert barn.braking_causes({"failsafe_events": events}) == ["NO_PATH", "BLOCKED"]
    assert barn.braking_causes(None) == []


def test_at_rest_finds_when_the_chair_stood_for_good(tmp_path):
    path = tmp_path / "trajectory.csv"
    lines = ["time_s,v_mps,maneuver,failsafe", "0.5,0.0,,STOPPED", "2.0,0.8,FREE_DRIVE,NONE",
             "3.0,0.0,AVOID_LEFT,NONE", "4.0,0.5,AVOID_LEFT,NONE", "5.0,0.004,STOP,NONE", "6.0,-0.001,STOP,NONE"]
    path.write_text("\n".join(lines) + "\n")
    assert barn.at_rest(path) == {"still_from_s": 5.0, "maneuver": "STOP", "failsafe": "NONE"}
    path.write_text("\n".join(lines[:5]) + "\n")
    assert barn.at_rest(path)["still_from_s"] is None  # moving at the end
    assert barn.at_rest(tmp_path / "none.csv") is None
    text = barn.why(row(4), None, 2.0, {"still_from_s": 5.0, "maneuver": "STOP", "failsafe": "NONE"})
    assert "stood from 5.0 s (maneuver STOP, failsafe NONE at the end)" in text
    assert barn.end_label(barn.at_rest(path)) == "still moving" and barn.end_label(None) == "?"
    assert barn.end_label({"still_from_s": 5.0, "maneuver": "STOP", "failsafe": "NONE"}) == "stood under STOP"


def test_a_failsafe_holding_the_chair_is_named():
    hold = {"time_s": 0.0, "cause": "POSE_LINK", "event": "no pose yet"}
    held, free = {"still_from_s": 1.0, "maneuver": None, "failsafe": "STOPPED"}, {
        "still_from_s": 5.0, "maneuver": "STOP", "failsafe": "NONE"}
    problem = {"nodes": {"navigation": {"deliberative": {"problem": "goal (15.00, 0.00): no path"}}}}
    assert barn.held_causes({"failsafe_events": [hold]}, problem, held) == ["NO_PATH"]
    assert barn.held_causes({"failsafe_events": [hold]}, {}, held) == ["POSE_LINK"]
    cleared = {"time_s": 0.01, "cause": "POSE_LINK", "event": "cleared"}
    assert barn.held_causes({"failsafe_events": [hold, cleared]}, {}, held) == ["unnamed (STOPPED)"]
    assert barn.held_causes({"failsafe_events": [hold]}, problem, free) == []  # not held at the end
    braking = {"time_s": 3.0, "cause": "BLOCKED", "event": "braking"}
    assert barn.held_causes({"failsafe_events": [hold, cleared, braking]}, {}, free) == ["BLOCKED"]
    notes = {"nodes": {"navigation": {"events": ["0.100 peer 2 (joystick) alive", "0.010 ready: joystick at neutral",
                                                 "1.100 maneuver FREE_DRIVE", "1.900 maneuver STOP"]}}}
    assert barn.navigation_notes(notes) == ["1.100 maneuver FREE_DRIVE", "1.900 maneuver STOP"]
    both = {"nodes": {"navigation": {**problem["nodes"]["navigation"], **notes["nodes"]["navigation"]}}}
    text = barn.why(row(2), {"failsafe_events": [hold]}, 1.5, held, both)
    assert "held by a failsafe at the end: NO_PATH" in text and "1.900 maneuver STOP" in text


# -- the options ----------------------------------------------------------------------------------

def test_worlds_are_parsed():
    assert barn.parse_worlds("1-8") == [1, 2, 3, 4, 5, 7, 8]  # a range skips the worlds not held
    assert barn.parse_worlds("7, 1,2") == [1, 2, 7]
    assert barn.parse_worlds("1-3,9") == [1, 2, 3, 9]
    assert len(barn.parse_worlds("all")) == 250


@pytest.mark.parametrize("text, says", [("x", "'x' is not a world number"), ("1-", "not a world number"),
                                        ("5-2", "empty"), ("6", "no BARN world 6"), ("1,300", "no BARN world 300"),
                                        ("", "not a world number"), ("-3", "not a world number")])
def test_bad_worlds_are_refused_naming_the_option(text, says):
    with pytest.raises(barn.BarnError, match="--worlds") as error:
        barn.parse_worlds(text)
    assert says in str(error.value)


@pytest.mark.parametrize("argv, says", [(["--scale", "0"], "--scale 0: must be a positive number"),
                                        (["--scale", "-1.5"], "--scale"),
                                        (["--scale", "nan"], "--scale"),
                                        (["--worlds", "12"], "--worlds '12': no BARN world 12"),
                                        (["--workers", "0"], "--workers 0")])
def test_bad_options_are_a_clear_error(argv, says, capsys):
    with pytest.raises(SystemExit) as stop:
        barn.options(argv)
    assert stop.value.code == 2
    assert says in capsys.readouterr().err


def test_an_out_folder_that_holds_runs_is_refused(tmp_path, capsys):
    (tmp_path / "runs.csv").write_text("run_id\nw001\n")
    with pytest.raises(SystemExit):
        barn.options(["--out", str(tmp_path)])
    assert "--out" in capsys.readouterr().err
    assert barn.options(["--out", str(tmp_path / "new"), "--worlds", "3"]).world_list == [3]


def test_a_bad_option_on_the_command_line_is_no_traceback():
    done = subprocess.run([sys.executable, str(BENCHMARKS / "barn.py"), "--worlds", "1,6"],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 2
    assert "no BARN world 6" in done.stderr and "Traceback" not in done.stderr
