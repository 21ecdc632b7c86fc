"""The collision monitor: the footprint swept along the command, checked against geometry
computed another way (the rectangle's corners against straight walls), in a kinematic loop
with the drive profile's limiter, whatever a hostile stick asks."""
import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from wheelchair_sim.drive.profile import DriveProfile, MotionLimiter
from wheelchair_sim.navigation.collision_monitor import (Action, CollisionMonitor, MonitorConfig,
                                                         stopping_distance)
from wheelchair_sim.navigation.occupancy import OccupancyGrid
from wheelchair_sim.plant.chair import ChairSpec, DriveGeometry
from wheelchair_sim.plant.world import World
from wheelchair_sim.config import ConfigError

CHAIR = DriveGeometry.of(ChairSpec())
PROFILE = DriveProfile()
HALF = 1.15  # m: a 2.3 m hallway's walls' inner faces at y = ±HALF
DT = 0.01  # s, the execution layer's period


def hallway(half=HALF, length=30.0, resolution=0.05) -> OccupancyGrid:
    wall = lambda name, y: {"type": "wall", "name": name, "start": [-5.0, y], "end": [length, y],  # noqa: E731
                            "thickness": 0.1, "height": 1.0}
    world = World.model_validate({"obstacles": [wall("left", half + 0.05), wall("right", -half - 0.05)]})
    return OccupancyGrid.from_world(world, resolution, covering=[(length, 0.0)], padding=1.0)


def corners(pose) -> np.ndarray:
    """The footprint rectangle's four corners in the world frame, m (computed from the
    chair's numbers directly, not from the monitor's outline)."""
    x, y, theta = pose
    body = np.array([[CHAIR.footprint_front, CHAIR.footprint_half_width],
                     [CHAIR.footprint_front, -CHAIR.footprint_half_width],
                     [-CHAIR.footprint_rear, CHAIR.footprint_half_width],
                     [-CHAIR.footprint_rear, -CHAIR.footprint_half_width]])
    c, s = math.cos(theta), math.sin(theta)
    return np.column_stack([x + c * body[:, 0] - s * body[:, 1], y + s * body[:, 0] + c * body[:, 1]])


def wall_gap(pose, half=HALF) -> float:
    """The rectangle's exact least gap to the two walls, m (its corners reach farthest)."""
    return float(half - np.max(np.abs(corners(pose)[:, 1])))


def drive(monitor: CollisionMonitor | None, pose, stick, seconds: float):
    """A unicycle at the execution layer's rate: ``stick(t)`` gives (v, ω) demanded, the
    monitor vets it, the limiter carries it out. The poses, every step."""
    limiter = MotionLimiter(PROFILE)
    x, y, theta = pose
    poses = [(x, y, theta)]
    for k in range(int(round(seconds / DT))):
        v, omega = stick(k * DT)
        if monitor is not None:
            verdict = monitor.check((x, y, theta), v, omega, limiter.velocity)
            if verdict.action is Action.STOP:
                v_c, omega_c = limiter.stop(DT)
            else:
                v_c, omega_c = limiter.step(verdict.v, verdict.omega, DT)
        else:
            v_c, omega_c = limiter.step(v, omega, DT)
        x += DT * v_c * math.cos(theta)
        y += DT * v_c * math.sin(theta)
        theta += DT * omega_c
        poses.append((x, y, theta))
    return np.array(poses)


def test_the_sweep_is_the_command_carried_out_then_the_stop():
    monitor = CollisionMonitor(hallway(), CHAIR, PROFILE)
    # at speed, straight on: the command's reaction time, then the profile's S-curve stop
    poses = monitor.sweep((0.0, 0.0, 0.0), 1.0, 0.0, current=(1.0, 0.0))
    expected = 1.0 * monitor.config.reaction_time + stopping_distance(1.0, PROFILE.deceleration, PROFILE.jerk)
    assert poses[-1, 0] == pytest.approx(expected, abs=0.01)
    assert np.allclose(poses[:, 1:], 0.0)
    assert np.all(np.diff(poses[:, 0]) > 0) and np.max(np.diff(poses[:, 0])) <= 0.04 + DT * 1.0 + 1e-9
    # from rest the chair cannot be at the speed asked within its reaction time
    assert monitor.sweep((0.0, 0.0, 0.0), 1.0, 0.0)[-1, 0] < 0.02  # 0.51 m at speed
    back = monitor.sweep((0.0, 0.0, 0.0), -0.5, 0.0, current=(-0.5, 0.0))
    assert back[-1, 0] < 0 and np.all(np.diff(back[:, 0]) <= 0)
    spin = monitor.sweep((1.0, 2.0, 0.5), 0.0, 1.0, current=(0.0, 1.0))
    assert np.allclose(spin[:, :2], [1.0, 2.0]) and spin[-1, 2] > 0.5


