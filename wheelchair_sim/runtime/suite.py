"""A suite of scenarios: each run in lockstep, judged on its criteria, as a table and JUnit XML.

``wheelchair-sim suite [DIR|FILES...]`` (default: the shipped ``configs/scenarios/``) loads
every scenario first, so a bad file stops the suite before anything runs; then runs each in
lockstep (:func:`run_outcome`), judges it (:mod:`.criteria`) and prints one row a scenario
(:func:`table`): its verdict, the verdict it expects, and its figures. The exit status is 1 if
any verdict differs from its expectation.

``--junit FILE`` writes JUnit XML (:func:`junit_xml`), in the manner of CARLA ScenarioRunner's
result writer: a ``<testsuite>`` per scenario with one ``<testcase>`` per criterion
(``classname`` the scenario, ``name`` the criterion, ``<failure>`` with expected and actual
when it fails) and one ``verdict`` test case that fails when the verdict is not the one the
scenario expects. In a scenario that expects to fail, failing criteria are the expectation:
their test cases are ``<skipped>`` with what they found, and only ``verdict`` can fail.

``--compare`` runs each scenario with a navigation node twice, with the collaborative
planner and with linear policy blending (``navigation.arbitration``: ``docs/shared_control.md``),
and prints both side by side (:func:`comparison_table`).
"""
from __future__ import annotations

import math
import xml.etree.ElementTree as ElementTree
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

from ..config import ConfigError
from ..resources import config_path
from .criteria import CriterionResult, Judgement
from .metrics import RunMetrics, measure
from .scenario import SCENARIO_FOLDER, LoadedScenario, load_scenario, scenario_path


@dataclass(frozen=True)
class ScenarioOutcome:
    """One scenario run and judged: its ``name``, its ``metrics`` (with the judgement of its
    criteria), and the wall time the run took (s)."""

    name: str
    source: str
    metrics: RunMetrics
    wall_time: float

    @property
    def judgement(self) -> Judgement:
        return self.metrics.judgement

    @property
    def passed(self) -> bool:
        """Whether every criterion holds (the verdict)."""
        return self.judgement.passed

    @property
    def as_expected(self) -> bool:
        """Whether the verdict is the one the scenario expects."""
        return self.judgement.as_expected

    @property
    def criteria(self) -> tuple[CriterionResult, ...]:
        return self.judgement.criteria

    def criterion(self, name: str) -> CriterionResult:
        """The first criterion judged under ``name`` (``min_clearance``, ``no_collision(crate)``)."""
        for result in self.criteria:
            if result.name == name:
                return result
        raise KeyError(f"{self.name}: no criterion {name!r} (judged: "
                       f"{', '.join(r.name for r in self.criteria)})")


def scenario_files(paths: Sequence[str | Path]) -> list[Path]:
    """The scenario files of ``paths`` (folders: their ``*.yaml``, sorted; files and shipped
    names as given); none given: the shipped suite. A missing path is a ConfigError."""
    if not paths:
        paths = [config_path(SCENARIO_FOLDER)]
    files: list[Path] = []
    for path in map(Path, paths):
        if path.is_dir():
            found = sorted(path.glob("*.yaml"))
            if not found:
                raise ConfigError(f"{path}: no scenario files (*.yaml) in this folder")
            files.extend(found)
        elif path.suffix in (".yaml", ".yml") and not path.is_file():
            raise ConfigError(f"{path}: file not found")
        else:
            files.append(scenario_path(path))
    return files


def load_suite(paths: Sequence[str | Path], settings: tuple[str, ...] = ()) -> list[LoadedScenario]:
    """Every scenario of the suite loaded and validated, before any runs."""
    return [load_scenario(path, settings) for path in scenario_files(paths)]


def run_outcome(loaded: LoadedScenario, out_dir: Path | None = None, progress: bool = False) -> ScenarioOutcome:
    """``loaded`` run in lockstep (files in ``out_dir`` if given, with ``metrics.json``) and judged."""
    from .lockstep import run_scenario  # noqa: PLC0415

    result = run_scenario(loaded, out_dir, progress=progress)
    metrics = measure(result)
    if result.recorder is not None:
        result.recorder.write_metrics(metrics)
    return ScenarioOutcome(loaded.name, loaded.source, metrics, result.wall_time)


