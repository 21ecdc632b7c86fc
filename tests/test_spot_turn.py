"""Tight places: a turn on the spot as the sequencer's path, a way that slows where it bends
tightly, and a guard that lets a chair stand and turn where driving on would close in."""
import math

import numpy as np
import pytest

from wheelchair_sim import config
from wheelchair_sim.navigation.deliberative import DeliberativeConfig, DeliberativeLayer
from wheelchair_sim.navigation.waypoints import SpotTurn, WaypointPath
from wheelchair_sim.plant.chair import ChairSpec, DriveGeometry
from wheelchair_sim.plant.world import World

CHAIR = DriveGeometry.of(ChairSpec())


def test_a_turn_on_the_spot_holds_its_centre_and_turns_as_fast_as_the_human_pushes():
    turn = SpotTurn((1.0, 2.0), math.pi / 2, rate=0.8, full_pace=0.8)
    full = turn.window(1.0, 2.0, 0.8, 0.1, 15, heading=0.0)
    assert np.allclose(full[:, :2], [1.0, 2.0])
    assert full[1, 2] == pytest.approx(0.08) and full[-1, 2] == pytest.approx(1.2)
    capped = turn.window(1.0, 2.0, 0.8, 0.1, 40, heading=0.0)
    assert capped[-1, 2] == pytest.approx(math.pi / 2)  # to the heading, not past it
    half = turn.window(1.0, 2.0, 0.4, 0.1, 15, heading=0.0)
    assert half[-1, 2] == pytest.approx(0.6)
    assert np.all(turn.window(1.0, 2.0, 0.0, 0.1, 20, heading=0.0)[:, 2] == 0.0)  # no push, no turn
    # rolled on past the centre: back there first, the turn only then
    assert np.all(turn.window(1.1, 2.0, 0.8, 0.1, 20, heading=0.0)[:, 2] == 0.0)
    # the shorter way round, and done within the tolerance
    right = SpotTurn((0.0, 0.0), -0.5, rate=0.8, full_pace=0.8)
    assert right.window(0.0, 0.0, 0.8, 0.1, 5, heading=0.0)[-1, 2] == pytest.approx(-0.4)
    assert right.done(-0.47) and not right.done(-0.4)


@pytest.mark.parametrize("centre, heading, rate", [((float("nan"), 0.0), 0.0, 1.0), ((0.0, 0.0), math.inf, 1.0),
                                                   ((0.0, 0.0), 0.0, 0.0)])
def test_a_turn_on_the_spot_refuses_what_is_not_a_turn(centre, heading, rate):
    with pytest.raises(ValueError, match="turn on the spot|rate"):
        SpotTurn(centre, heading, rate, 0.8)


def test_a_way_with_a_tight_bend_is_driven_slower_there_and_never_below_its_least_pace():
    corner = [(0.0, 0.0), (2.0, 0.0), (2.4, 0.1), (2.6, 0.4), (2.7, 0.8), (2.7, 3.0)]
    step = lambda w: float(np.sum(np.hypot(*np.diff(w[:, :2], axis=0).T)))
    plain, regulated, elsewhere = (WaypointPath(corner, start_heading=0.0) for _ in range(3))
    regulated.regulate(0.9, 0.25)
    elsewhere.regulate(0.9, 0.25, where=np.zeros(len(elsewhere.samples), dtype=bool))
    # on the straight, far from the bend: the human's pace
    assert np.allclose(regulated.window(0.0, 0.0, 0.8, 0.1, 5), plain.window(0.0, 0.0, 0.8, 0.1, 5))
    for path in (plain, regulated, elsewhere):
        path.locate(2.0, 0.0)
        path.locate(2.3, 0.05)
    bend = [path.window(2.3, 0.05, 0.8, 0.1, 5) for path in (plain, regulated, elsewhere)]
    assert step(bend[1]) < 0.8 * step(bend[0])
    assert step(bend[1]) >= 0.25 * 0.8 * 0.5 * 0.99  # a quarter of the pace at the least
    assert np.allclose(bend[2], bend[0])  # not where it is slowed for
    with pytest.raises(ValueError, match="slow_radius"):
        plain.regulate(0.0)
    with pytest.raises(ValueError, match="one flag a sample"):
        plain.regulate(0.9, where=[True])


def junction():
    """A 1.5 m corridor along x into a wall across at x = 7.5 (face 7.45)."""
    walls = [{"type": "wall", "name": n, "start": a, "end": b, "thickness": 0.1, "height": 1.0}
             for n, a, b in [("left", [0, 0.8], [6, 0.8]), ("right", [0, -0.8], [6, -0.8]),
                             ("far", [7.55, -4], [7.55, 4])]]
    world = config.validate(World, {"obstacles": walls}, "world")
    return DeliberativeLayer(world, CHAIR, DeliberativeConfig(), goal=(6.75, 3.0))


def test_the_guard_lets_the_chair_stand_and_turn_where_driving_on_closes_in():
    dl = junction()
    stages = 11
    # on toward the far wall while turning left: the way on closes in, the turn alone does not
    X = np.column_stack([np.linspace(6.45, 6.75, stages), np.zeros(stages), np.linspace(0.0, 0.8, stages)])
    cut, halt = dl.plan_guard.cut(X, 0.03)
    assert halt is not None and halt[0] < 6.75
    k = int(np.argmax(cut[:, 0] >= halt[0] - 1e-12))
    assert np.allclose(cut[k:, :2], cut[k, :2])  # it stands ...
    assert cut[-1, 2] == pytest.approx(0.8)  # ... and turns
    # where the turn itself closes in (the nose swung into the wall), it stands still
    tight = X.copy()
    tight[:, 0] += 0.1
    cut, halt = dl.plan_guard.cut(tight, 0.03)
    assert halt is not None
    assert cut[-1, 2] < 0.8


def test_a_way_shorter_than_a_bend_is_regulated_without_fault():
    short = WaypointPath([(0.0, 0.0), (0.06, 0.01), (0.12, 0.03)], start_heading=0.0)
    short.regulate(0.9, 0.25, where=np.ones(len(short.samples), dtype=bool))
    assert 0.25 <= short.pace_factor(0.0, 0.0) <= 1.0
    assert short.window(0.0, 0.0, 0.8, 0.1, 5).shape == (6, 3)
