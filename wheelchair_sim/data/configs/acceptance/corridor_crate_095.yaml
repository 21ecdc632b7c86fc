# A crate against the right-hand wall of a 1.4 m corridor (faces at y = ±0.7), 7 m on, on the
# human's line, leaving 0.95 m beside it, at the shipped navigation defaults
# (corridor_crate.yaml leaves 1.0 m with tuned settings). The crate is 0.6 m long and 0.45 m
# deep (y -0.7 to -0.25); on his line (y = 0) the chair's right side (y = -0.325) would meet it;
# beside it the 0.65 m chair has 15 cm a side. The human pushes straight at 0.8 m/s; the goal is
# (12, 0).
# Measured today (the navigation as committed, 3d5ac46): FAIL: STOP from 3.5 s; the chair stands
# on his line (y = 0) at x 5.57 at 9.0 s, its front 0.6 m short of the crate, 6.4 m short of the
# goal; no contact, clearance 0.33 m.
description: a crate against the right-hand wall of a 1.4 m corridor leaves 0.95 m, shared control at the defaults
seed: 1
duration: 22.0
world:
  floor: {friction: 0.9}
  start: {x: 0.0, y: 0.0, theta: 0.0}
  obstacles:
    - {type: wall, name: left_wall, start: [-1.0, 0.75], end: [14.0, 0.75], thickness: 0.1, height: 1.0}
    - {type: wall, name: right_wall, start: [-1.0, -0.75], end: [14.0, -0.75], thickness: 0.1, height: 1.0}
    - {type: box, name: crate, x: 7.0, y: -0.475, size: [0.6, 0.45, 0.8]}
nodes:
  - name: plant
    type: plant
    node_id: 3
    params:
      localization: {rate_hz: 2.0, position_sigma: 0.02, heading_sigma: 0.01}
  - {name: estimator, type: estimator, node_id: 4}
  - name: navigation
    type: navigation
    node_id: 1
    params:
      mode: shared
      goal: [12, 0]
  - name: joystick
    type: scripted_joystick
    node_id: 2
    params:
      script:
        - {t: 0.0, forward: 0, turn: 0}
        - {t: 1.0, forward: 479, turn: 0}     # straight at 0.8 m/s along y = 0, never steering
        - {t: 19.0, forward: 0, turn: 0}      # let go: the chair stands at the goal
criteria:
  - {criterion: no_collision}
  - {criterion: min_clearance, metres: 0.08}
  - {criterion: goal, tolerance: 0.3, within: 19}
  - {criterion: max_deviation, from: human, metres: 0.35}  # a shift to the left past the crate, no wider
  - {criterion: max_heading_swings, count: 2}
  - {criterion: no_failsafe}
  - {criterion: max_jerk, value: 8.0}
expected_verdict: pass
