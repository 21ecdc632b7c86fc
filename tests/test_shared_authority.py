"""What "shared" leaves the human: the confidence → R_a curve and the human's authority.

The authority is the share of a human's push (held over the horizon, as the navigation node
plans) that reaches the plan's first stage (``human_authority``). It is computed from the LQ
law and checked against the batch KKT solution (``sequencer_batch.py``) and, for ``M = 1``,
against its closed form. ``docs/shared_control.md`` tabulates it.
"""
from __future__ import annotations

import numpy as np
import pytest

from sequencer_batch import batch_kkt
from wheelchair_sim.config import ConfigError, validate
from wheelchair_sim.navigation.authority import ConfidenceCurve, human_authority, weight_from_confidence
from wheelchair_sim.navigation.sequencer import MODE_LEVELS, Mode, Sequencer, kinematic_model, mode_weight
from wheelchair_sim.nodes.navigation_node import NavigationConfig

DT = 0.1
CONFIDENCES = np.linspace(0.0, 1.0, 101)


def authority(r_a: float, M: int) -> float:
    A, B_a, B_h = kinematic_model(DT)
    return float(human_authority(Sequencer(A, B_a, B_h, np.eye(3), r_a * np.eye(3), M))[0])


# ----------------------------------------------------------------------- the presets


def test_the_presets_are_kept():
    assert MODE_LEVELS == {Mode.AUTONOMOUS: 0.01, Mode.SHARED: 1.0, Mode.MANUAL: 1e6}
    np.testing.assert_array_equal(mode_weight("shared"), np.eye(3))


@pytest.mark.parametrize("curve", ["log_linear", "logistic"])
def test_no_confidence_is_manual_and_full_confidence_is_autonomous(curve):
    levels = ConfidenceCurve(curve=curve)
    assert levels.level(0.0) == pytest.approx(MODE_LEVELS[Mode.MANUAL], rel=1e-12)
    assert levels.level(1.0) == pytest.approx(MODE_LEVELS[Mode.AUTONOMOUS], rel=1e-12)


def test_the_default_curve_is_log_linear_through_the_shared_preset():
    levels = [ConfidenceCurve().level(c) for c in (0.0, 0.25, 0.5, 0.75, 1.0)]
    np.testing.assert_allclose(levels, [1e6, 1e4, 1e2, 1.0, 0.01], rtol=1e-12)
    np.testing.assert_allclose(weight_from_confidence(0.75), mode_weight("shared"), rtol=1e-12)


# ----------------------------------------------------------------------- monotone, configurable


@pytest.mark.parametrize("settings", [
    {},
    {"curve": "logistic"},
    {"curve": "logistic", "midpoint": 0.8, "steepness": 25.0},
    {"no_confidence": 100.0, "full_confidence": 0.5},
])
def test_more_confidence_always_lightens_the_penalty_on_the_anm(settings):
    curve = ConfidenceCurve(**settings)
    levels = np.array([curve.level(c) for c in CONFIDENCES])
    assert np.all(np.diff(levels) < 0.0)


def test_a_logistic_hands_over_around_its_midpoint():
    curve = ConfidenceCurve(curve="logistic", midpoint=0.5, steepness=10.0)
    log_levels = np.log10([curve.level(c) for c in CONFIDENCES])
    steps = -np.diff(log_levels)
    assert 0.45 <= CONFIDENCES[int(np.argmax(steps))] <= 0.55
    assert steps[0] < steps[50] / 20  # flat near no confidence


def test_the_curve_is_a_config_with_one_line_errors():
    curve = validate(ConfidenceCurve, {"curve": "logistic", "midpoint": 0.3}, "dl.confidence")
    assert curve.level(0.3) < curve.level(0.29)
    with pytest.raises(ConfigError, match="full_confidence .* must be below no_confidence"):
        validate(ConfidenceCurve, {"no_confidence": 0.01, "full_confidence": 1.0}, "dl.confidence")
    with pytest.raises(ConfigError, match="curve"):
        validate(ConfidenceCurve, {"curve": "cubic"}, "dl.confidence")
    with pytest.raises(ConfigError, match=r"confidence must be in \[0, 1\], got 1.5"):
        ConfidenceCurve().level(1.5)
    with pytest.raises(ConfigError, match="confidence must be a number"):
        weight_from_confidence("high")


# ----------------------------------------------------------------------- the human's authority


def test_authority_at_one_stage_is_the_closed_form():
    # M = 1: minimise |w + ΔT u|² + R |u|²  ⇒  U(0) = w · R / (R + ΔT²)
    for r_a in (0.01, 1.0, 1e6):
        assert authority(r_a, 1) == pytest.approx(r_a / (r_a + DT**2), rel=1e-12)


def test_authority_agrees_with_the_batch_solution():
    A, B_a, B_h = kinematic_model(DT)
    M, r_a = 30, 10.0
    sequencer = Sequencer(A, B_a, B_h, np.eye(3), r_a * np.eye(3), M)
    for j in range(3):
        push = np.eye(3)[j]
        _, U, _ = batch_kkt(A, B_a, B_h, np.eye(3), r_a * np.eye(3), np.zeros((M + 1, 3)), push, np.zeros(3))
        assert human_authority(sequencer)[j] == pytest.approx(U[0, j] / DT, abs=1e-10)
    assert np.ptp(human_authority(sequencer)) < 1e-12  # the same in x, y and θ


def test_a_heavier_penalty_on_the_anm_gives_the_human_more():
    for M in (10, 30, 100):
        shares = [authority(r_a, M) for r_a in (0.01, 0.1, 1.0, 10.0, 100.0, 1e4, 1e6)]
        assert all(a <= b + 1e-12 for a, b in zip(shares, shares[1:]))
        assert shares[0] < 0.01 and shares[-1] > 0.99


def test_a_longer_horizon_gives_the_human_less():
    # the held push drifts the plan off its reference by k·w at stage k: a longer horizon
    # sees more of that drift and cancels more of the push
    for r_a in (1.0, 10.0, 100.0):
        shares = [authority(r_a, M) for M in (1, 10, 30, 100, 300, 500)]
        assert all(a >= b - 1e-12 for a, b in zip(shares, shares[1:]))
    assert authority(1.0, 10) > 0.5 > authority(1.0, 30)


def test_shared_at_the_node_default_horizon_leaves_the_human_most_of_a_push():
    # M = 10 (docs/shared_control.md): at R_a = I the human keeps about 0.6 of a held push
    M = NavigationConfig().horizon
    assert M == 10
    assert 0.55 < authority(MODE_LEVELS[Mode.SHARED], M) < 0.7
