"""The sonar ring and the lidar read what geometry worked out by hand says, within their noise.

Every expected range below is computed in the test from the mount, the ray's direction and the
obstacle's face or circle (a line or a quadratic), not by pybullet.
"""
import math

import numpy as np
import pytest

from wheelchair_sim.config import ConfigError, validate
from wheelchair_sim.nodes.base import Node
from wheelchair_sim.plant.chair import ChairSpec
from wheelchair_sim.plant.range_sensors import LidarConfig, RangeSensorsConfig, sonar_groups
from wheelchair_sim.plant.simulation import PlantConfig
from wheelchair_sim.plant.world import Mover, World
from wheelchair_sim.protocol.messages import Range, RangeStatus
from wheelchair_sim.runtime.lockstep import LockstepRun
from wheelchair_sim.runtime.scenario import scenario_from_data

SIGMA = 0.01  # m: both sensors' default noise
WITHIN = 5 * SIGMA
EXACT = {"sonar": {"dropout": 0.0}, "lidar": {"dropout": 0.0}}


def world_of(*obstacles, movers=()):
    return World.model_validate({"obstacles": list(obstacles), "movers": list(movers)})


def sensor_origin(plant, mount):
    """A mount (x, y, z, yaw in base_link) in the world: (x, y), heading."""
    t = plant.truth
    c, s = math.cos(t.theta), math.sin(t.theta)
    x, y, _, yaw = mount
    return np.array([t.x + c * x - s * y, t.y + s * x + c * y]), t.theta + yaw


def ray_to_wall(origin, heading, start, end, thickness, max_range):
    """Range along a ray to the near face of a wall (the segment start–end, ``thickness`` thick)."""
    start, end = np.asarray(start, float), np.asarray(end, float)
    along = (end - start) / np.linalg.norm(end - start)
    normal = np.array([-along[1], along[0]])
    if normal @ (origin - start) < 0:
        normal = -normal  # the face towards the ray's origin
    face = start + normal * thickness / 2
    d = np.array([math.cos(heading), math.sin(heading)])
    denominator = normal @ d
    if denominator >= 0:
        return math.inf
    r = (normal @ (face - origin)) / denominator
    along_wall = along @ (origin + r * d - face)
    inside = 0 <= along_wall <= np.linalg.norm(end - start)
    return r if inside and r <= max_range else math.inf


def ray_to_circle(origin, heading, centre, radius, max_range):
    d = np.array([math.cos(heading), math.sin(heading)])
    m = origin - np.asarray(centre, float)
    b, c = m @ d, m @ m - radius ** 2
    disc = b * b - c
    if disc < 0:
        return math.inf
    r = -b - math.sqrt(disc)
    return r if 0 <= r <= max_range else math.inf


def sonar_expected(plant, index, hit):
    """The nearest return of sonar ``index``'s fan of rays, ``hit(origin, heading)`` per ray."""
    config = plant.config.range_sensors.sonar
    origin, heading = sensor_origin(plant, plant.sonar_mounts[index])
    half = math.radians(config.beam_width_deg) / 2
    return min(hit(origin, heading + a) for a in np.linspace(-half, half, config.rays_per_beam))


def full_ring(plant):
    readings = {}
    for group in range(len(plant.sonar_groups)):
        scan = plant.sonar_scan(group)
        readings.update(zip(scan.beams, scan.ranges))
    return [readings[k] for k in range(len(plant.sonar_mounts))]


def assert_reads(measured, expected):
    if math.isinf(expected):
        assert math.isinf(measured), (measured, expected)
    else:
        assert abs(measured - expected) <= WITHIN, (measured, expected)


