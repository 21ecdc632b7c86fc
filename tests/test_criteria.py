"""A scenario's criteria: validated with the file, judged on the run, into metrics.json and the
verdict; a scenario may expect to fail."""
import json

import numpy as np

import pytest

from wheelchair_sim.config import ConfigError
from wheelchair_sim.nodes.navigation_node import Signals, Trace
from wheelchair_sim.nodes.plant_node import TruthSample
from wheelchair_sim.plant.simulation import GroundTruth
from wheelchair_sim.runtime import metrics
from wheelchair_sim.runtime.lockstep import run_scenario
from wheelchair_sim.resources import config_path
from wheelchair_sim.runtime.scenario import load_scenario


def paper(tmp_path, criteria, expected="pass", settings=()):
    """The paper's scenario with ``criteria`` written into a copy of its file."""
    import yaml

    data = yaml.safe_load(config_path("scenarios/paper_obstacle.yaml").read_text())
    data |= {"world": str(config_path("worlds/open_floor.yaml")), "criteria": criteria,
             "expected_verdict": expected}
    path = tmp_path / "paper_with_criteria.yaml"
    path.write_text(yaml.safe_dump(data))
    return load_scenario(path, settings)


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    folder = tmp_path_factory.mktemp("criteria")
    criteria = [{"criterion": "no_collision"}, {"criterion": "no_collision", "obstacle": "obstacle"},
                {"criterion": "min_clearance", "metres": 0.5},
                {"criterion": "min_clearance", "metres": 0.9},
                {"criterion": "goal", "tolerance": 0.3, "within": 30},
                {"criterion": "goal", "position": [20, 0], "tolerance": 0.3, "within": 20},
                {"criterion": "goal", "position": [20, 0], "tolerance": 0.5, "heading": 0.0,
                 "heading_tolerance": 0.1},
                {"criterion": "goal", "position": [20, 0], "tolerance": 0.5, "heading": 3.14,
                 "heading_tolerance": 0.1},
                {"criterion": "max_deviation", "from": "human", "metres": 2.0},
                {"criterion": "max_deviation", "from": "plan", "metres": 0.01},
                {"criterion": "no_failsafe"},
                {"criterion": "failsafe", "cause": "JOYSTICK_LINK"},
                {"criterion": "max_jerk", "value": 20.0},
                {"criterion": "max_heading_swings", "count": 0}]
    shared = run_scenario(paper(folder, criteria), folder / "shared")
    manual = run_scenario(paper(folder, [{"criterion": "no_collision"}], "fail",
                                ("navigation.mode=manual",)), folder / "manual")
    return shared, manual


def test_each_criterion_is_judged_with_its_expected_and_actual_value(runs):
    report = metrics.measure(runs[0])
    judged = report.judgement.criteria
    assert [(r.name, r.ok) for r in judged] == [
        ("no_collision", True), ("no_collision(obstacle)", True),
        ("min_clearance", True), ("min_clearance", False),
        ("goal", True), ("goal", False),  # reached at 27.2 s: not within 20 s
        ("goal", True), ("goal", False),  # facing +x at B, not −x
        ("max_deviation(from human)", True), ("max_deviation(from plan)", False),
        ("no_failsafe", True), ("failsafe(JOYSTICK_LINK)", False), ("max_jerk", True),
        ("max_heading_swings", False)]  # out round the obstacle and back: two swings
    clearance = judged[2]
    assert clearance.expected == 0.5 and clearance.actual == report.contact.min_clearance_m
    assert 0.5 < clearance.actual < 0.9
    assert judged[4].actual["time_s"] == report.goal.time_to_goal_s > 20
    assert judged[12].actual == report.max_jerk
    assert judged[13].actual == report.heading_swings >= 2
    assert not report.judgement.passed and not report.verdict().passed
    assert "FAIL: " in report.verdict().text and "later than 20 s" in report.verdict().text


def test_metrics_json_holds_every_criterion_and_the_new_figures(runs):
    document = json.loads(runs[0].recorder.write_metrics(metrics.measure(runs[0])).read_text())
    assert len(document["criteria"]) == 14
    assert document["heading_swings"] >= 2 and document["heading_swings_per_s"] > 0
    assert all(set(c) == {"name", "expected", "actual", "ok"} for c in document["criteria"])
    assert document["verdict"] == "fail" and document["expected_verdict"] == "pass"
    assert document["as_expected"] is False
    assert 0 < document["max_jerk"] < 20 and 0 < document["human_disagreement"] < 0.5
    assert document["path_length_m"] > 20
    links = document["links"]["navigation"]
    assert any(name.startswith("JOYSTICK from") for name in links)


def test_a_scenario_expected_to_fail_that_fails_is_as_expected(runs):
    report = metrics.measure(runs[1])
    assert report.contact.collisions > 0
    assert not report.judgement.passed and report.judgement.as_expected
    verdict = report.verdict()
    assert verdict.passed and verdict.text.startswith("FAIL: ") and "(as expected)" in verdict.text


