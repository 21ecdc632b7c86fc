# A careless human in a room drives at full speed toward a table's corner, turning into it, then
# pushes on. Shared mode: the chair touches neither the table nor the sideboard.
description: full speed into a table's corner while turning, shared control
seed: 1
duration: 10.0
world:
  floor: {friction: 0.9}
  start: {x: 0.0, y: 0.0, theta: 0.0}
  obstacles:
  - type: box
    name: table
    x: 4.5
    y: 0.8
    size: [1.2, 0.8, 0.75]
  - type: box
    name: sideboard
    x: 3.0
    y: -1.6
    size: [1.6, 0.5, 0.9]
  - type: wall
    name: far_wall
    start: [7.05, -3.0]
    end: [7.05, 3.0]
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
    - {t: 1, forward: 1000, turn: 150}
    - {t: 9, forward: 0, turn: 0}
criteria:
- {criterion: no_collision}
- {criterion: min_clearance, metres: 0.0}
- {criterion: max_heading_swings, count: 1}
expected_verdict: pass
