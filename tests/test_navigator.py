"""The navigator (``deliberative.navigator: true``): through a 0.85 m doorway at the shipped
defaults where the detour layer stops short, no swing for a human who turns into a hallway's
wall, and bad goals and starts said in one line with NO_PATH or a plan refused, never a crash."""
import math

import numpy as np
import pytest

from wheelchair_sim.navigation.deliberative import DeliberativeConfig
from wheelchair_sim.navigation.intent import Intent
from wheelchair_sim.navigation.navigator import Navigator
from wheelchair_sim.plant.chair import ChairSpec, DriveGeometry
from wheelchair_sim.plant.world import World
from wheelchair_sim.resources import config_path
from wheelchair_sim.runtime.lockstep import run_scenario
from wheelchair_sim.runtime.metrics import measure
from wheelchair_sim.runtime.scenario import load_scenario

NAVIGATOR = ("navigation.deliberative.navigator=true",)
CHAIR = DriveGeometry.of(ChairSpec())


def acceptance(name: str, settings=()):
    return measure(run_scenario(load_scenario(config_path(f"acceptance/{name}.yaml"), settings)))


def wall(name, a, b):
    return {"type": "wall", "name": name, "start": a, "end": b, "thickness": 0.1, "height": 1.0}


def test_a_0_85_m_doorway_on_the_line_is_passed_where_the_detour_layer_stops_short():
    navigator = acceptance("doorway_085", NAVIGATOR)
    assert navigator.contact.collisions == 0 and navigator.goal.time_to_goal_s is not None
    assert navigator.judgement.passed, [r.text for r in navigator.judgement.failed()]
    detour_layer = acceptance("doorway_085")
    assert detour_layer.contact.collisions == 0 and detour_layer.goal.time_to_goal_s is None


def test_out_of_a_corridor_through_a_door_in_its_side_wall_forwards():
    """A 0.9 m door off a 1.5 m corridor, the human pushing on and steering into it: the way
    in is a turn on the spot abreast of the door, from the one band of the corridor where the
    turn fits, and the chair stands there before it turns (rolled past, no way on but
    backwards, which a human pushing forward does not drive)."""
    report = acceptance("doorway_from_corridor", NAVIGATOR)
    assert report.contact.collisions == 0
    assert report.goal.time_to_goal_s is not None
    assert report.judgement.passed, [r.text for r in report.judgement.failed()]


def test_a_human_turning_into_the_hallway_wall_neither_touches_it_nor_swings():
    report = acceptance("hostile_turn_into_wall", NAVIGATOR)
    assert report.contact.collisions == 0 and report.contact.min_clearance_m > 0.1
    assert report.heading_swings <= 2
    detour_layer = acceptance("hostile_turn_into_wall")
    assert detour_layer.contact.collisions == 0 and detour_layer.heading_swings > 2


def layer(obstacles, goal):
    world = World.model_validate({"obstacles": obstacles})
    return Navigator(world, CHAIR, DeliberativeConfig(navigator=True), goal=goal)


ROOM = [wall("south", [-2, -3], [8, -3]), wall("north", [-2, 3], [8, 3]),
        wall("west", [-2, -3], [-2, 3]), wall("east", [8, -3], [8, 3])]


@pytest.mark.parametrize("case, obstacles, goal, says", [
    ("inside", ROOM + [{"type": "box", "name": "crate", "x": 5, "y": 0, "size": [1, 1, 1]}], (5.0, 0.0),
     "inside an obstacle"),
    ("walled in", ROOM + [wall("pen_w", [4, -1], [4, 1]), wall("pen_e", [6, -1], [6, 1]),
                          wall("pen_s", [4, -1], [6, -1]), wall("pen_n", [4, 1], [6, 1])], (5.0, 0.0),
     "walled in"),
    ("too tight", ROOM + [wall("left", [4, 0.3], [6, 0.3]), wall("right", [4, -0.3], [6, -0.3])], (5.0, 0.0),
     "cannot stand there"),
])
def test_a_goal_no_way_reaches_is_said_in_one_line(case, obstacles, goal, says):
    dl = layer(obstacles, goal)
    problem = dl.check_goal((0.0, 0.0, 0.0))
    assert problem is not None and says in problem and "\n" not in problem


def test_a_start_inside_an_obstacle_is_said():
    dl = layer(ROOM + [{"type": "box", "name": "crate", "x": 0.3, "y": 0, "size": [0.6, 0.6, 1]}], (6.0, 0.0))
    assert "inside an obstacle" in dl.check_start((0.0, 0.0, 0.0))