def run_suite(suite: Iterable[LoadedScenario], out_dir: Path | None = None, on_outcome=None) -> list[ScenarioOutcome]:
    """Each scenario run and judged in turn (its files in ``out_dir/NAME`` if given);
    ``on_outcome(outcome)`` is called as each finishes."""
    outcomes = []
    for loaded in suite:
        outcome = run_outcome(loaded, out_dir / loaded.name if out_dir is not None else None)
        outcomes.append(outcome)
        if on_outcome is not None:
            on_outcome(outcome)
    return outcomes


def _figure(value: float | None, unit: str, digits: int = 2) -> str:
    return "—" if value is None else f"{value:.{digits}f}{unit}"


def goal_time(outcome: ScenarioOutcome) -> float | None:
    """When the chair reached its goal: the navigation's goal, else the first goal criterion's
    region (a spot at a table, a stop short of a wall); None: not reached, or no goal."""
    if outcome.metrics.goal.time_to_goal_s is not None:
        return outcome.metrics.goal.time_to_goal_s
    return next((r.actual["time_s"] for r in outcome.criteria
                 if r.name == "goal" and isinstance(r.actual, dict)), None)


def row(outcome: ScenarioOutcome) -> str:
    """One line of the table: scenario, verdict, expected, agreement, figures."""
    m = outcome.metrics
    clearance = m.contact.min_clearance_m if m.contact is not None else None
    collisions = m.contact.collisions if m.contact is not None else 0
    failsafes = sorted({e.cause for e in m.failsafe_events if e.event == "braking"})
    mark = "ok" if outcome.as_expected else "UNEXPECTED"
    return (f"{outcome.name:<28} {outcome.judgement.verdict.upper():<5} "
            f"{'pass' if outcome.judgement.expected else 'fail':<8} {mark:<10} "
            f"{collisions:>4} {_figure(clearance, ' m'):>8} {_figure(goal_time(outcome), ' s', 1):>8} "
            f"{', '.join(failsafes) or '—'}")


HEADER = (f"{'scenario':<28} {'verdict':<5} {'expected':<8} {'':<10} {'hits':>4} {'clear':>8} "
          f"{'goal':>8} failsafes")


def table(outcomes: Sequence[ScenarioOutcome]) -> str:
    """The suite as a table (:data:`HEADER`, a :func:`row` a scenario), then :func:`findings`."""
    return "\n".join([HEADER, *map(row, outcomes), findings(outcomes)])


def findings(outcomes: Sequence[ScenarioOutcome]) -> str:
    """Each criterion of each scenario whose verdict is not as expected, and a line counting
    the scenarios that are."""
    lines = []
    for outcome in outcomes:
        if not outcome.as_expected:
            lines.append(f"{outcome.name}: verdict {outcome.judgement.verdict}, expected "
                         f"{'pass' if outcome.judgement.expected else 'fail'}")
            for result in outcome.criteria:
                lines.append(f"    {'ok  ' if result.ok else 'FAIL'} {result.name}: {result.text}")
    unexpected = sum(not o.as_expected for o in outcomes)
    lines.append(f"{len(outcomes)} scenarios: {len(outcomes) - unexpected} as expected"
                 + (f", {unexpected} NOT" if unexpected else ""))
    return "\n".join(lines)


def junit_xml(outcomes: Sequence[ScenarioOutcome]) -> str:
    """The suite as JUnit XML (see the module docstring)."""
    suites = ElementTree.Element("testsuites", name="wheelchair_sim suite")
    total = failures = skipped = 0
    for outcome in outcomes:
        suite = ElementTree.SubElement(suites, "testsuite", name=outcome.name,
                                       time=f"{outcome.wall_time:.3f}")
        cases = failed = skips = 0
        for result in outcome.criteria:
            case = ElementTree.SubElement(suite, "testcase", classname=outcome.name, name=result.name,
                                          time="0")
            cases += 1
            if not result.ok and outcome.judgement.expected:
                failure = ElementTree.SubElement(case, "failure", message=result.text,
                                                 type="criterion")
                failure.text = f"expected: {result.expected!r}\nactual: {result.actual!r}"
                failed += 1
            elif not result.ok:
                ElementTree.SubElement(case, "skipped", message=f"the scenario expects to fail: {result.text}")
                skips += 1
        case = ElementTree.SubElement(suite, "testcase", classname=outcome.name, name="verdict",
                                      time=f"{outcome.wall_time:.3f}")
        cases += 1
        if not outcome.as_expected:
            expected = "pass" if outcome.judgement.expected else "fail"
            failure = ElementTree.SubElement(
                case, "failure", type="verdict",
                message=f"verdict {outcome.judgement.verdict}, expected {expected}")
            failure.text = "\n".join(f"{'ok' if r.ok else 'FAIL'} {r.name}: {r.text}" for r in outcome.criteria)
            failed += 1
        suite.set("tests", str(cases))
        suite.set("failures", str(failed))
        suite.set("errors", "0")
        suite.set("skipped", str(skips))
        total, failures, skipped = total + cases, failures + failed, skipped + skips
    suites.set("tests", str(total))
    suites.set("failures", str(failures))
    suites.set("errors", "0")
    suites.set("skipped", str(skipped))
    ElementTree.indent(suites)
    return ElementTree.tostring(suites, encoding="unicode", xml_declaration=True) + "\n"


