"""The navigation math of Kelouwani 2013: the three layers of the controller, without a bus.

Pure functions and classes on numpy arrays; no bus, no physics engine (the navigation node,
``wheelchair_sim.nodes.navigation_node``, puts them on CAN).

- ``deliberative``: the deliberative layer (paper §2.1): the maneuver on the human's line, the
  detour round what blocks it (to the line beyond), ``R_a`` from the confidence, the guard
  that cuts a plan short of an obstacle, and the problems that hold the chair (NO_PATH).
- ``waypoints``: way-points (a route or a detour) as the path the sequencer follows, the
  chair's progress along it, and the window of reference configurations ahead of the chair.
- ``occupancy``: what the DL knows of the obstacles: an occupancy grid of the world's static
  obstacles, open to sensed ones, with a conservative Euclidean distance field and inflation by
  the chair's footprint plus a safety margin.
- ``sensed``: the grid's sensed layer from range readings (sonar ring, lidar) and the pose:
  log-odds occupancy with the inverse range sensor model (Thrun, Burgard and Fox 2005), so
  obstacles the map does not know appear and disappear. Not yet used by the navigation node.
- ``planner``: collision-free way-points on that grid (A* with a clearance cost, line-of-sight
  post-smoothing), checked with the chair's footprint along the B-spline the sequencer follows;
  blocked or unreachable requests are outcomes with a message; the footprint's clearance by
  discs and by its outline.
- ``recognition``: the DL's maneuver recognition: a recursive Bayesian estimate over the
  candidate maneuvers from the human's demand, the human-only path, time to collision, the
  way round and the world's marked targets, with a confidence and hysteresis (derived in
  ``docs/deliberative.md``).
- ``reference``: B-spline sub-trajectory through way-points, sampled as reference
  configurations ``X^r(k) = [x, y, θ]`` every ``ΔT`` (paper §2.2).
- ``sequencer``: the sequencer layer: the finite-horizon LQ tracking law with the human's
  control signal as a known exogenous input (paper §2.2.1–2.2.2, eq. 1–19; derived in
  ``docs/sequencer.md``), its receding-horizon use, the ``R_a`` mode presets and the paper's
  kinematic model.
- ``goal``: the goal: the way in to it, the rest there, driving on after.
- ``guard``: the sequencer's plan cut short of obstacles and movers' ways.
- ``authority``: the authority curve: the DL's confidence → ``R_a``, held against a fast
  fall, and the human's authority under a law.
- ``navigator``, ``intent``, ``wayfinding``, ``hybrid_astar``, ``footprint``, ``cost_to_go``:
  the intent-driven deliberative layer and its SE(2) planner (``docs/navigator.md``,
  ``docs/planner.md``); ``collision_monitor``: the footprint swept along every command
  (``docs/collision_monitor.md``).
- ``blending``: the baseline arbitration the collaborative plan is compared with: linear
  policy blending (Dragan & Srinivasa 2013) of the autonomous sequencer's policy and the
  human's signal by a share α from the DL's confidence, rolled out on the paper's model.
- ``human``: the human's joystick (body-frame ``v``, ``ω``) as world-frame rates ``U_h``.
- ``execution``: the execution layer (paper §2.3): the plan in time, bounded by the human's
  demand, through the drive profile's limiter, to wheel speeds.
- ``tracking``: the pose tracking law the execution layer uses (Kanayama et al. 1990).
"""
from wheelchair_sim.navigation.human import human_control_signal
from wheelchair_sim.navigation.reference import ReferencePath, nearest_heading, reference_configurations
from wheelchair_sim.navigation.authority import ConfidenceCurve, human_authority, weight_from_confidence
from wheelchair_sim.navigation.sequencer import (
    Mode,
    Plan,
    Sequencer,
    kinematic_model,
    mode_weight,
    receding_horizon,
    solve,
)

__all__ = [
    "ConfidenceCurve",
    "Mode",
    "Plan",
    "ReferencePath",
    "Sequencer",
    "human_authority",
    "human_control_signal",
    "kinematic_model",
    "mode_weight",
    "nearest_heading",
    "receding_horizon",
    "reference_configurations",
    "solve",
    "weight_from_confidence",
]