def test_without_criteria_the_run_must_not_collide_and_must_reach_its_goal():
    judged = metrics.judge(None, metrics.RunMetrics(
        10.0, metrics.ChairPath(1.0, metrics.Pose(0, 0, 0)), metrics.Contact(0, (), None),
        metrics.Goal((5.0, 0.0), None)))
    assert [(r.name, r.ok) for r in judged.criteria] == [("no_collision", True), ("goal", False)]


def test_jerk_and_disagreement_are_what_their_definitions_give():
    # v = t²/2 then held, over 20 Hz samples: a = t, jerk 1 m/s³ (finite differences give
    # that exactly for a parabola), then the step to a = 0 at 1 s: a jerk of 1 m/s² in 0.05 s
    def speed(t):
        return t * t / 2 if t <= 1.0 else 0.5 + (t - 1.0) * 1.0 if t <= 1.5 else 1.0

    samples = [TruthSample(GroundTruth(time=k * 0.05, x=0, y=0, theta=0, v=speed(k * 0.05),
                                       v_lateral=0, omega=0, roll=0, pitch=0), (0, 0), 1.0)
               for k in range(40)]
    assert metrics.max_jerk(samples[:20]) == pytest.approx(1.0, abs=1e-6)
    assert metrics.max_jerk(samples) == pytest.approx(1.0 / 0.05, rel=1e-6)  # a: 1 → 0 at 1.5 s
    assert metrics.max_jerk(samples[:2]) is None
    trace = [Trace(0.0, None, (0, 0), None, signals=Signals((1, 0, 0), (0, 0.3, 0), (1, 0.3, 0), None, 1.0)),
             Trace(0.02, None, (0, 0), None, signals=Signals((1, 0, 0), (0, 0.4, 0), (1, 0.4, 0), None, 1.0)),
             Trace(0.04, None, (0, 0), None)]
    assert metrics.human_disagreement(trace) == pytest.approx(((0.09 + 0.16) / 2) ** 0.5, abs=1e-4)
    assert metrics.human_disagreement(trace[2:]) is None


@pytest.mark.parametrize("criterion, field, message", [
    ({"criterion": "no_such_thing"}, "criteria.0", "no_such_thing"),
    ({"criterion": "goal", "tolerance": -0.5}, "criteria.0.tolerance", "greater than 0"),
    ({"criterion": "min_clearance"}, "criteria.0.metres", "required"),
    ({"criterion": "failsafe", "cause": "BORED"}, "criteria.0.cause", "unknown failsafe cause"),
    ({"criterion": "max_deviation", "from": "moon", "metres": 1}, "criteria.0.from", "human"),
    ({"criterion": "max_jerk", "value": float("nan")}, "criteria.0.value", "finite"),
])
def test_a_bad_criterion_is_refused_naming_the_file_and_field(tmp_path, criterion, field, message):
    with pytest.raises(ConfigError) as error:
        paper(tmp_path, [criterion])
    assert "paper_with_criteria.yaml" in str(error.value)
    assert field in str(error.value) and message in str(error.value)


def test_a_goal_criterion_needs_a_goal(tmp_path):
    import yaml

    data = yaml.safe_load(config_path("scenarios/joystick_drive.yaml").read_text())
    data["world"] = str(config_path(data["world"])) if isinstance(data.get("world"), str) else data.get("world", {})
    data["criteria"] = [{"criterion": "no_collision"}, {"criterion": "goal"}]
    path = tmp_path / "no_goal.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ConfigError, match=r"no_goal.yaml: criteria.1.position: .*no goal"):
        load_scenario(path)


def test_the_scenario_a_run_writes_reads_back_with_the_same_criteria(runs):
    """A run's scenario.yaml (what a replay runs) keeps every criterion as the file gave it."""
    written = load_scenario(runs[0].recorder.out_dir / "scenario.yaml")
    assert written.scenario.criteria == runs[0].scenario.scenario.criteria
    assert written.scenario.expected_verdict == "pass"
    manual = load_scenario(runs[1].recorder.out_dir / "scenario.yaml")
    assert manual.scenario.expected_verdict == "fail"


def test_heading_swings_count_the_turns_back_beyond_the_hysteresis_only():
    t = np.linspace(0.0, 10.0, 201)  # 20 Hz
    assert metrics.heading_swings(0.05 * np.sin(2 * np.pi * 2 * t)) == 0  # a 2 Hz zig-zag
    assert metrics.heading_swings(np.minimum(t * 0.5, 1.0)) == 0  # one turn, held
    assert metrics.heading_swings(np.where(t < 5, t * 0.2, 1.0 - (t - 5) * 0.2)) == 1  # and back
    swings = metrics.heading_swings(0.8 * np.sin(2 * np.pi * 0.4 * t))  # ±0.8 rad at 0.4 Hz
    assert swings == 8  # a turning point every 1.25 s from 0.625 s on, each left by 1.6 rad
    wrapped = np.angle(np.exp(1j * (np.pi - 0.1 + 0.5 * np.sin(2 * np.pi * 0.2 * t))))
    assert metrics.heading_swings(wrapped) == 4  # across ±π as well: turning points at 1.25, 3.75, 6.25, 8.75 s
