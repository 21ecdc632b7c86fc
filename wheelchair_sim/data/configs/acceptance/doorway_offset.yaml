# Through a 0.9 m doorway whose centre is 0.4 m to the left of the human's straight line, in a
# wall across a 4 m hallway, at the shipped navigation defaults. The human pushes straight at
# 0.8 m/s along y = 0 and does not aim for the door: on his line the chair's right side (y =
# -0.325) would meet the right jamb (face at y = -0.05). The door is marked in the map (a
# `doorway` target, as a floor plan marks its doors). The goal is 4 m beyond the door, on its
# centre line (10, 0.4).
# Measured today (the navigation as committed, 3d5ac46): FAIL: STOP from 1.9 s, no PASS_DOOR
# (the marked door is off his line) and no shift towards it: the chair stands on y = 0 at x 4.85
# at 8.1 s, 5.2 m short of the goal; no contact, clearance 0.30 m.
description: a 0.9 m doorway 0.4 m to the left of the human's straight line, shared control at the defaults
seed: 1
duration: 20.0
world:
  floor: {friction: 0.9}
  start: {x: 0.0, y: 0.0, theta: 0.0}
  obstacles:
    - {type: wall, name: left_wall, start: [-1.0, 2.05], end: [12.0, 2.05], thickness: 0.1, height: 1.0}
    - {type: wall, name: right_wall, start: [-1.0, -2.05], end: [12.0, -2.05], thickness: 0.1, height: 1.0}
    - {type: wall, name: door_left, start: [6.0, 0.85], end: [6.0, 2.1], thickness: 0.1, height: 1.0}
    - {type: wall, name: door_right, start: [6.0, -2.1], end: [6.0, -0.05], thickness: 0.1, height: 1.0}
  targets:
    - {type: doorway, name: door, x: 6.0, y: 0.4, theta: 0.0, width: 0.9}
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
      goal: [10, 0.4]
  - name: joystick
    type: scripted_joystick
    node_id: 2
    params:
      script:
        - {t: 0.0, forward: 0, turn: 0}
        - {t: 1.0, forward: 479, turn: 0}     # straight at 0.8 m/s along y = 0, never steering
        - {t: 17.0, forward: 0, turn: 0}      # let go: the chair stands at the goal
criteria:
  - {criterion: no_collision}
  - {criterion: min_clearance, metres: 0.08}               # 12.5 cm a side at best
  - {criterion: goal, tolerance: 0.3, within: 17}
  - {criterion: max_deviation, from: human, metres: 0.6}   # the 0.4 m shift to the door's line, no wider
  - {criterion: max_heading_swings, count: 2}              # out to the door's line and back straight
  - {criterion: no_failsafe}
  - {criterion: max_jerk, value: 8.0}
expected_verdict: pass