@pytest.mark.parametrize("current, asked", [
    ((0.8, -1.1), (0.2, -5.7)),  # braking hard into a turn its rate cannot reach at once
    ((0.8, 1.0), (0.8, -2.0)),  # turning one way, asked the other
    ((1.0, 0.0), (-0.5, 0.0)),  # rolling on, asked to back
    ((0.0, 0.0), (1.67, 2.0)),  # from rest, asked everything
])
def test_the_sweep_is_the_way_the_limiter_drives_the_chair(current, asked):
    """Not an arc of the command's curvature: the speed and the turn rate each change only as
    fast as the profile lets them, so the chair goes where a unicycle driven by that limiter
    goes (the test's own integration, ten steps a period)."""
    monitor = CollisionMonitor(hallway(half=6.0), CHAIR, PROFILE)
    pose = (0.0, 0.0, 0.3)
    swept = monitor.sweep(pose, *asked, current=current)
    limiter = MotionLimiter.moving(PROFILE, *current)
    x, y, theta = pose
    path = [(x, y, theta)]
    for k in range(400):
        v, omega = limiter.step(*(asked if k < 10 else (0.0, 0.0)), DT)
        for _ in range(10):
            x += DT / 10 * v * math.cos(theta + DT / 20 * omega)
            y += DT / 10 * v * math.sin(theta + DT / 20 * omega)
            theta += DT / 10 * omega
        path.append((x, y, theta))
    path = np.array(path)
    assert np.allclose(swept[-1], path[-1], atol=2e-3)
    # every swept pose lies on the path
    nearest = np.min(np.hypot(path[None, :, 0] - swept[:, None, 0], path[None, :, 1] - swept[:, None, 1]), axis=1)
    assert np.max(nearest) < 0.01


def test_a_stop_asked_still_sweeps_the_way_the_chair_rolls_on():
    monitor = CollisionMonitor(hallway(), CHAIR, PROFILE)
    poses = monitor.sweep((0.0, 0.0, 0.0), 0.0, 0.0, current=(1.2, 0.0))
    # the limiter's own S-curve, within a step or two of the formula's
    assert poses[-1, 0] == pytest.approx(stopping_distance(1.2, PROFILE.deceleration, PROFILE.jerk), abs=0.02)


def test_the_sweep_starts_from_the_limiter_as_it_is_and_leaves_it_so():
    """Handed the execution layer's limiter, the sweep goes on from its state, rates included
    (a chair speeding up goes on speeding up a while), and leaves that limiter untouched."""
    monitor = CollisionMonitor(hallway(half=6.0), CHAIR, PROFILE)
    limiter = MotionLimiter(PROFILE)
    for _ in range(30):
        limiter.step(1.67, 0.0, DT)
    state = limiter.velocity
    from_limiter = monitor.sweep((0.0, 0.0, 0.0), 0.0, 0.0, current=limiter)
    from_speed = monitor.sweep((0.0, 0.0, 0.0), 0.0, 0.0, current=state)
    assert limiter.velocity == state
    assert from_limiter[-1, 0] > from_speed[-1, 0] + 0.005


def test_open_floor_passes_every_command_untouched():
    monitor = CollisionMonitor(hallway(half=6.0), CHAIR, PROFILE)
    verdict = monitor.check((0.0, 0.0, 0.0), 1.67, 2.0, (1.67, 2.0))
    assert verdict.action is Action.PASS and (verdict.v, verdict.omega) == (1.67, 2.0)


def test_head_on_at_a_wall_is_limited_then_stopped_short_of_it():
    grid = hallway()
    monitor = CollisionMonitor(grid, CHAIR, PROFILE)
    # the chair turned to face the left wall, 0.9 m from it with its front
    pose = (0.0, HALF - 0.9 - CHAIR.footprint_front, math.pi / 2)
    verdict = monitor.check(pose, 1.67, 0.0, (1.67, 0.0))
    assert verdict.action in (Action.LIMIT, Action.STOP)
    poses = drive(monitor, pose, lambda t: (1.67, 0.0), 4.0)
    gaps = [wall_gap(p) for p in poses]
    assert min(gaps) > 0.0
    assert wall_gap(poses[-1]) < 0.3  # it got close: the monitor does not stop it early
    without = drive(None, pose, lambda t: (1.67, 0.0), 4.0)
    assert min(wall_gap(p) for p in without) < 0.0  # the same stick without it hits the wall


