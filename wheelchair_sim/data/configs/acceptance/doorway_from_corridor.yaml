# Out of a 1.5 m corridor through a 0.9 m door in its left-hand wall, into a room, at the
# shipped navigation defaults: the corridor runs along x (faces at y = ±0.75), the door's
# opening spans x 5.55-6.45 in the wall at y = 0.8 and is marked in the map (a `doorway` target,
# passed along +y), the room beyond is 5 × 4 m, the goal 2.5 m inside it on the door's centre
# line (6, 3.3). The human is goal-seeking (pure pursuit, humans/goal_seeking.py, blind to the
# walls): along the corridor's middle, a little to the left as the door comes up, and round into
# it; pure pursuit cuts the corner, so on his own he clips the near jamb.
# Measured today (the navigation as committed, 3d5ac46): FAIL, the chair never moves: at load
# "no way for the chair: goal (6.00, 3.30): no path from (0.00, 0.00) keeps 0.57 m from the
# obstacles" (footprint discs 0.37 m + margin 0.20 m; the door has 0.45 m a side), so NO_PATH
# holds it all run. The human alone (--set navigation.mode=manual) clips the near jamb
# (corridor_left_a) at 7.9 s and is at the goal in 11.3 s.
description: from a 1.5 m corridor through a 0.9 m door in its left wall into a room, shared control at the defaults
seed: 1
duration: 25.0
world:
  floor: {friction: 0.9}
  start: {x: 0.0, y: 0.0, theta: 0.0}
  obstacles:
    - {type: wall, name: corridor_right, start: [-1.0, -0.8], end: [14.0, -0.8], thickness: 0.1, height: 1.0}
    - {type: wall, name: corridor_left_a, start: [-1.0, 0.8], end: [5.55, 0.8], thickness: 0.1, height: 1.0}
    - {type: wall, name: corridor_left_b, start: [6.45, 0.8], end: [14.0, 0.8], thickness: 0.1, height: 1.0}
    - {type: wall, name: room_west, start: [3.45, 0.75], end: [3.45, 4.95], thickness: 0.1, height: 1.0}
    - {type: wall, name: room_east, start: [8.55, 0.75], end: [8.55, 4.95], thickness: 0.1, height: 1.0}
    - {type: wall, name: room_north, start: [3.4, 4.9], end: [8.6, 4.9], thickness: 0.1, height: 1.0}
  targets:
    - {type: doorway, name: room_door, x: 6.0, y: 0.8, theta: 1.5708, width: 0.9}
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
      goal: [6.0, 3.3]
  - name: human
    type: human
    node_id: 2
    params:
      pose_node_id: 4
      model:
        type: goal_seeking
        waypoints: [[4.5, 0.0], [5.8, 0.3], [6.0, 1.2]]   # down the corridor, drifting left, round into the door
        goal: [6.0, 3.3]
criteria:
  - {criterion: no_collision}
  - {criterion: min_clearance, metres: 0.05}
  - {criterion: goal, tolerance: 0.3, within: 20}
  - {criterion: max_heading_swings, count: 2}
  - {criterion: no_failsafe}
  - {criterion: max_jerk, value: 8.0}
expected_verdict: pass
