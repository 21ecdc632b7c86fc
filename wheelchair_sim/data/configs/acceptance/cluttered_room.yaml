# A furnished living room, 8 × 6 m inside (faces at x = -1 and 7, y = ±3), entered through a
# 1.2 m opening in the west wall (the chair starts 1 m inside), at the shipped navigation
# defaults: six pieces of furniture, every passage between them at least 1.2 m. A dining table
# (1.2 × 0.8 m) at (3, 0.2) with a dining chair (0.45 m square) tucked in on either long side
# stands on the human's line; a sofa against the north wall, a plant pot (cylinder, 0.25 m) at
# (5.5, 1.4), a cabinet against the south wall. The human pushes straight at the goal (5.8, 0)
# across the room at 0.8 m/s and never steers: on his line he meets the table, its south chair
# just beyond.
# Measured today (the navigation as committed, 3d5ac46): FAIL: AVOID_RIGHT from 2.1 s but no
# detour laid (the plan stays on his line); the chair stands at x 1.25 at 3.6 s, its front
# 0.35 m from the table, STOP from 3.9 s, 4.55 m short of the goal; no contact. The human alone
# (--set navigation.mode=manual) hits the table at 3.7 s.
description: across a furnished 8 x 6 m room, the human pushing straight at the goal, shared control at the defaults
seed: 1
duration: 25.0
world:
  floor: {friction: 0.9}
  start: {x: 0.0, y: 0.0, theta: 0.0}
  obstacles:
    - {type: wall, name: west_wall_north, start: [-1.05, 0.6], end: [-1.05, 3.1], thickness: 0.1, height: 1.0}
    - {type: wall, name: west_wall_south, start: [-1.05, -3.1], end: [-1.05, -0.6], thickness: 0.1, height: 1.0}
    - {type: wall, name: east_wall, start: [7.05, -3.1], end: [7.05, 3.1], thickness: 0.1, height: 1.0}
    - {type: wall, name: north_wall, start: [-1.1, 3.05], end: [7.1, 3.05], thickness: 0.1, height: 1.0}
    - {type: wall, name: south_wall, start: [-1.1, -3.05], end: [7.1, -3.05], thickness: 0.1, height: 1.0}
    - {type: box, name: table, x: 3.0, y: 0.2, size: [1.2, 0.8, 0.75]}
    - {type: box, name: chair_north, x: 3.0, y: 0.85, size: [0.45, 0.45, 0.9]}
    - {type: box, name: chair_south, x: 3.0, y: -0.45, size: [0.45, 0.45, 0.9]}
    - {type: box, name: sofa, x: 0.8, y: 2.5, size: [2.0, 0.9, 0.8]}
    - {type: cylinder, name: plant_pot, x: 5.5, y: 1.4, radius: 0.25, height: 1.2}
    - {type: box, name: cabinet, x: 5.0, y: -2.7, size: [1.2, 0.5, 1.8]}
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
      goal: [5.8, 0.0]
  - name: joystick
    type: scripted_joystick
    node_id: 2
    params:
      script:
        - {t: 0.0, forward: 0, turn: 0}
        - {t: 1.0, forward: 479, turn: 0}     # straight at the goal at 0.8 m/s, never steering
        - {t: 22.0, forward: 0, turn: 0}      # let go: the chair stands at the goal
criteria:
  - {criterion: no_collision}
  - {criterion: min_clearance, metres: 0.15}
  - {criterion: goal, tolerance: 0.3, within: 20}
  - {criterion: max_deviation, from: human, metres: 1.7}   # round the table group (either side), no wider
  - {criterion: max_heading_swings, count: 3}              # out, back past it, onto the goal
  - {criterion: no_failsafe}
  - {criterion: max_jerk, value: 8.0}
expected_verdict: pass
