# Through a 0.9 m doorway in a wall across a 4 m hallway, on the human's straight line, at the
# shipped navigation defaults: doorway.yaml's geometry (there the hallway is 3.9 m and the map
# finer, 2.5 cm and 7 discs) without any tuned deliberative setting. The door IS marked in the
# map (a `doorway` target, as a building's floor plan marks its doors, so PASS_DOOR can be
# recognised); doorway_085.yaml leaves its door unmarked. The chair is 0.65 m wide: 12.5 cm a
# side at best. The human pushes straight at 0.8 m/s.
# Measured today (the navigation as committed, 3d5ac46): FAIL: STOP at 2.5 s, PASS_DOOR (the
# marked door) from 3.3 s, yet the chair stands at x 5.08 at 8.7 s, 0.9 m before the door line,
# 4.9 m short of the goal; no contact, clearance 0.24 m; it rolls back briefly (-0.08 m/s) as it
# stops: jerk 70 m/s³. (doorway.yaml, tuned, passes.)
description: through a marked 0.9 m doorway in a wall across a 4 m hallway, shared control at the defaults
seed: 1
duration: 20.0
world:
  floor: {friction: 0.9}
  start: {x: 0.0, y: 0.0, theta: 0.0}
  obstacles:
    - {type: wall, name: left_wall, start: [-1.0, 2.05], end: [12.0, 2.05], thickness: 0.1, height: 1.0}
    - {type: wall, name: right_wall, start: [-1.0, -2.05], end: [12.0, -2.05], thickness: 0.1, height: 1.0}
    - {type: wall, name: door_left, start: [6.0, 0.45], end: [6.0, 2.1], thickness: 0.1, height: 1.0}
    - {type: wall, name: door_right, start: [6.0, -2.1], end: [6.0, -0.45], thickness: 0.1, height: 1.0}
  targets:
    - {type: doorway, name: door, x: 6.0, y: 0.0, theta: 0.0, width: 0.9}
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
      goal: [10, 0]
  - name: joystick
    type: scripted_joystick
    node_id: 2
    params:
      script:
        - {t: 0.0, forward: 0, turn: 0}
        - {t: 1.0, forward: 479, turn: 0}     # straight at 0.8 m/s, at the door's middle
        - {t: 17.0, forward: 0, turn: 0}      # let go: the chair stands at the goal
criteria:
  - {criterion: no_collision}
  - {criterion: min_clearance, metres: 0.08}               # 12.5 cm a side at best
  - {criterion: goal, tolerance: 0.3, within: 17}
  - {criterion: max_deviation, from: human, metres: 0.15}  # the door is on his line: no detour
  - {criterion: max_heading_swings, count: 1}
  - {criterion: no_failsafe}
expected_verdict: pass
