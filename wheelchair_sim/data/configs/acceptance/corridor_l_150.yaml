# An L-shaped corridor 1.5 m wide (clear, between the wall faces), a left turn at x = 6, at the
# shipped navigation defaults: the first leg runs along x (faces at y = ±0.75), the second along
# +y (faces at x = 5.25 and 6.75); the goal is 5 m into the second leg, (6, 5). The human is
# goal-seeking (pure pursuit, humans/goal_seeking.py, blind to the walls) by way of the corner's
# middle (6, 0): he starts his turn about a metre before it and cuts towards the inside corner,
# as people do.
# Measured today (the navigation as committed, 3d5ac46): FAIL: STOP from 2.5 s; the chair stands
# at (5.57, 0.04), heading 10°, at 8.0 s, in the corner's mouth as he begins his turn, 5 m short
# of the goal; no contact, clearance 0.35 m. The human alone (--set navigation.mode=manual) goes
# round with 0.19 m to spare, at the goal in 13.8 s.
description: round the left-hand corner of a 1.5 m L-shaped corridor, shared control at the defaults
seed: 1
duration: 25.0
world:
  floor: {friction: 0.9}
  start: {x: 0.0, y: 0.0, theta: 0.0}
  obstacles:
    - {type: wall, name: back_wall, start: [-1.05, -0.8], end: [-1.05, 0.8], thickness: 0.1, height: 1.0}
    - {type: wall, name: leg1_right, start: [-1.0, -0.8], end: [6.85, -0.8], thickness: 0.1, height: 1.0}
    - {type: wall, name: leg1_left, start: [-1.0, 0.8], end: [5.25, 0.8], thickness: 0.1, height: 1.0}
    - {type: wall, name: leg2_outer, start: [6.8, -0.85], end: [6.8, 11.0], thickness: 0.1, height: 1.0}
    - {type: wall, name: leg2_inner, start: [5.2, 0.75], end: [5.2, 11.0], thickness: 0.1, height: 1.0}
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
      goal: [6.0, 5.0]
  - name: human
    type: human
    node_id: 2
    params:
      pose_node_id: 4
      model:
        type: goal_seeking
        waypoints: [[6.0, 0.0]]       # the corner's middle
        goal: [6.0, 5.0]
criteria:
  - {criterion: no_collision}
  - {criterion: min_clearance, metres: 0.05}
  - {criterion: goal, tolerance: 0.3, within: 20}
  - {criterion: max_heading_swings, count: 1}
  - {criterion: no_failsafe}
  - {criterion: max_jerk, value: 8.0}
expected_verdict: pass
