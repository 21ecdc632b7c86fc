"""The navigation math of Kelouwani 2013: the sequencer layer and its reference path.

Pure functions and classes on numpy arrays; no bus, no physics engine.

- ``reference``: B-spline sub-trajectory through way-points, sampled as reference
  configurations ``X^r(k) = [x, y, θ]`` every ``ΔT`` (paper §2.2).
- ``sequencer``: the finite-horizon LQ tracking law with the human's control signal as a known
  exogenous input (paper §2.2.1–2.2.2, eq. 1–19), its receding-horizon use, the ``R_a`` mode
  presets and the paper's kinematic model.
- ``human``: the human's joystick (body-frame ``v``, ``ω``) as world-frame rates ``U_h``.
"""
from wheelchair_sim.navigation.human import human_control_signal
from wheelchair_sim.navigation.reference import ReferencePath, nearest_heading, reference_configurations
from wheelchair_sim.navigation.sequencer import (
    Mode,
    Plan,
    Sequencer,
    kinematic_model,
    mode_weight,
    receding_horizon,
    solve,
    weight_from_confidence,
)

__all__ = [
    "Mode",
    "Plan",
    "ReferencePath",
    "Sequencer",
    "human_control_signal",
    "kinematic_model",
    "mode_weight",
    "nearest_heading",
    "receding_horizon",
    "reference_configurations",
    "solve",
    "weight_from_confidence",
]
