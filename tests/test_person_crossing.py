"""A person crosses the hallway 4 m ahead of the chair at 1 m/s (``person_crossing``): the human
drives straight at them; in shared mode the chair yields (it stands short of the person's way
while they cross, then drives on to the goal), in manual mode it hits them. The lidar's
tracks carry the person's velocity; the guard keeps the chair out of their swept band."""
import math

import numpy as np
import pytest

from wheelchair_sim import config
from wheelchair_sim.navigation.deliberative import DeliberativeConfig, DeliberativeLayer
from wheelchair_sim.navigation.tracks import MovingDisc
from wheelchair_sim.plant.chair import ChairSpec, DriveGeometry
from wheelchair_sim.plant.world import World
from wheelchair_sim.runtime.lockstep import run_scenario
from wheelchair_sim.runtime.metrics import measure
from wheelchair_sim.runtime.scenario import load_scenario, scenario_path

PERSON_WALKS = (4.0, 6.4)  # s: from y = -1.2 to 1.2 at x = 4 m, then stands at the far wall
PERSON_STRAIGHT_AHEAD = 5.2  # s: at y = 0
PASSING = "joystick.script=[{t: 0, forward: 0}, {t: 1, forward: 479}, {t: 9, forward: 0}]"


@pytest.fixture(scope="module")
def runs():
    world = config.read(scenario_path("person_crossing"))["world"]
    pacing = {**world, "movers": [{**world["movers"][0], "repeat": "back_and_forth"}]}
    cases = {"shared": ((), {}), "manual": (("navigation.mode=manual",), {}),
             "back_and_forth": ((), {"world": pacing}), "let_go": ((PASSING,), {})}
    return {name: run_scenario(load_scenario("person_crossing", sets, **overrides))
            for name, (sets, overrides) in cases.items()}


def speeds(result):
    """(time s, x m, speed m/s) of the chair's ground truth."""
    truth = np.array([(s.truth.time, s.truth.x, s.truth.y) for s in result.node("plant").truth])
    speed = np.hypot(*np.diff(truth[:, 1:], axis=0).T) / np.diff(truth[:, 0])
    return truth[1:, 0], truth[1:, 1], speed


def test_the_chair_yields_to_the_person_and_then_drives_on_to_the_goal(runs):
    result = runs["shared"]
    report = measure(result)
    assert report.contact.collisions == 0 and report.contact.min_clearance_m >= 0.2
    t, x, v = speeds(result)
    ahead = (t >= PERSON_STRAIGHT_AHEAD) & (t <= PERSON_WALKS[1])
    # it came to a stand while they crossed and crept no faster than 0.2 m/s after that, up to
    # the margin as their band moved on (with the tracker's gains of docs/navigator.md it
    # brakes once, to a stand at 5.5 s; with twice its lateral gain it stood at 5.3 s and then
    # crept 7 cm at 0.18 m/s to the same spot)
    stood = np.flatnonzero(ahead & (v < 0.05))
    assert stood.size and np.max(v[stood[0]:][ahead[stood[0]:]]) < 0.2
    assert np.max(x[t <= PERSON_WALKS[1]]) + 0.8 < 4.0 - 0.25 - 0.2  # its front short of them
    assert report.goal.time_to_goal_s is not None  # and went on once they had passed
    navigation = result.node("navigation")
    assert navigation.deliberative.plan_guard.yields > 0
    assert navigation.deliberative.detours == []  # it yields: no way round a crossing person


def test_the_person_s_way_is_never_in_the_grid(runs):
    navigation = runs["shared"].node("navigation")
    grid = navigation.deliberative.grid
    i, j = np.nonzero(grid._sensed)
    x, y = grid.to_world(i, j)
    assert not np.any((np.abs(x - 4.0) < 0.4) & (np.abs(y) < 0.9))


