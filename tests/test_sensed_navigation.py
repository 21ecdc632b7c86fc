"""The deliberative layer's obstacle knowledge from the chair's range sensors (lockstep, the
whole stack): an obstacle left out of the chair's map is seen and avoided."""
import pytest

from wheelchair_sim.config import ConfigError
from wheelchair_sim.runtime.lockstep import run_scenario
from wheelchair_sim.runtime.metrics import measure
from wheelchair_sim.runtime.scenario import load_scenario


@pytest.fixture(scope="module")
def unmapped():
    return {knowledge: run_scenario(load_scenario(
        "unmapped_obstacle", (f"navigation.deliberative.obstacles={knowledge}",)))
        for knowledge in ("sensed", "map")}


def test_an_obstacle_the_map_lacks_is_sensed_and_avoided(unmapped):
    result = unmapped["sensed"]
    report = measure(result)
    assert report.contact.collisions == 0 and report.contact.min_clearance_m >= 0.2
    assert report.goal.time_to_goal_s is not None
    navigation = result.node("navigation")
    assert navigation.lidar is not None and navigation.deliberative.detours
    assert navigation.deliberative.grid._sensed.any()


def test_with_the_map_alone_the_chair_knows_nothing_of_it_and_hits_it(unmapped):
    report = measure(unmapped["map"])
    assert report.contact.collided_with == ("obstacle",)
    assert unmapped["map"].node("navigation").deliberative.detours == []


def test_sensed_obstacles_need_range_sensors_on_the_plant():
    loaded = load_scenario("paper_obstacle", ("navigation.deliberative.obstacles=sensed",))
    with pytest.raises(ConfigError, match="range_sensors"):
        run_scenario(loaded)
