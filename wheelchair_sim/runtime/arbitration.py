"""The figures that compare the navigation node's arbitrations on one scenario.

``navigation.arbitration`` is ``collaborative`` (Kelouwani 2013's LQ plan, the default) or
``blend`` (the baseline, linear policy blending, :mod:`wheelchair_sim.navigation.blending`);
``docs/shared_control.md`` says how they differ. :func:`arbitration_figures` reads one run's
(from :func:`~wheelchair_sim.runtime.metrics.measure` and its navigation controller);
:func:`compare_arbitrations` runs a scenario under each arbitration, in lockstep, and gives
both. Distances in m, times in s of simulated time; every value is plain JSON (None where the
run has none).
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

from .lockstep import RunResult, run_scenario
from .metrics import measure
from .scenario import load_scenario

ARBITRATIONS = ("collaborative", "blend")


@dataclass(frozen=True)
class ArbitrationFigures:
    """One run's comparison figures. ``max_alpha``: the largest robot's share a blended plan
    used (None under the collaborative plan, which has no such share); ``guard_cuts``: the
    plans the deliberative layer's guard cut short before an obstacle."""

    arbitration: str
    collisions: int | None
    min_clearance_m: float | None
    time_to_goal_s: float | None
    max_deviation_from_human_m: float | None
    guard_cuts: int
    max_alpha: float | None

    def as_dict(self) -> dict:
        return asdict(self)


def arbitration_figures(result: RunResult) -> ArbitrationFigures:
    """The comparison figures of a lockstep run with a navigation controller."""
    from ..nodes.navigation_node import NavigationNode  # noqa: PLC0415 (imported once a run has one)

    navigation = next((node for node in result.nodes.values() if isinstance(node, NavigationNode)), None)
    if navigation is None:
        raise ValueError(f"{result.scenario.source}: no navigation node, no arbitration to compare")
    report = measure(result)
    alphas = [t.signals.alpha for t in navigation.trace
              if t.signals is not None and t.signals.alpha is not None]
    contact = report.contact
    return ArbitrationFigures(
        navigation.config.arbitration,
        contact.collisions if contact is not None else None,
        contact.min_clearance_m if contact is not None else None,
        report.goal.time_to_goal_s, report.deviations.from_human_m, navigation.guard_cuts,
        round(max(alphas), 4) if alphas else None)


def arbitration_setting(loaded, arbitration: str) -> str:
    """The ``--set`` that chooses ``arbitration`` on ``loaded``'s navigation node (found by
    its type, whatever its name); a ValueError for a scenario without one."""
    name = next((entry.name for entry in loaded.scenario.nodes if entry.type == "navigation"), None)
    if name is None:
        raise ValueError(f"{loaded.source}: no navigation node, no arbitration to compare")
    return f"{name}.arbitration={arbitration}"


def compare_arbitrations(scenario: str, settings: tuple[str, ...] = (),
                         **overrides) -> dict[str, ArbitrationFigures]:
    """``scenario`` (a shipped name or a file) run once per arbitration, with the same node
    ``settings`` (``"navigation.mode=shared"``) and top-level ``overrides`` (``duration=…``)."""
    base = load_scenario(scenario, settings, **overrides)
    return {arbitration: arbitration_figures(run_scenario(load_scenario(
                scenario, (*settings, arbitration_setting(base, arbitration)), **overrides)))
            for arbitration in ARBITRATIONS}