def junit_target(path: str | Path) -> Path:
    """The ``--junit`` path, checked before anything runs: its folder must exist."""
    path = Path(path)
    if path.is_dir():
        raise ConfigError(f"--junit {path}: is a folder; give a file name")
    if not path.parent.is_dir():
        raise ConfigError(f"--junit {path}: no folder {path.parent}")
    return path


# -- collaborative planning against policy blending ------------------------------------------

def comparable(loaded: LoadedScenario) -> bool:
    """Whether the scenario has a navigation node (one whose arbitration can be chosen)."""
    return any(entry.type == "navigation" for entry in loaded.scenario.nodes)


def compare_suite(paths: Sequence[str | Path], on_outcome=None,
                  settings: tuple[str, ...] = ()) -> list[tuple[str, dict[str, ScenarioOutcome]]]:
    """Each scenario with a navigation node run with each arbitration, with ``settings``
    (``--set``) applied to every run (all validated first)."""
    from .arbitration import ARBITRATIONS, arbitration_setting  # noqa: PLC0415 (a run without --compare needs no controller)

    pairs = []
    for path in scenario_files(paths):
        base = load_scenario(path, settings)
        if not comparable(base):
            continue
        pairs.append((base.name, {arbitration: load_scenario(path, (*settings, arbitration_setting(base, arbitration)))
                                  for arbitration in ARBITRATIONS}))
    compared = []
    for scenario, runs in pairs:
        outcomes = {arbitration: run_outcome(loaded) for arbitration, loaded in runs.items()}
        compared.append((scenario, outcomes))
        if on_outcome is not None:
            on_outcome(scenario, outcomes)
    return compared


def comparison_table(compared: Sequence[tuple[str, dict[str, ScenarioOutcome]]]) -> str:
    """Collaborative against blending, scenario by scenario: collisions, minimum clearance
    (m), time to goal (s), human disagreement (m/s RMS, see :mod:`.metrics`); and the totals."""
    from .arbitration import ARBITRATIONS  # noqa: PLC0415

    head = f"{'scenario':<28}" + "".join(f" | {a:^30}" for a in ARBITRATIONS)
    sub = f"{'':<28}" + " | {:>4} {:>7} {:>7} {:>9}".format("hits", "clear", "goal", "disagree") * len(ARBITRATIONS)
    lines = [head, sub]
    totals = {a: [0, 0, []] for a in ARBITRATIONS}  # collisions, goals reached, clearances
    for scenario, outcomes in compared:
        cells = []
        for arbitration in ARBITRATIONS:
            m = outcomes[arbitration].metrics
            hits = m.contact.collisions if m.contact is not None else 0
            clearance = m.contact.min_clearance_m if m.contact is not None else None
            reached = goal_time(outcomes[arbitration])
            cells.append(f" | {hits:>4} {_figure(clearance, '', 2):>7} {_figure(reached, '', 1):>7} "
                         f"{_figure(m.human_disagreement, '', 3):>9}")
            totals[arbitration][0] += hits
            totals[arbitration][1] += reached is not None
            if clearance is not None and math.isfinite(clearance):
                totals[arbitration][2].append(clearance)
        lines.append(f"{scenario:<28}" + "".join(cells))
    for arbitration in ARBITRATIONS:
        hits, goals, clearances = totals[arbitration]
        least = f"{min(clearances):.2f} m" if clearances else "—"
        lines.append(f"{arbitration}: {hits} collision(s), {goals} of {len(compared)} goals reached, "
                     f"least clearance {least}")
    return "\n".join(lines)
