"""What a scenario expects of its run: pass criteria, judged on the run's metrics.

A scenario lists its criteria, in the manner of CARLA's ScenarioRunner (each criterion a test
with an expected and an actual value, the run's verdict their conjunction), and may say that
it expects the verdict to be a failure (the human alone hits the obstacle)::

    criteria:
      - {criterion: no_collision}                       # optional: obstacle: crate
      - {criterion: min_clearance, metres: 0.2}
      - {criterion: goal, tolerance: 0.3, within: 30}   # position: the navigation's goal
      - {criterion: goal, position: [20, 0], tolerance: 0.1, heading: 0, heading_tolerance: 0.1}
      - {criterion: max_deviation, from: human, metres: 1.5}   # or from: plan
      - {criterion: no_failsafe}
      - {criterion: failsafe, cause: JOYSTICK_LINK}     # expected: a failsafe, with its cause
      - {criterion: max_jerk, value: 8.0}               # m/s³
      - {criterion: max_heading_swings, count: 2}       # the heading swung back at most twice
    expected_verdict: pass                              # or fail

Each criterion is a model of its own, the list a union discriminated by ``criterion``, so an
unknown name, a negative tolerance or a misspelt field is refused with its path
(``scenario.yaml: criteria.1.tolerance: ...``) before anything runs. A scenario without
criteria is judged by :func:`default_criteria`: no collision, and its goal reached if it has
one (what ``wheelchair-sim run`` has always checked).

:func:`judge` gives a :class:`Judgement`: one :class:`CriterionResult` per criterion
(``name``, ``expected``, ``actual``, ``ok``, and a line for people), the verdict, the expected
verdict, and whether the two agree; its :meth:`~Judgement.as_dict` goes into ``metrics.json``.
Distances in m, times in s of simulated time, headings in rad, jerk in m/s³; the actual values
come from :mod:`.metrics` (ground truth, never the bus).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Annotated, Any, Literal, Union

import numpy as np
import pydantic

from ..config import ConfigError, StrictConfig
from ..protocol.messages import FailsafeCause

if TYPE_CHECKING:
    from .lockstep import RunResult
    from .metrics import RunMetrics

GOAL_TOLERANCE = 0.3  # m, the goal region's radius where a scenario does not give one

_finite = pydantic.confloat(allow_inf_nan=False)


class NoCollision(StrictConfig):
    """No contact with any obstacle (or, with ``obstacle``, with that one)."""

    criterion: Literal["no_collision"] = "no_collision"
    obstacle: str | None = pydantic.Field(None, description="only contact with this obstacle counts")


class MinClearance(StrictConfig):
    """The chair never came closer than ``metres`` to any obstacle."""

    criterion: Literal["min_clearance"] = "min_clearance"
    metres: pydantic.confloat(ge=0.0, allow_inf_nan=False)


class GoalRegion(StrictConfig):
    """The chair reached the goal region (a disc of ``tolerance`` round ``position``, with its
    heading within ``heading_tolerance`` of ``heading`` if one is given), by ``within`` s."""

    criterion: Literal["goal"] = "goal"
    position: tuple[_finite, _finite] | None = pydantic.Field(
        None, description="m, world frame; None: the navigation node's goal")
    tolerance: pydantic.confloat(gt=0.0, allow_inf_nan=False) = GOAL_TOLERANCE
    heading: _finite | None = pydantic.Field(None, description="rad, world frame; None: any")
    heading_tolerance: pydantic.confloat(gt=0.0, le=math.pi, allow_inf_nan=False) = 0.2
    within: pydantic.confloat(gt=0.0, allow_inf_nan=False) | None = pydantic.Field(
        None, description="s of simulated time; None: by the end of the run")


class MaxDeviation(StrictConfig):
    """The chair never got farther than ``metres`` from the human's path (``from: human``, the
    path the stick alone would have driven) or from the plan (``from: plan``, the execution
    layer's reference at the same instant)."""

    model_config = pydantic.ConfigDict(populate_by_name=True)

    criterion: Literal["max_deviation"] = "max_deviation"
    from_: Literal["human", "plan"] = pydantic.Field(alias="from")
    metres: pydantic.confloat(ge=0.0, allow_inf_nan=False)


class NoFailsafe(StrictConfig):
    """The controller went through no failsafe stop."""

    criterion: Literal["no_failsafe"] = "no_failsafe"


class ExpectedFailsafe(StrictConfig):
    """The controller stopped the chair on a failsafe of ``cause`` (a failsafe scenario)."""

    criterion: Literal["failsafe"] = "failsafe"
    cause: str

    @pydantic.field_validator("cause")
    @classmethod
    def _known(cls, value: str) -> str:
        names = [cause.name for cause in FailsafeCause if cause is not FailsafeCause.NONE]
        if value not in names:
            raise ValueError(f"unknown failsafe cause {value!r}; known: {', '.join(names)}")
        return value


class MaxJerk(StrictConfig):
    """The chair's forward jerk never exceeded ``value`` (m/s³; see :mod:`.metrics`)."""

    criterion: Literal["max_jerk"] = "max_jerk"
    value: pydantic.confloat(gt=0.0, allow_inf_nan=False)


class MaxHeadingSwings(StrictConfig):
    """The chair's heading swung back (by more than 0.3 rad from a turning point) at most
    ``count`` times (``heading_swings``, see :mod:`.metrics`): no oscillation."""

    criterion: Literal["max_heading_swings"] = "max_heading_swings"
    count: pydantic.conint(ge=0)


Criterion = Annotated[Union[NoCollision, MinClearance, GoalRegion, MaxDeviation, NoFailsafe,
                            ExpectedFailsafe, MaxJerk, MaxHeadingSwings],
                      pydantic.Field(discriminator="criterion")]


@dataclass(frozen=True)
class CriterionResult:
    """One criterion judged: its ``name`` (with what it concerns: ``no_collision(crate)``),
    the ``expected`` and ``actual`` values (plain JSON), whether it holds, and a line."""

    name: str
    expected: Any
    actual: Any
    ok: bool
    text: str


@dataclass(frozen=True)
class Judgement:
    """A run's criteria judged; ``passed`` is their conjunction, ``expected`` the verdict the
    scenario expects (True: pass), ``as_expected`` whether the run gave it."""

    criteria: tuple[CriterionResult, ...]
    expected: bool = True

    @property
    def passed(self) -> bool:
        return all(result.ok for result in self.criteria)

    @property
    def as_expected(self) -> bool:
        return self.passed == self.expected

    @property
    def verdict(self) -> str:
        return "pass" if self.passed else "fail"

    def failed(self) -> tuple[CriterionResult, ...]:
        return tuple(result for result in self.criteria if not result.ok)

    def as_dict(self) -> dict:
        """The judgement's part of ``metrics.json``."""
        return {"verdict": self.verdict, "expected_verdict": "pass" if self.expected else "fail",
                "as_expected": self.as_expected,
                "criteria": [{"name": r.name, "expected": r.expected, "actual": r.actual, "ok": r.ok}
                             for r in self.criteria]}


def default_criteria(metrics: RunMetrics) -> tuple:
    """What a scenario without criteria is judged by: no collision, and the goal reached if
    the run has one."""
    criteria: list = [NoCollision(criterion="no_collision")]
    if metrics.goal.position is not None:
        criteria.append(GoalRegion(criterion="goal"))
    return tuple(criteria)


def check_goals(criteria, has_goal: bool, source: str) -> None:
    """A goal criterion without a position needs the run's navigation goal: refused, naming
    the criterion, when the scenario has none."""
    for index, criterion in enumerate(criteria):
        if isinstance(criterion, GoalRegion) and criterion.position is None and not has_goal:
            raise ConfigError(f"{source}: criteria.{index}.position: the scenario's navigation "
                              "node has no goal; give the goal region's position")


def judge(result: RunResult, metrics: RunMetrics, criteria=None, expected: bool = True) -> Judgement:
    """The run's ``criteria`` (None: :func:`default_criteria`) judged on its ``metrics``."""
    criteria = default_criteria(metrics) if criteria is None else tuple(criteria)
    return Judgement(tuple(_judge(criterion, result, metrics) for criterion in criteria), expected)


def _judge(criterion, result: RunResult, metrics: RunMetrics) -> CriterionResult:
    contact = metrics.contact
    if isinstance(criterion, NoCollision):
        if contact is None:
            return _unmeasured("no_collision", 0)
        if criterion.obstacle is None:
            n = contact.collisions
            return CriterionResult("no_collision", 0, n, n == 0,
                                   "no contact" if n == 0 else
                                   f"{n} collision(s) with {', '.join(contact.collided_with)}")
        hit = criterion.obstacle in contact.collided_with
        return CriterionResult(f"no_collision({criterion.obstacle})", False, hit, not hit,
                               f"{'touched' if hit else 'did not touch'} {criterion.obstacle}")
    if isinstance(criterion, MinClearance):
        if contact is None:
            return _unmeasured("min_clearance", criterion.metres)
        clearance = contact.min_clearance_m
        ok = clearance is None or clearance >= criterion.metres
        return CriterionResult("min_clearance", criterion.metres, clearance, ok,
                               f"{contact.clearance_text} (at least {criterion.metres:.2f} m)")
    if isinstance(criterion, GoalRegion):
        return _goal(criterion, result, metrics)
    if isinstance(criterion, MaxDeviation):
        actual = (metrics.deviations.from_human_m if criterion.from_ == "human"
                  else metrics.deviations.from_plan_m)
        name = f"max_deviation(from {criterion.from_})"
        if actual is None:
            return CriterionResult(name, criterion.metres, None, False,
                                   f"no {criterion.from_} path to compare with")
        return CriterionResult(name, criterion.metres, actual, actual <= criterion.metres,
                               f"{actual:.3f} m from the {criterion.from_}'s path (at most "
                               f"{criterion.metres:.3f} m)" if criterion.from_ == "human" else
                               f"{actual:.3f} m from the plan (at most {criterion.metres:.3f} m)")
    if isinstance(criterion, NoFailsafe):
        stops = sorted({e.cause for e in metrics.failsafe_events if e.event == "braking"})
        return CriterionResult("no_failsafe", [], stops, not stops,
                               "no failsafe stop" if not stops else f"failsafe stop(s): {', '.join(stops)}")
    if isinstance(criterion, ExpectedFailsafe):
        stops = [e for e in metrics.failsafe_events if e.event == "braking" and e.cause == criterion.cause]
        first = stops[0].time_s if stops else None
        return CriterionResult(f"failsafe({criterion.cause})", criterion.cause,
                               criterion.cause if stops else None, bool(stops),
                               f"{criterion.cause} failsafe stop at {first:.2f} s" if stops else
                               f"no {criterion.cause} failsafe stop")
    if isinstance(criterion, MaxJerk):
        jerk = metrics.max_jerk
        if jerk is None:
            return _unmeasured("max_jerk", criterion.value)
        return CriterionResult("max_jerk", criterion.value, jerk, jerk <= criterion.value,
                               f"jerk {jerk:.2f} m/s³ (at most {criterion.value:.2f})")
    if isinstance(criterion, MaxHeadingSwings):
        swings = metrics.heading_swings
        if swings is None:
            return _unmeasured("max_heading_swings", criterion.count)
        return CriterionResult("max_heading_swings", criterion.count, swings, swings <= criterion.count,
                               f"{swings} heading swing(s) (at most {criterion.count})")
    raise TypeError(f"not a criterion: {criterion!r}")


def _goal(criterion: GoalRegion, result: RunResult, metrics: RunMetrics) -> CriterionResult:
    position = criterion.position if criterion.position is not None else metrics.goal.position
    expected = {"position": list(position) if position is not None else None,
                "tolerance": criterion.tolerance, "within": criterion.within}
    if criterion.heading is not None:
        expected |= {"heading": criterion.heading, "heading_tolerance": criterion.heading_tolerance}
    if position is None or metrics.chair is None:
        return CriterionResult("goal", expected, None, False, "no goal and no chair to judge")
    if criterion.position is None and criterion.heading is None and criterion.tolerance == metrics.goal.tolerance_m:
        reached = metrics.goal.time_to_goal_s  # measured already, on the same region
        return _goal_result(criterion, position, expected, reached)
    from .metrics import truth_array  # noqa: PLC0415 (metrics imports this module)

    truth = truth_array(result)  # rows: t, x, y, theta
    near = np.hypot(truth[:, 1] - position[0], truth[:, 2] - position[1]) <= criterion.tolerance
    if criterion.heading is not None:
        off = np.abs(np.remainder(truth[:, 3] - criterion.heading + math.pi, 2 * math.pi) - math.pi)
        near &= off <= criterion.heading_tolerance
    reached = round(float(truth[np.argmax(near), 0]), 3) if near.any() else None
    return _goal_result(criterion, position, expected, reached)


def _goal_result(criterion: GoalRegion, position, expected: dict, reached: float | None) -> CriterionResult:
    ok = reached is not None and (criterion.within is None or reached <= criterion.within)
    where = f"({position[0]:g}, {position[1]:g}) ± {criterion.tolerance:g} m" + (
        f", heading {criterion.heading:g} ± {criterion.heading_tolerance:g} rad" if criterion.heading is not None else "")
    text = (f"goal {where} reached in {reached:.1f} s" if reached is not None else f"goal {where} not reached")
    if reached is not None and not ok:
        text += f", later than {criterion.within:g} s"
    return CriterionResult("goal", expected, {"time_s": reached}, ok, text)


def _unmeasured(name: str, expected: Any) -> CriterionResult:
    return CriterionResult(name, expected, None, False, "nothing measured (no plant in this run)")