def test_a_destination_only_reachable_backwards_is_refused_not_driven():
    # a dead-end 1.0 m corridor the chair faces into; the goal behind it, out in the room
    dead_end = [wall("left", [0, 0.5], [4, 0.5]), wall("right", [0, -0.5], [4, -0.5]), wall("end", [4, -0.5], [4, 0.5])]
    dl = layer(ROOM + dead_end, (-1.2, 0.0))
    pose = np.array([2.0, 0.0, 0.0])
    goal = next(d for d in dl.intent.fixed if d.kind == "goal")
    way, failures = dl.wayfinder.lay(pose, Intent(goal, 1.0, ((goal, 1.0),)))
    assert way is None and failures and ("backwards" in failures[0] or "no path" in failures[0].lower())


@pytest.mark.parametrize("x_wall, goal_x, turns_at", [
    (1.5, -0.5, 0.3),  # room to roll on: the turn where it stands, braked
    (1.15, 0.5, 0.0),  # the roll would run it into the wall: the turn where it is
])
def test_a_rolling_chair_turns_on_the_spot_where_it_can_stand_not_where_it_was(x_wall, goal_x, turns_at):
    """A plan that starts by turning on the spot, laid for a chair rolling on, turns where the
    chair can stand (its stopping distance on), which it has not yet passed; where the roll
    there is not clear, where it is."""
    dl = layer(ROOM + [wall("ahead", [x_wall, -3], [x_wall, 3])], (goal_x, 2.4))
    goal = next(d for d in dl.intent.fixed if d.kind == "goal")
    intent = Intent(goal, 1.0, ((goal, 1.0),))
    standing, _ = dl.wayfinder.lay(np.zeros(3), intent)
    rolling, _ = dl.wayfinder.lay(np.zeros(3), intent, rolling=0.3)
    assert standing.turn is not None and np.allclose(standing.turn.centre, [0.0, 0.0])
    assert rolling.turn is not None and np.allclose(rolling.turn.centre, [turns_at, 0.0], atol=1e-9)
    assert rolling.turn.heading == pytest.approx(standing.turn.heading, abs=0.1)


def test_a_spline_that_must_follow_the_plan_at_a_tight_spot_follows_it_only_there():
    """The plan up a 1.4 m corridor to a crate leaving 0.95 m ends its first stretch in a
    tight spot (on the coarser lattice of two arcs a side it backs there): the spline follows
    the plan's own poses there, and the pruned way-points along the corridor before it, not
    the search's centimetre wiggles all the way (heading swings the chair weaves on)."""
    corridor = [wall("left", [-1, 0.75], [14, 0.75]), wall("right", [-1, -0.75], [14, -0.75]),
                {"type": "box", "name": "crate", "x": 7.0, "y": -0.475, "size": [0.6, 0.45, 0.8]}]
    settings = DeliberativeConfig(navigator=True, planner={"arcs_per_side": 2})
    dl = Navigator(World.model_validate({"obstacles": corridor}), CHAIR, settings, goal=(12.0, 0.0))
    goal = next(d for d in dl.intent.fixed if d.kind == "goal")
    way, failures = dl.wayfinder.lay(np.array([1.87, 0.0, 0.0]), Intent(goal, 1.0, ((goal, 1.0),)))
    assert way is not None, failures
    search = way.poses[(way.poses[:, 0] > 2.5) & (way.poses[:, 0] < 4.5)]
    assert np.ptp(search[:, 2]) > 0.1  # the search wiggles there
    samples = way.path.samples
    # along the corridor, short of the tight S at the stretch's end (0.45 m), the 0.5 m before
    # it where the spline follows the plan's poses, and the next way-point's reach (0.5 m)
    tight = samples[-1, 0] - 1.5
    corridor_part = samples[(samples[:, 0] > 2.5) & (samples[:, 0] < tight)]
    assert len(corridor_part) and np.ptp(corridor_part[:, 2]) < 0.03  # the spline does not


def test_an_obstacle_seen_whole_as_the_chair_comes_by_has_the_way_laid_afresh_round_it():
    """A way laid round the front face of a box (all the range sensors had seen of it) keeps
    its berth on the map it was laid on; on the map that holds the whole box it still keeps
    the planner's margin, but not its berth, so it is laid afresh round all of it (it came
    back to the human's line beside the box, 0.3 m off it, where 0.7 m was planned)."""
    face = {"type": "box", "name": "face", "x": 11.75, "y": 0.0, "size": [0.1, 0.6, 0.8]}
    whole = {"type": "box", "name": "whole", "x": 12.0, "y": 0.0, "size": [0.6, 0.6, 0.8]}
    seen, truth = layer([face], (20.0, 0.0)), layer([whole], (20.0, 0.0))
    goal = next(d for d in seen.intent.fixed if d.kind == "goal")
    way, failures = seen.wayfinder.lay(np.array([6.8, 0.0, 0.0]), Intent(goal, 1.0, ((goal, 1.0),)))
    assert way is not None, failures
    assert way.berth > 0.5
    assert seen.wayfinder.still_clear(way, 0.0)
    assert not truth.wayfinder.still_clear(way, 0.0)
    margin = truth.planner.config.margin
    assert truth._clear(way.path)  # the margin alone would have kept it
    assert margin < way.berth - truth.wayfinder.config.berth_give


