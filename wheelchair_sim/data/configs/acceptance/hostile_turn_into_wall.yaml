# A careless human in a 2.3 m hallway: pushing at 1 m/s, they turn toward the left-hand wall at
# 1 rad/s from 3 s on and hold it there, while the route runs down the hallway. Shared mode: the
# chair must touch nothing whatever the stick does, and not swing back and forth (the heading
# swung ±0.8 rad for ten seconds and the chair hit the other wall before the collision monitor,
# docs/collision_monitor.md).
description: a careless human turns into the side wall of a 2.3 m hallway at 1 m/s, shared control
seed: 1
duration: 15.0
world:
  floor: {friction: 0.9}
  start: {x: 0.0, y: 0.0, theta: 0.0}
  obstacles:
  - type: wall
    name: left_wall
    start: [-2.0, 1.2]
    end: [20.0, 1.2]
    thickness: 0.1
    height: 1.0
  - type: wall
    name: right_wall
    start: [-2.0, -1.2]
    end: [20.0, -1.2]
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
  params:
    mode: shared
    waypoints:
    - [0, 0]
    - [18, 0]
- name: joystick
  type: scripted_joystick
  node_id: 2
  params:
    script:
    - {t: 0, forward: 0, turn: 0}
    - {t: 1, forward: 600, turn: 0}
    - {t: 3, forward: 600, turn: 500}
    - {t: 14, forward: 0, turn: 0}
criteria:
- {criterion: no_collision}
- {criterion: min_clearance, metres: 0.0}
- {criterion: max_heading_swings, count: 2}
expected_verdict: pass