def test_the_track_carries_the_person_s_velocity(runs):
    log = runs["shared"].node("navigation").movers.log
    walking = [(vx, vy) for t, _, _, _, vx, vy in log if PERSON_WALKS[0] + 0.5 <= t <= PERSON_WALKS[1] - 0.1]
    assert len(walking) >= 15
    assert max(math.hypot(vx - 0.0, vy - 1.0) for vx, vy in walking) <= 0.2
    assert len({track for _, track, *_ in log}) == 1


def test_in_manual_mode_the_chair_hits_the_person(runs):
    assert measure(runs["manual"]).contact.collided_with == ("person",)


def test_a_person_pacing_the_hallway_is_never_touched_and_the_chair_waits(runs):
    report = measure(runs["back_and_forth"])
    assert report.contact.collisions == 0
    assert report.goal.time_to_goal_s is None  # 1.2 s out of the way at a time; crossing takes 1.9


def test_a_released_stick_still_stops_the_chair(runs):
    t, x, v = speeds(runs["let_go"])
    assert measure(runs["let_go"]).contact.collisions == 0
    waited = float(np.max(x[t <= PERSON_WALKS[1]]))
    assert x[-1] > waited + 0.3 and np.all(v[t >= 10.0] < 0.01)  # it drove on, then stood


# --- the predictive guard on its own ---------------------------------------------------------

class Movers:
    def __init__(self, *discs):
        self.discs = list(discs)

    def movers(self, time):
        return self.discs


def hallway(*discs, walls=True):
    walls = [{"type": "wall", "name": n, "start": [-1, y], "end": [12, y]}
             for n, y in (("l", 1.5), ("r", -1.5))] if walls else []
    dl = DeliberativeLayer(config.validate(World, {"obstacles": walls}, "world"),
                           DriveGeometry.of(ChairSpec()), DeliberativeConfig(), goal=(10.0, 0.0))
    dl.plan_guard.movers = Movers(*discs)
    return dl


def plan(x0, speed=0.8):
    """Ten stages of 0.1 s straight along +x from ``x0`` at ``speed`` m/s."""
    return np.column_stack([x0 + speed * 0.1 * np.arange(11), np.zeros(11), np.zeros(11)])


def person(y, vy, x=4.0):
    return MovingDisc(1, x, y, 0.0, vy, 0.25, (0.0, math.copysign(1.0, vy)), abs(vy))


def test_a_person_about_to_cross_cuts_the_plan_short_of_their_way():
    dl = hallway(person(-1.0, 1.0))
    cut, halt = dl.plan_guard.cut(plan(2.2), 0.2, 0.0)
    assert halt is not None and halt[0] + 0.8 <= 4.0 - 0.25 - 0.2 + 1e-9
    assert np.all(cut[:, 0] <= halt[0] + 1e-12)
    assert dl.plan_guard.cut(plan(2.2), None, 0.0)[1] is None  # manual mode: no guard


def test_a_person_who_has_crossed_and_walks_on_lets_the_chair_pass():
    dl = hallway(person(0.9, 1.0), walls=False)  # on the open floor: nothing to turn back at
    assert dl.plan_guard.cut(plan(2.2), 0.2, 0.0)[1] is None
    dl = hallway(person(-0.9, 1.0), walls=False)  # not yet across: the chair waits
    assert dl.plan_guard.cut(plan(2.2), 0.2, 0.0)[1] is not None


def test_a_person_walking_to_the_wall_may_turn_back_so_the_chair_waits():
    dl = hallway(person(0.9, 1.0))  # past the chair's way, 0.3 m short of the wall
    assert dl.plan_guard.cut(plan(2.2), 0.2, 0.0)[1] is not None


def test_standing_and_backing_away_are_never_cut():
    dl = hallway(person(-0.5, 1.0, x=3.4))  # right in front of the chair's nose
    standing = np.tile([2.6, 0.0, 0.0], (11, 1))
    assert dl.plan_guard.cut(standing, 0.2, 0.0)[1] is None
    assert dl.plan_guard.cut(plan(2.6, speed=-0.3), 0.2, 0.0)[1] is None
