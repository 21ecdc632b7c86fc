"""Movers tracked from synthetic lidar sweeps: a person crossing a hallway is one track, a disc
of their size with their velocity; the hallway's walls, which the map holds, are none."""
import math

import numpy as np
import pytest

from wheelchair_sim.navigation.tracks import MoverTracker, TrackerConfig
from wheelchair_sim.config import ConfigError

BEARINGS = np.radians(np.arange(-135.0, 135.5, 1.0))  # the default lidar: 270° at 1°
WALLS = (1.5, -1.5)  # y of the hallway's walls, m (their faces)


def sweep(sensor, people, noise=0.01, seed=0, walls=WALLS):
    """End points of one sweep from ``sensor`` (x, y; facing +x) against the walls and the
    ``people`` ((x, y, radius) discs), ranges with Gaussian noise; NaN beyond 10 m."""
    rng = np.random.default_rng(seed)
    sx, sy = sensor
    c, s = np.cos(BEARINGS), np.sin(BEARINGS)
    ranges = np.full(len(BEARINGS), np.inf)
    for wall in walls:
        t = (wall - sy) / np.where(np.abs(s) > 1e-9, s, np.nan)
        ranges = np.where(t > 0, np.minimum(ranges, t), ranges)
    for px, py, radius in people:
        # |sensor + t·u − p| = radius: t² − 2 t (u·d) + |d|² − radius² = 0, d = p − sensor
        dx, dy = px - sx, py - sy
        b = c * dx + s * dy
        disc = b * b - (dx * dx + dy * dy - radius * radius)
        t = b - np.sqrt(np.where(disc >= 0, disc, np.nan))
        hit = (disc >= 0) & (t > 0)
        ranges = np.where(hit, np.minimum(ranges, np.where(hit, t, np.inf)), ranges)
    ranges = ranges + rng.normal(0.0, noise, len(ranges))
    ranges = np.where(ranges <= 10.0, ranges, np.nan)
    return np.column_stack([sx + ranges * c, sy + ranges * s])


def wall_clearance(x, y):
    return np.minimum(np.abs(np.asarray(y) - WALLS[0]), np.abs(np.asarray(y) - WALLS[1]))


def crossing(seconds=2.0, speed=1.0, sensor=(0.7, 0.0), start=-1.2):
    tracker = MoverTracker(wall_clearance)
    for k in range(int(seconds * 10) + 1):
        t = 0.1 * k
        person = (4.0, start + speed * t, 0.25)
        tracker.observe(t, sweep(sensor, [person], seed=k), sensor)
    return tracker


def test_a_person_crossing_is_one_mover_with_their_velocity_and_size():
    tracker = crossing()
    movers = tracker.movers(2.0)
    assert len(movers) == 1
    person = movers[0]
    assert math.hypot(person.vx - 0.0, person.vy - 1.0) <= 0.2
    assert math.hypot(person.x - 4.0, person.y - 0.8) <= 0.1
    assert 0.15 <= person.radius <= 0.35


def test_the_velocity_holds_from_the_first_half_second_on():
    tracker = crossing()
    late = [(vx, vy) for t, _, _, _, vx, vy in tracker.log if t >= 0.5]
    assert late and max(math.hypot(vx, vy - 1.0) for vx, vy in late) <= 0.2


def test_a_person_standing_still_is_no_mover():
    tracker = MoverTracker(wall_clearance)
    for k in range(20):
        tracker.observe(0.1 * k, sweep((0.7, 0.0), [(4.0, -1.2, 0.25)], seed=k), (0.7, 0.0))
    assert tracker.movers(2.0) == [] and len(tracker.tracks) == 1


def test_the_walls_the_map_holds_make_no_track():
    tracker = MoverTracker(wall_clearance)
    for k in range(10):
        belongs = tracker.observe(0.1 * k, sweep((0.7 + 0.08 * k, 0.0), [], seed=k), (0.7 + 0.08 * k, 0.0))
        assert not belongs.any()
    assert tracker.tracks == []


def test_a_wall_the_map_lacks_is_too_long_to_be_a_mover():
    tracker = MoverTracker(lambda x, y: np.full(np.shape(x), np.inf))  # the map knows nothing
    for k in range(10):
        tracker.observe(0.1 * k, sweep((0.7, 0.0), [], seed=k, walls=(1.5,)), (0.7, 0.0))
    assert tracker.movers(1.0) == []


def test_a_mover_s_echoes_are_named_and_a_track_unseen_is_dropped():
    tracker = crossing(seconds=1.0)
    points = sweep((0.7, 0.0), [(4.0, -0.1, 0.25)], seed=99)
    belongs = tracker.observe(1.1, points, (0.7, 0.0))
    assert belongs.any()
    hit = points[belongs]
    assert np.all(np.hypot(hit[:, 0] - 4.0, hit[:, 1] + 0.1) <= 0.3)
    for k in range(7):  # the person has gone: sweeps of the bare hallway
        tracker.observe(1.2 + 0.1 * k, sweep((0.7, 0.0), [], seed=k), (0.7, 0.0))
    assert tracker.tracks == []


def test_two_people_crossing_both_ways_are_two_tracks():
    tracker = MoverTracker(wall_clearance)
    for k in range(16):
        t = 0.1 * k
        people = [(3.5, -1.2 + t, 0.25), (6.0, 1.2 - t, 0.25)]
        tracker.observe(t, sweep((0.7, 0.0), people, seed=k), (0.7, 0.0))
    movers = sorted(tracker.movers(1.5), key=lambda m: m.x)
    assert len(movers) == 2
    assert abs(movers[0].vy - 1.0) <= 0.2 and abs(movers[1].vy + 1.0) <= 0.2


def test_bad_settings_name_the_field():
    from wheelchair_sim import config
    with pytest.raises(ConfigError, match="gate"):
        config.validate(TrackerConfig, {"gate": 0}, "tracks")