def test_every_lidar_beam_reads_a_wall_square_ahead_and_nothing_past_max_range(make_plant):
    wall = {"type": "wall", "name": "ahead", "start": [2.0, -20.0], "end": [2.0, 20.0], "thickness": 0.1}
    plant = make_plant(world_of(wall), range_sensors=EXACT)
    scan = plant.lidar_scan()
    origin, heading = sensor_origin(plant, plant.lidar_mount)
    bearings = plant.config.range_sensors.lidar.bearings()
    expected = [ray_to_wall(origin, heading + b, (2.0, -20.0), (2.0, 20.0), 0.1, 10.0) for b in bearings]
    for measured, wanted in zip(scan.ranges, expected):
        assert_reads(measured, wanted)
    assert scan.ranges[len(bearings) // 2] == pytest.approx(1.95 - 0.74, abs=WITHIN)  # straight ahead
    echoes = np.isfinite(scan.ranges)
    assert 0 < echoes.sum() < len(bearings)  # the wall runs out of range at about ±83°
    residuals = np.array(scan.ranges)[echoes] - np.array(expected)[echoes]
    assert np.std(residuals) == pytest.approx(SIGMA, rel=0.2)  # the noise is the configured one


def test_the_ring_reads_a_wall_at_an_angle_within_its_noise(make_plant):
    start, end = (1.0, -6.0), (4.0, 6.0)  # 76° to the chair's heading, crossing its path at 2.5 m
    wall = {"type": "wall", "name": "slant", "start": list(start), "end": list(end), "thickness": 0.2}
    plant = make_plant(world_of(wall), range_sensors=EXACT)
    readings = full_ring(plant)
    expected = [sonar_expected(plant, index, lambda o, h: ray_to_wall(o, h, start, end, 0.2, 3.0))
                for index in range(len(readings))]
    for measured, wanted in zip(readings, expected):
        assert_reads(measured, wanted)
    assert [k for k, r in enumerate(expected) if math.isfinite(r)] == [0, 1, 10, 11]  # the front four
    lidar = plant.lidar_scan()
    origin, heading = sensor_origin(plant, plant.lidar_mount)
    for b, measured in zip(plant.config.range_sensors.lidar.bearings(), lidar.ranges):
        assert_reads(measured, ray_to_wall(origin, heading + b, start, end, 0.2, 10.0))


def test_a_box_at_a_known_bearing_is_seen_by_the_lidar_beam_on_that_bearing(make_plant):
    plant = make_plant(world_of(), range_sensors=EXACT)
    origin, _ = sensor_origin(plant, plant.lidar_mount)
    bearing = math.radians(30)
    centre = origin + 2.0 * np.array([math.cos(bearing), math.sin(bearing)])
    plant.close()
    box = {"type": "box", "name": "crate", "x": float(centre[0]), "y": float(centre[1]),
           "size": [0.4, 0.4, 1.0], "yaw": bearing}  # a face square to the lidar, 1.8 m away
    plant = make_plant(world_of(box), range_sensors=EXACT)
    scan = np.array(plant.lidar_scan().ranges)
    bearings = np.degrees(plant.config.range_sensors.lidar.bearings())
    on_bearing = int(np.argmin(np.abs(bearings - 30)))
    assert scan[on_bearing] == pytest.approx(1.8, abs=WITHIN)
    seen = bearings[np.isfinite(scan)]
    half_angle = math.degrees(math.atan2(0.2, 1.8))  # the near face's edges, 6.3° either side
    assert seen.min() == pytest.approx(30 - half_angle, abs=0.6) and seen.max() == pytest.approx(30 + half_angle, abs=0.6)


def test_the_rings_readings_move_round_it_as_the_chair_turns(make_plant):
    post = {"type": "cylinder", "name": "post", "x": 2.81, "y": 0.0, "radius": 0.1, "height": 1.0}
    plant = make_plant(world_of(post), range_sensors=EXACT)

    def hit(origin, heading):
        return ray_to_circle(origin, heading, (2.81, 0.0), 0.1, 3.0)

    before = full_ring(plant)
    assert before[0] == pytest.approx(1.9, abs=WITHIN)  # on sonar 0's axis, 2 m from it
    assert all(math.isinf(r) for r in before[1:])
    plant.set_wheel_speeds(-3.0, 3.0)  # on the spot, counter-clockwise
    while plant.truth.theta < math.radians(80):
        plant.step()
    plant.stop()
    plant.step(240)
    after = full_ring(plant)
    for index, measured in enumerate(after):
        assert_reads(measured, sonar_expected(plant, index, hit))
    assert math.isinf(after[0])
    assert [k for k, r in enumerate(after) if math.isfinite(r)] in ([9], [9, 10], [8, 9], [10])  # now on the right


def test_dropouts_are_no_echo_at_their_rate_and_a_seed_repeats_every_reading(make_plant):
    wall = {"type": "wall", "name": "ahead", "start": [2.0, -20.0], "end": [2.0, 20.0]}
    sensors = {"sonar": {"dropout": 0.5}, "lidar": None}
    one, two = (make_plant(world_of(wall), range_sensors=sensors) for _ in range(2))
    readings = [one.sonar_scan(0).ranges[0] for _ in range(400)]
    assert 0.42 < np.mean(np.isinf(readings)) < 0.58
    assert [two.sonar_scan(0).ranges[0] for _ in range(400)] == readings
    other = make_plant(world_of(wall), range_sensors=sensors, seed=5)
    assert [other.sonar_scan(0).ranges[0] for _ in range(400)] != readings


def test_the_ring_fires_in_groups_of_sonars_apart():
    assert sonar_groups(12, 4) == ((0, 4, 8), (1, 5, 9), (2, 6, 10), (3, 7, 11))
    assert sonar_groups(8, 4) == ((0, 4), (1, 5), (2, 6), (3, 7))


def test_a_person_walks_their_path_and_the_lidar_sees_them_where_they_are(make_plant):
    person = Mover(name="person", path=((4.0, -1.2), (4.0, 1.2)), speed=1.0, start_time=1.0,
                   repeat="back_and_forth")
    assert person.position(0.0) == (4.0, -1.2)
    assert person.position(2.2) == pytest.approx((4.0, 0.0))
    assert person.position(3.4) == pytest.approx((4.0, 1.2))
    assert person.position(4.6) == pytest.approx((4.0, 0.0))  # on the way back
    assert person.model_copy(update={"repeat": "stop"}).position(9.0) == (4.0, 1.2)
    assert person.model_copy(update={"repeat": "loop"}).position(4.6) == pytest.approx((4.0, 0.0))

    plant = make_plant(world_of(movers=[person.model_dump()]), range_sensors=EXACT)
    ahead = plant.config.range_sensors.lidar.beam_count // 2
    assert math.isinf(plant.lidar_scan().ranges[ahead])  # still by the wall
    plant.step(round(2.2 / plant.dt))
    assert plant.lidar_scan().ranges[ahead] == pytest.approx(4.0 - 0.25 - 0.74, abs=WITHIN)
    assert plant.clearances()["person"] == pytest.approx(4.0 - 0.25 - 0.81, abs=0.05)


def test_a_range_frame_carries_a_group_and_says_which_slots_echoed():
    frame = Range.of(2, (1.234, math.inf))
    assert (frame.status_0, frame.status_1, frame.status_2) == \
        (RangeStatus.OK, RangeStatus.NO_ECHO, RangeStatus.ABSENT)
    assert frame.readings() == ((0, 1.234), (1, math.inf))
    assert math.isnan(Range.of(0, (math.nan,)).readings()[0][1])


class RangeListener(Node):
    subscribes = ("RANGE",)

    def __init__(self, name, node_id, context):
        super().__init__(name, node_id, context)
        self.frames = []

    def on_message(self, received):
        if isinstance(received.message, Range):
            self.frames.append((self.clock(), received.message))


def test_the_plant_node_sends_a_range_frame_per_group_on_the_dbc_period():
    data = {"seed": 1, "duration": 1.0,
            "world": {"obstacles": [{"type": "wall", "name": "ahead", "start": [2.0, -5.0],
                                     "end": [2.0, 5.0]}]},
            "nodes": [{"name": "plant", "type": "plant", "node_id": 3,
                       "params": {"plant": {"range_sensors": {"lidar": None}}}}]}
    run = LockstepRun(scenario_from_data(data))
    listener = RangeListener("listener", 9, run.context)
    run.add_node(listener)
    try:
        run.run()
        frames = [frame for _, frame in listener.frames]
        times = [time for time, _ in listener.frames]
    finally:
        run.close()
    assert 38 <= len(frames) <= 41  # 4 groups × 10 Hz for 1 s, every 25 ms
    assert np.diff(times) == pytest.approx(0.025, abs=0.005)
    assert [f.group for f in frames[:8]] == [0, 1, 2, 3, 0, 1, 2, 3]
    fronts = [f.range_0 for f in frames if f.group == 0 and f.status_0 is RangeStatus.OK]
    assert len(fronts) >= 8 and np.median(fronts) == pytest.approx(1.95 - 0.81, abs=WITHIN)


def test_one_seed_gives_one_bus_log_with_the_sensors_on(tmp_path):
    from wheelchair_sim.cli import main

    logs = []
    for run in ("one", "two"):
        code = main(["run", "paper_obstacle", "--duration", "2", "--quiet", "--out", str(tmp_path / run),
                     "--set", "plant.plant.range_sensors={}"])
        assert code in (0, 1)  # 1: the paper's verdict, B is not reached in 2 s
        logs.append((tmp_path / run / "bus.log").read_bytes())
    assert logs[0] == logs[1] and b" 483#" in logs[0]  # RANGE from the plant, node 3


def test_a_plan_of_one_frame_shows_the_rays(tmp_path):
    from PIL import Image

    from wheelchair_sim.cli import main
    from wheelchair_sim.plant import render

    out = tmp_path / "rays.png"
    assert main(["render", "configs/worlds/person_crossing.yaml", "--rays", "--at", "2", "-o", str(out),
                 "--width", "400", "--height", "300"]) == 0
    colours = {colour for _, colour in Image.open(out).convert("RGB").getcolors(400 * 300)}
    assert {render._SONAR, render._LIDAR, render._OCCUPIED, render._MOVER} <= colours


# -- bad input: one line naming the field ----------------------------------------------------

def test_a_sonar_mounted_inside_the_chair_is_refused_naming_it():
    with pytest.raises(ConfigError, match=r"sensors\.sonars\.1 at \(0\.3, 0, -0\.04\) m is inside the chair's frame"):
        validate(ChairSpec, {"sensors": {"sonars": [{"x": 0.81, "y": 0, "z": -0.04},
                                                    {"x": 0.3, "y": 0, "z": -0.04}]}}, "chair.yaml")
    with pytest.raises(ConfigError, match=r"sensors\.lidar .* inside the chair's occupant"):
        validate(ChairSpec, {"sensors": {"lidar": {"x": 0.15, "y": 0, "z": 0.5}}}, "chair.yaml")


def test_the_urdf_command_refuses_a_chair_with_a_sensor_inside_it(tmp_path, capsys):
    from wheelchair_sim.cli import main

    spec = tmp_path / "chair.yaml"
    spec.write_text("sensors:\n  lidar: {x: 0.0, y: 0.0, z: 0.0}\n")
    assert main(["urdf", "--spec", str(spec), "--output", str(tmp_path / "chair.urdf")]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and "sensors.lidar at (0, 0, 0) m is inside the chair's" in err
    assert not (tmp_path / "chair.urdf").exists()


@pytest.mark.parametrize("width", [0, 180, 200])
def test_a_beam_width_of_0_or_180_degrees_or_more_is_refused_naming_it(width):
    with pytest.raises(ConfigError, match=r"range_sensors\.sonar\.beam_width_deg"):
        validate(PlantConfig, {"range_sensors": {"sonar": {"beam_width_deg": width}}}, "plant.yaml")


@pytest.mark.parametrize("sensor, settings", [("lidar", {"rate_hz": 500}), ("sonar", {"rate_hz": 300}),
                                              ("sonar", {"rate_hz": 100, "groups": 4})])
def test_a_sensor_faster_than_the_physics_is_refused_naming_it(sensor, settings):
    with pytest.raises(ConfigError, match=rf"plant.yaml: range_sensors: .*{sensor}\.rate_hz .* the physics rate"):
        validate(PlantConfig, {"range_sensors": {sensor: settings}}, "plant.yaml")


def test_a_lidar_of_more_beams_than_one_ray_cast_takes_is_refused():
    with pytest.raises(ValueError, match="more than one ray cast takes"):
        LidarConfig(fov_deg=360, resolution_deg=0.02)


def test_bad_sensor_settings_in_a_run_exit_2_with_one_line(capsys):
    from wheelchair_sim.cli import main

    code = main(["run", "paper_obstacle", "--duration", "0.1", "--out", "/tmp/s15_never",
                 "--set", 'plant.plant={"range_sensors": {"sonar": {"beam_width_deg": 0}}}'])
    err = capsys.readouterr().err
    assert code == 2 and "Traceback" not in err
    assert "range_sensors.sonar.beam_width_deg" in err


def test_a_chair_without_sensor_links_cannot_have_range_sensors(tmp_path, make_plant):
    from wheelchair_sim.plant.chair import urdf_text

    bare = tmp_path / "bare.urdf"
    bare.write_text(urdf_text(ChairSpec(sensors={"enabled": False})))
    with pytest.raises(ConfigError, match="range_sensors.sonar: .* has no sonar links"):
        make_plant(range_sensors={}, urdf=str(bare))


def test_the_default_sensor_set_keeps_the_bus_under_40_percent_and_the_lidar_could_not():
    from wheelchair_sim.protocol import budget

    figures = budget.summary(range_sensors=RangeSensorsConfig())
    assert figures["load_500k"] == pytest.approx((550 + 40) * 135 / 500_000)
    assert figures["load_500k"] < budget.LOAD_LIMIT_500K
    assert figures["load_500k_with_lidar_on_can"] > budget.LOAD_LIMIT_500K
