# A careless human drives at full speed (1.67 m/s) straight at a wall 8 m ahead and keeps
# pushing. Shared mode: the chair stops short of the wall without touching it, and stands while
# the stick is held there.
description: full speed head-on at a wall, the stick held forward, shared control
seed: 1
duration: 12.0
world:
  floor: {friction: 0.9}
  start: {x: 0.0, y: 0.0, theta: 0.0}
  obstacles:
  - type: wall
    name: wall_ahead
    start: [8.05, -3.0]
    end: [8.05, 3.0]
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
    - {t: 1, forward: 1000, turn: 0}
    - {t: 11, forward: 0, turn: 0}
criteria:
- {criterion: no_collision}
- {criterion: min_clearance, metres: 0.0}
- {criterion: max_heading_swings, count: 0}
expected_verdict: pass
