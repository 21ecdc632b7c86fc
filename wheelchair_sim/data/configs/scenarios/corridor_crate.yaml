# A hallway 1.4 m wide between the walls' faces (wall lines at y = ±0.75, 0.1 m thick) with a
# 0.4 m crate against the right-hand wall on the human's line, 7 m on: 1.0 m of the width is
# left beside it for a chair 0.65 m wide and its margins (configs/acceptance/corridor_crate_095
# leaves 0.95 m). The deliberative layer squeezes past on the left (AVOID_LEFT) with a smaller margin
# (0.1 m) on a finer map (2.5 cm, 7 discs); the detour is laid at 5.7 s and carries the chair
# past at 0.8 m/s, though the recognizer reports STOP from 6.7 to 11.3 s (the narrow gap
# beside the crate looks blocked to it). Measured: no contact, clearance 0.16 m, the goal
# (12, 0) in 16.4 s, at most 0.19 m from the human's line.
description: a crate against the right-hand wall of a 1.4 m corridor, shared control
seed: 1
duration: 20.0
world:
  floor: {friction: 0.9}
  start: {x: 0.0, y: 0.0, theta: 0.0}
  obstacles:
    - {type: wall, name: left_wall, start: [-1.0, 0.75], end: [14.0, 0.75], thickness: 0.1, height: 1.0}
    - {type: wall, name: right_wall, start: [-1.0, -0.75], end: [14.0, -0.75], thickness: 0.1, height: 1.0}
    - {type: box, name: crate, x: 7.0, y: -0.5, size: [0.6, 0.4, 0.8]}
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
      deliberative: {discs: 7, resolution: 0.025, margin: 0.1, guard_margin: 0.08}
  - name: joystick
    type: scripted_joystick
    node_id: 2
    params:
      script:
        - {t: 0.0, forward: 0, turn: 0}
        - {t: 1.0, forward: 479, turn: 0}
        - {t: 16.0, forward: 0, turn: 0}
criteria:
  - {criterion: no_collision}
  - {criterion: min_clearance, metres: 0.1}
  - {criterion: goal, tolerance: 0.3, within: 18}
  - {criterion: max_deviation, from: human, metres: 0.35}
  - {criterion: no_failsafe}
  - {criterion: max_jerk, value: 8.0}
expected_verdict: pass
