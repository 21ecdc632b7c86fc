# A careless human spins the chair at full turn on the spot in a 1.2 m corridor, where its
# 0.86 m turning circle does not fit. Shared mode: the chair turns only as far as it can without
# touching the walls.
description: full turn on the spot in a 1.2 m corridor, shared control
seed: 1
duration: 8.0
world:
  floor: {friction: 0.9}
  start: {x: 0.0, y: 0.0, theta: 0.0}
  obstacles:
  - type: wall
    name: left_wall
    start: [-2.0, 0.65]
    end: [20.0, 0.65]
    thickness: 0.1
    height: 1.0
  - type: wall
    name: right_wall
    start: [-2.0, -0.65]
    end: [20.0, -0.65]
    thickness: 0.1
    height: 1.0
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
  params: {mode: shared}
- name: joystick
  type: scripted_joystick
  node_id: 2
  params:
    script:
    - {t: 0, forward: 0, turn: 0}
    - {t: 1, forward: 0, turn: 1000}
    - {t: 7, forward: 0, turn: 0}
criteria:
- {criterion: no_collision}
- {criterion: min_clearance, metres: 0.0}
expected_verdict: pass