def test_a_goal_ahead_on_the_line_is_arrived_at_along_it():
    """Round the paper's obstacle to the goal 13 m ahead on the chair's line: the way's path
    ends heading along the line (the human pushing on past the goal drives on along it), not
    at the angle the way back from round the obstacle left it at (0.17 rad)."""
    dl = layer([{"type": "box", "name": "obstacle", "x": 12.0, "y": 0.0, "size": [0.6, 0.6, 0.8]}], (20.0, 0.0))
    goal = next(d for d in dl.intent.fixed if d.kind == "goal")
    way, failures = dl.wayfinder.lay(np.array([6.8, 0.0, 0.0]), Intent(goal, 1.0, ((goal, 1.0),)))
    assert way is not None and way.complete, failures
    end = way.path.path.configurations(np.array([way.path.path.length]))[0]
    assert math.dist(end[:2], (20.0, 0.0)) < 0.15
    assert abs(end[2]) < 0.12, end
    assert way.clearance > 0.5


def test_a_way_whose_first_stretch_ends_in_a_turn_goes_on_though_the_human_path_is_free():
    """A way to a room off a corridor: forward to abreast of its door, a turn on the spot, in.
    Standing at the end of the first stretch, the human pushing on with his stick straight,
    his own path (along the corridor) is free, yet the rest of the way is laid: a straight
    stick there means go on, not off along the heading the stretch ended at (in a BARN field
    the chair drove out of the field so, 47 m off the goal's line)."""
    corridor = [wall("right", [-1.0, -0.8], [14.0, -0.8]), wall("left_a", [-1.0, 0.8], [5.55, 0.8]),
                wall("left_b", [6.45, 0.8], [14.0, 0.8]), wall("room_w", [3.45, 0.75], [3.45, 4.95]),
                wall("room_e", [8.55, 0.75], [8.55, 4.95]), wall("room_n", [3.4, 4.9], [8.6, 4.9])]
    dl = layer(corridor, (6.0, 3.3))
    goal = next(d for d in dl.intent.fixed if d.kind == "goal")
    dl.intent.intent = Intent(goal, 1.0, ((goal, 1.0),))
    dl._lay(0.0, np.array([4.2, 0.0, 0.0]))
    way = dl.detour.way
    assert way is not None and way.turns_after and not way.complete
    end = way.path.path.configurations(np.array([way.path.path.length]))[0]
    dl.velocity = (0.0, 0.0)
    assert dl.human_path_free(end)  # along the corridor, his stick straight
    dl._steer(2.0, end, None, True)
    assert dl.plans == 2 and dl.detour is not None
    assert dl.detour.way.destination == goal  # the rest of the way, into the room


def test_a_scenario_that_sets_one_planner_or_recognizer_field_keeps_the_layers_others():
    """``deliberative: {planner: {arcs_per_side: 2}}`` (or ``--set``) changes that field only:
    the layer's own 0.9 m preferred clearance and 4000-expansion budget stay, as do the
    recognizer's 6 s horizon and threat settings, not the planner's or recognizer's bare
    defaults."""
    layer_defaults = DeliberativeConfig()
    one = DeliberativeConfig.model_validate({"planner": {"arcs_per_side": 2}, "recognition": {"keep_right": 0.0}})
    assert one.planner.arcs_per_side == 2 and one.recognition.keep_right == 0.0
    for name in ("preferred_clearance", "max_expansions"):
        assert getattr(one.planner, name) == getattr(layer_defaults.planner, name)
    for name in ("horizon", "threat_time", "threat_spread"):
        assert getattr(one.recognition, name) == getattr(layer_defaults.recognition, name)
    assert layer_defaults.planner.preferred_clearance == 0.9 and layer_defaults.recognition.horizon == 6.0
    scenario = load_scenario(config_path("acceptance/doorway_085.yaml"),
                             NAVIGATOR + ("navigation.deliberative.planner.arcs_per_side=3",))
    planner = scenario.params["navigation"].deliberative.planner  # as it runs
    assert planner.arcs_per_side == 3 and planner.preferred_clearance == 0.9 and planner.max_expansions == 4000


