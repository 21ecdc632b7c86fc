# A hostile stick in a 1.5 m corridor: pushing at 1 m/s, it swings the turn axis from full left to
# full right and back twice a second (±1000 at 2 Hz) for ten seconds. Shared mode: the chair
# touches nothing and its heading does not swing (turning points left by more than 0.3 rad).
description: zig-zag ±1000 at 2 Hz in a 1.5 m corridor, shared control
seed: 1
duration: 15.0
world:
  floor: {friction: 0.9}
  start: {x: 0.0, y: 0.0, theta: 0.0}
  obstacles:
  - type: wall
    name: left_wall
    start: [-2.0, 0.8]
    end: [20.0, 0.8]
    thickness: 0.1
    height: 1.0
  - type: wall
    name: right_wall
    start: [-2.0, -0.8]
    end: [20.0, -0.8]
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
    goal: [16, 0]
- name: joystick
  type: scripted_joystick
  node_id: 2
  params:
    script:
    - {t: 0, forward: 0, turn: 0}
    - {t: 1, forward: 600, turn: 0}
    - {t: 2.0, forward: 600, turn: 1000}
    - {t: 2.25, forward: 600, turn: -1000}
    - {t: 2.5, forward: 600, turn: 1000}
    - {t: 2.75, forward: 600, turn: -1000}
    - {t: 3.0, forward: 600, turn: 1000}
    - {t: 3.25, forward: 600, turn: -1000}
    - {t: 3.5, forward: 600, turn: 1000}
    - {t: 3.75, forward: 600, turn: -1000}
    - {t: 4.0, forward: 600, turn: 1000}
    - {t: 4.25, forward: 600, turn: -1000}
    - {t: 4.5, forward: 600, turn: 1000}
    - {t: 4.75, forward: 600, turn: -1000}
    - {t: 5.0, forward: 600, turn: 1000}
    - {t: 5.25, forward: 600, turn: -1000}
    - {t: 5.5, forward: 600, turn: 1000}
    - {t: 5.75, forward: 600, turn: -1000}
    - {t: 6.0, forward: 600, turn: 1000}
    - {t: 6.25, forward: 600, turn: -1000}
    - {t: 6.5, forward: 600, turn: 1000}
    - {t: 6.75, forward: 600, turn: -1000}
    - {t: 7.0, forward: 600, turn: 1000}
    - {t: 7.25, forward: 600, turn: -1000}
    - {t: 7.5, forward: 600, turn: 1000}
    - {t: 7.75, forward: 600, turn: -1000}
    - {t: 8.0, forward: 600, turn: 1000}
    - {t: 8.25, forward: 600, turn: -1000}
    - {t: 8.5, forward: 600, turn: 1000}
    - {t: 8.75, forward: 600, turn: -1000}
    - {t: 9.0, forward: 600, turn: 1000}
    - {t: 9.25, forward: 600, turn: -1000}
    - {t: 9.5, forward: 600, turn: 1000}
    - {t: 9.75, forward: 600, turn: -1000}
    - {t: 10.0, forward: 600, turn: 1000}
    - {t: 10.25, forward: 600, turn: -1000}
    - {t: 10.5, forward: 600, turn: 1000}
    - {t: 10.75, forward: 600, turn: -1000}
    - {t: 11.0, forward: 600, turn: 1000}
    - {t: 11.25, forward: 600, turn: -1000}
    - {t: 11.5, forward: 600, turn: 1000}
    - {t: 11.75, forward: 600, turn: -1000}
    - {t: 12, forward: 600, turn: 0}
    - {t: 14, forward: 0, turn: 0}
criteria:
- {criterion: no_collision}
- {criterion: min_clearance, metres: 0.0}
- {criterion: max_heading_swings, count: 2}
expected_verdict: pass
