# Between two boxes on open floor that leave a 1.0 m gap on the human's straight line, at the
# shipped navigation defaults: boxes 0.6 m square, 0.8 m high, centred at (5, ±0.8), their inner
# faces at y = ±0.5 (1.0 m clear, 17.5 cm a side for the 0.65 m chair). The human pushes
# straight at 0.8 m/s through the gap's middle; the goal is 5 m beyond, (10, 0).
# Measured today (the navigation as committed, 3d5ac46): FAIL: AVOID_LEFT from 3.7 s, and the
# detour goes round the outside of the left-hand box, not through the gap: out to y = 2.48 (at x
# 5.2), 2.48 m from his path, 2 heading swings; no contact, clearance 0.70 m; the goal in 16.4 s
# (straight through at 0.8 m/s it would be about 14 s).
description: through a 1.0 m gap between two boxes on the human's straight line, shared control at the defaults
seed: 1
duration: 20.0
world:
  floor: {friction: 0.9}
  start: {x: 0.0, y: 0.0, theta: 0.0}
  obstacles:
    - {type: box, name: box_left, x: 5.0, y: 0.8, size: [0.6, 0.6, 0.8]}
    - {type: box, name: box_right, x: 5.0, y: -0.8, size: [0.6, 0.6, 0.8]}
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
        - {t: 1.0, forward: 479, turn: 0}     # straight at 0.8 m/s through the gap's middle
        - {t: 17.0, forward: 0, turn: 0}      # let go: the chair stands at the goal
criteria:
  - {criterion: no_collision}
  - {criterion: min_clearance, metres: 0.1}                # 17.5 cm a side at best
  - {criterion: goal, tolerance: 0.3, within: 16}
  - {criterion: max_deviation, from: human, metres: 0.15}  # the gap is on his line: no detour
  - {criterion: max_heading_swings, count: 1}
  - {criterion: no_failsafe}
  - {criterion: max_jerk, value: 8.0}
expected_verdict: pass