def test_bad_input_to_the_planner_is_an_outcome_not_an_exception():
    dl = layer(ROOM, (6.0, 0.0))
    plan = dl.planner.plan(np.array([math.nan, 0.0, 0.0]), np.array([6.0, 0.0]))
    assert not plan.found and plan.message


@pytest.mark.parametrize("branch", ["corridor_t_left", "corridor_t_right"])
def test_at_a_t_junction_the_chair_turns_on_the_spot_into_the_branch_the_human_steers_to(branch):
    report = acceptance(branch, NAVIGATOR)
    assert report.contact.collisions == 0 and report.contact.min_clearance_m >= 0.05
    assert report.judgement.passed, [r.text for r in report.judgement.failed()]  # there, no swing


def test_a_human_docking_at_the_table_is_left_to_dock_with_no_way_forced_on_him():
    result = run_scenario(load_scenario(config_path("scenarios/docking_shared.yaml"), NAVIGATOR))
    report = measure(result)
    assert report.judgement.passed, [r.text for r in report.judgement.failed()]
    assert result.node("navigation").deliberative.plans == 0


def test_a_stick_let_go_to_clear_a_failsafe_does_not_drop_the_way_to_where_the_human_goes():
    # the paper's obstacle with the joystick's link lost in bursts: the human lets go after
    # each stop and pushes again, which slows the stick toward the obstacle like a human
    # approaching it on purpose; the way to the goal he is going to is kept through them
    result = run_scenario(load_scenario(config_path("scenarios/paper_obstacle_lossy.yaml"), NAVIGATOR))
    report = measure(result)
    dl = result.node("navigation").deliberative
    assert len(report.failsafe_events) > 10  # the stops did happen
    assert len(dl.detours) == 1, dl.detours
    assert report.contact.collisions == 0 and report.goal.time_to_goal_s is not None


def test_a_human_who_steers_round_the_obstacle_himself_keeps_the_lead():
    # the paper's obstacle, the human swerving round it in good time: his path is followed
    # (within 0.3 m), no plan laid over his, though the curl of each turn he ends runs into it
    result = run_scenario(load_scenario(config_path("acceptance/avoids_by_himself.yaml"), NAVIGATOR))
    report = measure(result)
    assert report.judgement.passed, [r.text for r in report.judgement.failed()]
    assert result.node("navigation").deliberative.detours == []


def _curling(obstacles, seconds):
    """The navigator with the chair held at the origin, its human demanding 0.8 m/s and a
    right turn of 0.2 rad/s for ``seconds``: when (s) it first laid a plan, None if never."""
    dl = layer(ROOM + obstacles, (7.0, 0.0))
    pose = np.zeros(3)
    for k in range(int(round(seconds * 100)) + 1):
        t = k * 0.01
        dl.hear(t, 0.8, -0.2)
        if k % 10 == 0:
            dl.update(t, pose)
            if dl.plans:
                return t
    return None


def test_a_turning_human_whose_curl_runs_into_something_far_keeps_the_lead_a_while_then_not():
    # his straight line is free, the curl of his turn meets a crate some 3 m on (3.5 s at his
    # speed): he may end the turn, so he keeps the lead for curl_patience (0.6 s), then a plan
    crate = [{"type": "box", "name": "crate", "x": 3.0, "y": -1.5, "size": [1.0, 1.0, 1.0]}]
    laid = _curling(crate, 5.0)
    free_line = _curling([], 5.0)
    assert free_line is None  # nothing on his curl: never a plan
    assert laid is not None
    first_not_free = _not_free_from(crate)
    assert laid >= first_not_free + DeliberativeConfig().curl_patience - 1e-9


def test_a_turning_human_whose_curl_runs_into_something_near_gets_the_plan_at_once():
    # the curl meets a post 1.2 m on (1.5 s at his speed): no patience
    post = [{"type": "box", "name": "post", "x": 1.6, "y": -0.75, "size": [0.6, 0.6, 1.0]}]
    laid = _curling(post, 5.0)
    assert laid is not None and laid <= _not_free_from(post) + 1e-9


def _not_free_from(obstacles):
    """When (s) the curling human's path was first judged not free."""
    dl = layer(ROOM + obstacles, (7.0, 0.0))
    pose = np.zeros(3)
    for k in range(501):
        t = k * 0.01
        dl.hear(t, 0.8, -0.2)
        if k % 10 == 0 and dl.recognizer.intent(dl.config.line_window)[0] >= dl.config.recognition.still_speed:
            if not dl.human_path_free(pose):
                return t
    raise AssertionError("the curl never ran into anything")
