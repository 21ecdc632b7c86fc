# The paper's open floor and obstacle (paper_obstacle.yaml: a 0.6 m box at (12, 0), A (0, 0) to
# B (20, 0)) with a human who sees it and steers round it himself in good time, at the shipped
# navigation defaults: from 5 s a gentle left turn (0.2 rad/s) and back straight, on 1.6 m to
# the left of the line, past the box with about 1 m to spare, then right and back onto the line
# to B. The team must follow his own path: no detour of its own, no swing of its own.
# Measured today (the navigation as committed, 3d5ac46): PASS: FREE_DRIVE throughout (no
# avoidance forced on him), clearance 1.07 m (abreast the box), B in 27.1 s, at most 0.18 m from
# his own path, 2 heading swings (his own), jerk 6.0 m/s³.
description: the paper's obstacle, the human steering round it himself, shared control at the defaults
seed: 1
duration: 32.0
world: worlds/open_floor.yaml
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
      goal: [20, 0]
  - name: joystick
    type: scripted_joystick
    node_id: 2
    params:
      script:
        - {t: 0.0, forward: 0, turn: 0}
        - {t: 1.0, forward: 479, turn: 0}       # straight ahead at 0.8 m/s
        - {t: 5.0, forward: 479, turn: 100}     # a gentle left turn, 0.2 rad/s
        - {t: 8.2, forward: 479, turn: -100}    # and right, back to straight: 1.6 m to the left
        - {t: 11.4, forward: 479, turn: 0}      # on past the box
        - {t: 17.8, forward: 479, turn: -100}   # right, back towards the line
        - {t: 21.0, forward: 479, turn: 100}    # and left, onto it
        - {t: 24.2, forward: 479, turn: 0}      # straight on to B
        - {t: 31.0, forward: 0, turn: 0}        # let go: the chair stands at B
criteria:
  - {criterion: no_collision}
  - {criterion: min_clearance, metres: 0.8}
  - {criterion: goal, tolerance: 0.3, within: 30}
  - {criterion: max_deviation, from: human, metres: 0.3}   # the team follows the human's own path
  - {criterion: max_heading_swings, count: 2}              # his own two: out and back
  - {criterion: no_failsafe}
  - {criterion: max_jerk, value: 8.0}
expected_verdict: pass
