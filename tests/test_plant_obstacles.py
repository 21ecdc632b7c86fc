"""Obstacles: the chair's clearance to them shrinks as it nears, and touching one is reported."""
import math

import numpy as np
import pybullet as pb
import pytest

from wheelchair_sim.plant.world import World, load_world
from wheelchair_sim.resources import config_path


def world_with(*obstacles):
    return World.model_validate({"obstacles": list(obstacles)})


def test_driving_into_a_box_is_a_contact_with_that_box(make_plant):
    world = world_with(
        {"type": "box", "name": "crate", "x": 2.5, "y": 0.0, "size": [0.4, 1.0, 0.8]},
        {"type": "cylinder", "name": "post", "x": 1.0, "y": 2.0, "radius": 0.1, "height": 1.2},
        {"type": "wall", "name": "side_wall", "start": [-1, -1.5], "end": [5, -1.5]},
    )
    plant = make_plant(world)
    clearances, touched_at = [], None
    plant.set_wheel_speeds(5.0, 5.0)
    for _ in range(round(4.0 / plant.dt)):
        plant.step()
        clearances.append(plant.clearances())
        if touched_at is None and plant.contacts():
            touched_at = plant.truth.x
    assert touched_at is not None, "the chair never touched the crate"
    assert {contact.obstacle for contact in plant.contacts()} == {"crate"}
    # the motors push the chair against it: more than 100 N in all
    assert sum(contact.normal_force for contact in plant.contacts()) > 100
    # the footrest (frame front, 0.80 m ahead of the axle) meets the crate's face at x = 2.3
    assert touched_at + 0.80 == pytest.approx(2.3, abs=0.05)
    to_crate = [c["crate"] for c in clearances]
    before_contact = to_crate[: to_crate.index(min(to_crate))]
    assert all(a >= b - 1e-4 for a, b in zip(before_contact, before_contact[1:])), "not shrinking"
    assert to_crate[0] == pytest.approx(2.3 - 0.80, abs=0.02)
    assert min(to_crate) <= 0.005
    # the others stay where they are: the wall 1.5 m to the right (seat half-width 0.325)
    assert clearances[-1]["side_wall"] == pytest.approx(1.5 - 0.05 - 0.325, abs=0.01)
    assert plant.min_clearance() == pytest.approx(min(clearances[-1].values()))


def test_far_obstacles_report_infinite_clearance(make_plant):
    plant = make_plant(world_with({"type": "box", "name": "far", "x": 40, "y": 0, "size": [1, 1, 1]}),
                       clearance_range=5.0)
    assert plant.clearances() == {"far": math.inf}
    assert plant.contacts() == []


def test_an_empty_world_has_no_clearance_to_report(make_plant):
    plant = make_plant()
    assert plant.min_clearance() == math.inf


def test_the_chair_starts_where_the_world_says(make_plant):
    world = World.model_validate({"start": {"x": 1.5, "y": -2.0, "theta": math.pi / 2}})
    truth = make_plant(world).truth
    assert (truth.x, truth.y, truth.theta) == pytest.approx((1.5, -2.0, math.pi / 2), abs=2e-3)


@pytest.mark.parametrize("world_name", ["demo", "dining_room", "person_crossing"])
def test_the_least_clearance_is_every_obstacles_least_wherever_the_chair_goes(make_plant, world_name):
    """min_clearance asks about the nearest obstacles first and stops where none can be nearer:
    its figure is the least of every obstacle's, exactly, moving people included."""
    plant = make_plant(load_world(config_path(f"worlds/{world_name}.yaml")))
    rng = np.random.default_rng(7)
    for k in range(120):
        if k % 20 == 0:
            plant.set_wheel_speeds(*rng.uniform(-6.0, 8.0, 2))
        plant.step(12)
        assert plant.min_clearance() == min(plant.clearances().values(), default=math.inf)


def test_the_least_clearance_is_exact_when_the_chair_has_gone_far_since_the_last(make_plant):
    """min_clearance looks first near its last figure; read seldom, with the chair driven
    nearer and further than it looks, it finds the same figure out to the clearance range."""
    plant = make_plant(load_world(config_path("worlds/demo.yaml")))
    # curving towards the left wall, then backing away from it faster than the first look
    for left, right in [(4.0, 8.0)] * 3 + [(-8.0, -4.0)] * 6:
        plant.set_wheel_speeds(left, right)
        plant.step(60)
        assert plant.min_clearance() == min(plant.clearances().values(), default=math.inf)


def test_a_shorter_closest_point_query_reports_the_same_points_nearer_than_it(make_plant):
    """What min_clearance's shorter queries rely on in pybullet: asking only out to a distance
    leaves out the pairs of shapes further off and reports the rest exactly as a query out to
    the clearance range does."""
    plant = make_plant(load_world(config_path("worlds/dining_room.yaml")))
    reach = plant.config.clearance_range
    rng = np.random.default_rng(3)
    for k in range(40):
        if k % 8 == 0:
            plant.set_wheel_speeds(*rng.uniform(-6.0, 8.0, 2))
        plant.step(15)
        for body in plant.obstacles:
            full = [(point[3], point[4], point[8])
                    for point in pb.getClosestPoints(plant.chair, body, reach, physicsClientId=plant.client)]
            if not full:
                continue
            nearest = min(distance for *_, distance in full)
            for distance in (min(nearest + extra, reach) for extra in (1e-6, 1e-3, 0.2)):
                short = [(point[3], point[4], point[8]) for point in
                         pb.getClosestPoints(plant.chair, body, distance, physicsClientId=plant.client)]
                assert sorted(short) == sorted(p for p in full if p[2] <= distance)
