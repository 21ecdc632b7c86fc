"""Every random stream of a run comes from the scenario's one seed, keyed by node and stream."""
import itertools

import numpy as np
import pytest

from wheelchair_sim.nodes.base import RunContext
from wheelchair_sim.nodes.plant_node import PlantNode, PlantNodeConfig
from wheelchair_sim.estimation.fix_source import PoseFixSourceConfig
from wheelchair_sim import seeds
from wheelchair_sim.runtime.lockstep import SimClock

STREAMS = (seeds.SENSORS, seeds.LOCALISATION, seeds.impairment_stream("JOYSTICK"),
           seeds.impairment_stream(None))


def first_draws(seed, node_id, stream):
    return tuple(seeds.generator(seed, node_id, stream).integers(0, 2**63, 4).tolist())


def test_no_two_seeds_nodes_and_streams_share_a_stream():
    keys = list(itertools.product(range(6), range(1, 12), STREAMS))
    draws = {first_draws(*key) for key in keys}
    assert len(draws) == len(keys)
    # the old arithmetic collided here: seed + node_id and seed * 1000 + node_id
    for stream in STREAMS:
        assert first_draws(1, 3, stream) != first_draws(2, 2, stream)
    assert first_draws(0, 1001, seeds.LOCALISATION) != first_draws(1, 1, seeds.LOCALISATION)


def test_one_seed_node_and_stream_give_one_stream():
    assert first_draws(4, 3, seeds.SENSORS) == first_draws(4, 3, seeds.SENSORS)


@pytest.mark.parametrize("seed", [-1, 1.5, True, "1"])
def test_a_seed_must_be_a_non_negative_integer(seed):
    with pytest.raises(ValueError, match="non-negative integer"):
        seeds.seed_sequence(seed, 3, seeds.SENSORS)


def plant_streams(seed, node_id):
    """The plant node's IMU noise at rest and its first localisation fix, for run seed ``seed``."""
    config = PlantNodeConfig(localization=PoseFixSourceConfig(rate_hz=2.0))
    node = PlantNode("plant", node_id, RunContext(SimClock(), seed=seed), config)
    try:
        for _ in range(24):
            node.plant.step()
        imu = node.plant.imu_sample()
        fix = node.fix_source.poll(node.plant.truth)
        return (imu.yaw_rate, imu.accel_forward), (fix.x, fix.y, fix.theta)
    finally:
        node.close()


def test_plant_nodes_of_colliding_seeds_draw_other_noise():
    imu, fix = plant_streams(1, 3)
    other_imu, other_fix = plant_streams(2, 2)
    assert imu != other_imu and fix != other_fix
    assert plant_streams(1, 3) == (imu, fix)
    assert not np.allclose(imu, 0.0)  # there is noise to compare