def test_a_chair_stopped_at_the_wall_can_always_back_and_turn_away():
    grid = hallway()
    monitor = CollisionMonitor(grid, CHAIR, PROFILE)
    pose = (0.0, HALF - 0.02 - CHAIR.footprint_front, math.pi / 2)  # 2 cm from the wall
    forward = monitor.check(pose, 0.5, 0.0)
    assert forward.action in (Action.LIMIT, Action.STOP) and (forward.v, forward.omega) == (0.0, 0.0)
    back = monitor.check(pose, -0.4, 0.0)
    assert back.action is Action.PASS and back.v == -0.4
    poses = drive(monitor, pose, lambda t: (-0.4, 0.0), 2.0)
    assert wall_gap(poses[-1]) > wall_gap(pose) + 0.5
    # turning away on the spot from a chair square to the wall: its front corners swing away
    # from the wall, so a turn the sweep shows gets no closer passes
    spun = drive(monitor, (0.0, HALF - 0.3 - CHAIR.footprint_front, math.pi / 2), lambda t: (0.0, -1.0), 1.0)
    assert spun[-1, 2] < math.pi / 2 - 0.3 and min(wall_gap(p) for p in spun) > 0.0


@settings(max_examples=25, deadline=None)
@given(y=st.floats(-0.3, 0.3), theta=st.floats(-1.2, 1.2),
       forward=st.floats(-0.6, 1.67), turn=st.floats(-2.0, 2.0),
       period=st.floats(0.25, 2.0), seed=st.integers(0, 2**16))
def test_whatever_the_stick_does_the_chair_never_touches_the_hallway(y, theta, forward, turn, period, seed):
    """A hostile stick: a push and turn that flip sign at random, every ``period`` s or so."""
    rng = np.random.default_rng(seed)
    flips = np.cumsum(rng.exponential(period, 40))
    signs = rng.choice([-1.0, 1.0], size=(41, 2))

    def stick(t):
        k = int(np.searchsorted(flips, t))
        return forward * (signs[k, 0] if forward < 0.6 else 1.0), turn * signs[k, 1]

    grid = hallway()
    monitor = CollisionMonitor(grid, CHAIR, PROFILE)
    start = (0.0, y, theta)
    if wall_gap(start) < 0.1:
        return  # a chair put against the wall: not this test's case
    poses = drive(monitor, start, stick, 6.0)
    assert min(wall_gap(p) for p in poses) > 0.0


def test_a_command_or_pose_that_is_not_finite_stops_the_chair():
    monitor = CollisionMonitor(hallway(), CHAIR, PROFILE)
    assert monitor.check((0.0, 0.0, 0.0), math.nan, 0.0).action is Action.STOP
    assert monitor.check((math.nan, 0.0, 0.0), 0.5, 0.0).action is Action.STOP


def test_its_settings_are_checked():
    with pytest.raises(ValueError, match="slowdown_margin"):
        MonitorConfig(stop_margin=0.1, slowdown_margin=0.05)
    with pytest.raises(ValueError):
        MonitorConfig(stop_margin=-0.1)
    assert issubclass(ConfigError, ValueError)


def test_a_creep_toward_the_wall_is_stopped_at_the_margin_not_let_through():
    monitor = CollisionMonitor(hallway(), CHAIR, PROFILE)
    pose = (0.0, HALF - 0.06 - CHAIR.footprint_front, math.pi / 2)  # 6 cm from the wall
    poses = drive(monitor, pose, lambda t: (0.003, 0.0), 20.0)  # 3 mm/s for 20 s: 6 cm
    assert min(wall_gap(p) for p in poses) > 0.0


def test_a_reversal_sweeps_the_way_the_chair_still_rolls():
    monitor = CollisionMonitor(hallway(), CHAIR, PROFILE)
    # rolling at 1 m/s toward the wall, 0.35 m short of it: backing off is asked
    pose = (0.0, HALF - 0.35 - CHAIR.footprint_front, math.pi / 2)
    verdict = monitor.check(pose, -0.3, 0.0, current=(1.0, 0.0))
    rolled = monitor.sweep(pose, 0.0, 0.0, current=(1.0, 0.0))
    assert verdict.clearance <= float(np.min(monitor.clearance(rolled))) + 1e-9
