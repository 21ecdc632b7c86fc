# Through a 0.85 m doorway (clear opening between the jambs) in a wall across a 4 m hallway, on
# the human's straight line, at the shipped navigation defaults (no tuned deliberative
# settings). The door is NOT marked in the map (no `doorway` target: a map drawn from a scan or
# a plan without door marks); doorway_090.yaml marks its door. The chair is 0.65 m wide: 10 cm a
# side at best. The human pushes straight at 0.8 m/s.
# Measured today (the navigation as committed, 3d5ac46): FAIL: the recognizer says STOP from
# 2.5 s; the chair drives on at 0.8 m/s and stands at x 4.85 at 8.1 s, its front 0.3 m short of
# the door wall, 5.15 m short of the goal; no contact, clearance 0.36 m.
description: through an unmarked 0.85 m doorway in a wall across a 4 m hallway, shared control at the defaults
seed: 1
duration: 20.0
world:
  floor: {friction: 0.9}
  start: {x: 0.0, y: 0.0, theta: 0.0}
  obstacles:
    - {type: wall, name: left_wall, start: [-1.0, 2.05], end: [12.0, 2.05], thickness: 0.1, height: 1.0}
    - {type: wall, name: right_wall, start: [-1.0, -2.05], end: [12.0, -2.05], thickness: 0.1, height: 1.0}
    - {type: wall, name: door_left, start: [6.0, 0.425], end: [6.0, 2.1], thickness: 0.1, height: 1.0}
    - {type: wall, name: door_right, start: [6.0, -2.1], end: [6.0, -0.425], thickness: 0.1, height: 1.0}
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
  - {criterion: min_clearance, metres: 0.05}               # 10 cm a side at best
  - {criterion: goal, tolerance: 0.3, within: 17}
  - {criterion: max_deviation, from: human, metres: 0.15}  # the door is on his line: no detour
  - {criterion: max_heading_swings, count: 1}
  - {criterion: no_failsafe}
expected_verdict: pass
