# A strong tremor in a 1.2 m corridor (27.5 cm a side for the 0.65 m chair): the human pushes at
# 0.8 m/s down the corridor with a 6 Hz tremor of 250 (a quarter of full scale, RMS) on both axes.
# Shared mode, no goal (the human leads down the corridor): no contact, no heading swing,
# and the chair gets on down it (at least 8 m in the 15 s pushed).
description: a strong tremor in a 1.2 m corridor, shared control
seed: 1
duration: 16.0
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
  params:
    mode: shared
- name: joystick
  type: human
  node_id: 2
  params:
    model:
      type: timetable
      script:
      - {t: 0, forward: 0, turn: 0}
      - {t: 1, forward: 479, turn: 0}
      - {t: 15, forward: 0, turn: 0}
    layers:
    - {type: tremor, amplitude: 250, frequency: 6.0}
criteria:
- {criterion: no_collision}
- {criterion: min_clearance, metres: 0.0}
- {criterion: max_heading_swings, count: 2}
- {criterion: goal, position: [9, 0], tolerance: 1.0, within: 16}
expected_verdict: pass
