"""The B-spline reference path: through the way-points, arc-length spaced, heading continuous."""
from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import make_interp_spline

from wheelchair_sim.navigation import ReferencePath, reference_configurations

ZIGZAG = [(0, 0), (2, 1), (4, 0), (4, -3), (0, -3), (0.5, 0.5)]


def wrap(angle):
    return (np.asarray(angle) + np.pi) % (2 * np.pi) - np.pi


def test_the_path_passes_through_every_waypoint():
    path = ReferencePath(ZIGZAG)
    at_waypoints = path.configurations(path.waypoint_arc_lengths)
    np.testing.assert_allclose(at_waypoints[:, :2], np.array(ZIGZAG, dtype=float), atol=1e-9)
    assert path.waypoint_arc_lengths[0] == 0.0
    assert path.waypoint_arc_lengths[-1] == pytest.approx(path.length)


def test_arc_length_is_the_length_of_the_curve():
    # Independent: the same interpolating spline, measured as a polyline of 400 000 points.
    path = ReferencePath(ZIGZAG)
    points = np.array(ZIGZAG, dtype=float)
    u = np.concatenate([[0], np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))])
    spline = make_interp_spline(u, points, k=3, bc_type=([(2, np.zeros(2))], [(2, np.zeros(2))]))
    dense = spline(np.linspace(0, u[-1], 400_001))
    polyline = np.sum(np.linalg.norm(np.diff(dense, axis=0), axis=1))
    assert path.length == pytest.approx(polyline, rel=1e-8)


def test_a_straight_path_is_exact():
    X = reference_configurations([(1, 1), (4, 5)], dt=0.1, speed=0.5)  # length 5 m
    assert X.shape == (101, 3)
    np.testing.assert_allclose(X[:, :2], np.linspace([1, 1], [4, 5], 101), atol=1e-12)
    np.testing.assert_allclose(X[:, 2], np.arctan2(4, 3), atol=1e-12)


def test_stages_are_speed_times_dt_apart_along_the_path():
    path = ReferencePath(ZIGZAG)
    X = path.at_speed(0.5, 0.1)
    steps = np.linalg.norm(np.diff(X[:, :2], axis=0), axis=1)
    # Chords of a 5 cm arc with curvature below ~3 /m differ from it by < 1e-5 relative.
    np.testing.assert_allclose(steps[:-1], 0.05, rtol=1e-4)
    assert 0 < steps[-1] <= 0.05 + 1e-9  # the last step ends exactly on the final way-point
    np.testing.assert_allclose(X[-1, :2], ZIGZAG[-1], atol=1e-9)
    assert len(X) == int(np.ceil(path.length / 0.05)) + 1


def test_heading_is_the_direction_of_travel():
    X = ReferencePath(ZIGZAG).at_speed(0.2, 0.05)  # 1 cm stages
    travel = np.arctan2(np.diff(X[:, 1]), np.diff(X[:, 0]))
    midway = 0.5 * (X[1:, 2] + X[:-1, 2])
    assert np.max(np.abs(wrap(travel - midway))) < 1e-3


def test_heading_is_continuous_across_waypoints_and_full_turns():
    # One and a half counter-clockwise turns of a circle of radius 2: θ goes from π/2 to 3.5 π.
    angles = np.linspace(0, 3 * np.pi, 19)
    circle = 2 * np.column_stack([np.cos(angles), np.sin(angles)])
    path = ReferencePath(circle, start_heading=np.pi / 2, end_heading=3.5 * np.pi)
    X = path.at_speed(0.5, 0.1)
    assert np.max(np.abs(np.diff(X[:, 2]))) < 0.05  # no 2π jumps anywhere
    assert X[0, 2] == pytest.approx(np.pi / 2, abs=1e-9)
    assert X[-1, 2] == pytest.approx(3.5 * np.pi, abs=1e-9)
    assert path.length == pytest.approx(2 * 3 * np.pi, rel=1e-3)
    radii = np.linalg.norm(X[:, :2], axis=1)
    np.testing.assert_allclose(radii, 2.0, atol=5e-3)


def test_end_headings_set_the_tangents():
    path = ReferencePath([(0, 0), (5, 0)], start_heading=np.pi / 4, end_heading=-np.pi / 4)
    X = path.stages(50)
    assert X[0, 2] == pytest.approx(np.pi / 4, abs=1e-9)
    assert X[-1, 2] == pytest.approx(-np.pi / 4, abs=1e-9)
    assert np.max(X[:, 1]) > 0.1  # it bends to leave at 45°


def test_the_papers_sub_trajectory_between_two_waypoints():
    path = ReferencePath(ZIGZAG)
    sub = path.between_waypoints(2, 40)
    assert sub.shape == (41, 3)
    np.testing.assert_allclose(sub[0, :2], ZIGZAG[2], atol=1e-9)
    np.testing.assert_allclose(sub[-1, :2], ZIGZAG[3], atol=1e-9)
    steps = np.linalg.norm(np.diff(sub[:, :2], axis=0), axis=1)
    np.testing.assert_allclose(steps, steps.mean(), rtol=1e-3)  # equal arc-length spacing
    whole = path.stages(100)
    np.testing.assert_allclose(whole[[0, -1], :2], np.array(ZIGZAG)[[0, -1]], atol=1e-9)


def test_configurations_waypoints_may_carry_a_heading_column():
    with_heading = ReferencePath([(0, 0, 1.0), (1, 1, 2.0), (2, 0, 3.0)]).stages(10)
    without = ReferencePath([(0, 0), (1, 1), (2, 0)]).stages(10)
    np.testing.assert_array_equal(with_heading, without)


@pytest.mark.parametrize("waypoints, message", [
    ([(0, 0)], "shape"),
    ([(0, 0, 0, 0), (1, 1, 1, 1)], "shape"),
    ([(0, 0), (1, 1), (1, 1), (2, 0)], "coincide"),
    ([(0, 0), (np.nan, 1)], "NaN"),
])
def test_bad_waypoints_are_refused(waypoints, message):
    with pytest.raises(ValueError, match=message):
        ReferencePath(waypoints)


def test_bad_sampling_is_refused():
    path = ReferencePath(ZIGZAG)
    with pytest.raises(ValueError, match="speed"):
        path.at_speed(0.0, 0.1)
    with pytest.raises(ValueError, match="dt"):
        path.at_speed(1.0, -0.1)
    with pytest.raises(ValueError, match="M must"):
        path.stages(0)
    with pytest.raises(ValueError, match="way-point index"):
        path.between_waypoints(5, 10)
    with pytest.raises(ValueError, match="start_heading"):
        ReferencePath(ZIGZAG, start_heading=np.nan)


def test_a_measured_heading_is_brought_to_the_reference_branch():
    from wheelchair_sim.navigation import nearest_heading

    assert nearest_heading(-3.1, 3.1) == pytest.approx(-3.1 + 2 * np.pi)
    assert nearest_heading(0.2, 4 * np.pi) == pytest.approx(0.2 + 4 * np.pi)
    assert nearest_heading(1.0, 1.2) == 1.0
    np.testing.assert_allclose(nearest_heading(np.array([0.0, 3.0]), np.array([6.0, -3.0])),
                               [2 * np.pi, 3.0 - 2 * np.pi])
