"""Scenario tests for your own suite: run a scenario in lockstep, get its verdict and figures.

    from wheelchair_sim.testing import MinClearance, NoCollision, run_scenario

    def test_the_chair_keeps_clear_of_the_obstacle_in_autonomous_mode():
        outcome = run_scenario("paper_obstacle", settings=["navigation.mode=autonomous"],
                               criteria=[NoCollision(), MinClearance(metres=0.3)])
        assert outcome.as_expected, outcome.metrics.verdict().text
        assert outcome.criterion("min_clearance").actual > 0.3

:func:`run_scenario` takes a shipped scenario's name, a scenario file, or a scenario built in
Python as the data a file holds (a ``dict``, with criteria as dicts or as the criterion
models below); ``settings`` are ``--set`` strings (``NODE.PARAM=VALUE``); ``criteria`` and
``expected_verdict`` replace the scenario's own. It returns a
:class:`~wheelchair_sim.runtime.suite.ScenarioOutcome`: ``passed`` (every criterion holds),
``as_expected`` (the verdict is the one the scenario expects), ``criteria`` (each with
``name``, ``expected``, ``actual``, ``ok``, ``text``), ``criterion(name)``, and ``metrics``
(:class:`~wheelchair_sim.runtime.metrics.RunMetrics`: clearance, goal, deviations,
failsafes, jerk, human disagreement, link statistics). A bad scenario raises
:class:`~wheelchair_sim.config.ConfigError` naming the field, before anything runs.
"""
from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import pydantic

from .config import ConfigError
from .runtime.criteria import (ExpectedFailsafe, GoalRegion, MaxDeviation, MaxHeadingSwings, MaxJerk, MinClearance,
                               NoCollision, NoFailsafe)
from .runtime.scenario import LoadedScenario, apply_settings, load_scenario, scenario_from_data
from .runtime.suite import ScenarioOutcome, run_outcome

__all__ = ["run_scenario", "load", "ScenarioOutcome", "ConfigError", "NoCollision", "MinClearance",
           "GoalRegion", "MaxDeviation", "NoFailsafe", "ExpectedFailsafe", "MaxJerk", "MaxHeadingSwings"]


def load(scenario: str | Path | dict | LoadedScenario, settings: Sequence[str] = (), *,
         criteria: Sequence[Any] | None = None, expected_verdict: str | None = None,
         seed: int | None = None, duration: float | None = None) -> LoadedScenario:
    """The scenario, validated, with the changes :func:`run_scenario` describes."""
    overrides: dict[str, Any] = {key: value for key, value in (
        ("seed", seed), ("duration", duration), ("expected_verdict", expected_verdict)) if value is not None}
    if criteria is not None:
        overrides["criteria"] = [c.model_dump(by_alias=True) if isinstance(c, pydantic.BaseModel) else c
                                 for c in criteria]
    if isinstance(scenario, LoadedScenario):
        if overrides or settings:
            raise ConfigError("a loaded scenario is run as it is: give its name, file or data to change it")
        return scenario
    if isinstance(scenario, dict):
        data = apply_settings({**scenario, **overrides}, tuple(settings))
        return scenario_from_data(data, "<scenario built in Python>")
    return load_scenario(scenario, tuple(settings), **overrides)


def run_scenario(scenario: str | Path | dict | LoadedScenario, settings: Sequence[str] = (), *,
                 criteria: Sequence[Any] | None = None, expected_verdict: str | None = None,
                 seed: int | None = None, duration: float | None = None,
                 out_dir: str | Path | None = None) -> ScenarioOutcome:
    """Run ``scenario`` in lockstep and judge it (see the module docstring); its files
    (bus log, metrics.json, ...) go to ``out_dir`` if given."""
    loaded = load(scenario, settings, criteria=criteria, expected_verdict=expected_verdict,
                  seed=seed, duration=duration)
    return run_outcome(loaded, Path(out_dir) if out_dir is not None else None)
