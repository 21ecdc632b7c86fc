"""The chair drives like a differential drive: straight, on the spot and on an arc.

Each test commands wheel speeds and compares the ground truth with the kinematics of an ideal
differential drive, using the radius and track read off the URDF.
"""
import math

import numpy as np
import pytest

from plant_support import drive, travelled


def test_straight_run_of_five_metres_at_rw_with_little_drift(make_plant):
    plant = make_plant()
    g = plant.geometry
    omega = 1.2 / g.wheel_radius  # 1.2 m/s
    settle = drive(plant, omega, omega, 2.0)
    run = []
    while travelled(settle[-1:] + run) < 5.0:
        run += drive(plant, omega, omega, 0.5)
    expected = g.wheel_radius * omega
    speed = travelled(run) / (run[-1].time - settle[-1].time)
    assert abs(speed - expected) / expected < 0.03, (speed, expected)
    lateral = max(abs(t.y) for t in settle + run)  # started on the x axis, heading along it
    assert lateral < 0.05, lateral
    assert run[-1].x > 5.0


def test_spin_in_place_turns_at_kinematic_rate_about_the_axle_centre(make_plant):
    plant = make_plant()
    g = plant.geometry
    left, right = -3.0, 3.0
    trace = drive(plant, left, right, 6.0)
    expected = g.wheel_radius * (right - left) / g.track
    settled = [t.omega for t in trace if t.time > 1.5]
    assert abs(np.mean(settled) - expected) / expected < 0.05, (np.mean(settled), expected)
    assert max(math.hypot(t.x, t.y) for t in trace) < 0.05
    # and it did turn: more than one and a half revolutions in six seconds
    heading = np.unwrap([t.theta for t in trace])
    assert heading[-1] - heading[0] > 3 * math.pi


def test_steady_arc_has_the_kinematic_radius(make_plant):
    plant = make_plant()
    g = plant.geometry
    left, right = 4.0, 6.0
    drive(plant, left, right, 2.0)
    trace = drive(plant, left, right, 6.0)
    points = np.array([(t.x, t.y) for t in trace])
    # least-squares circle: x² + y² = 2 a x + 2 b y + c
    design = np.c_[2 * points, np.ones(len(points))]
    a, b, c = np.linalg.lstsq(design, (points ** 2).sum(axis=1), rcond=None)[0]
    radius = math.sqrt(c + a * a + b * b)
    expected = g.track / 2 * (right + left) / (right - left)
    assert abs(radius - expected) / expected < 0.05, (radius, expected)
    # counter-clockwise: the right wheel is faster, the centre is on the left (+y)
    assert b > 0


def test_chair_turns_the_way_rep103_says(make_plant):
    """A faster right wheel turns the chair counter-clockwise (positive yaw, towards +y)."""
    plant = make_plant()
    trace = drive(plant, 3.0, 5.0, 2.0)
    assert trace[-1].theta > 0.3 and trace[-1].y > 0.05 and trace[-1].omega > 0


def test_a_tyre_without_grip_slips_and_the_encoders_overcount(make_plant):
    """Slip on demand: pulling away with the left wheel on a wet patch, the left wheel spins,
    so its encoder says more than the chair travelled, and the gripping right wheel alone
    pushes the chair round to the left."""
    plant = make_plant()
    plant.set_tyre_grip(left=0.02)
    trace = drive(plant, 6.0, 6.0, 1.5)
    left_angle, right_angle = plant.wheel_angles()
    left_path = left_angle * plant.geometry.wheel_radius
    assert left_path > travelled(trace) * 1.2
    assert trace[-1].theta > 0.05
    plant.set_tyre_grip(left=1.0)
    with pytest.raises(ValueError, match="tyre grip"):
        plant.set_tyre_grip(right=float("nan"))
