# A 1.5 m corridor along x ending in a T-junction at x = 6 (faces at y = ±0.75; the cross
# corridor, 1.5 m too, runs along y between faces at x = 6.0 and 7.5, its branches to +y and
# -y), at the shipped navigation defaults and with NO goal given to the navigation (no goal, no
# way-points): the team must read where the human is going from the stick alone. The human is
# goal-seeking (pure pursuit, humans/goal_seeking.py, blind to the walls) by way of the
# junction's middle (6.75, 0) into the left-hand branch, to (6.75, 4.0), where he lets go;
# corridor_t_right.yaml is the same with the right-hand branch.
# Measured today (the navigation as committed, 3d5ac46): FAIL: STOP from 3.3 s; the chair stands
# at (6.32, 0.05), 8° to the left, at 8.9 s, in the junction 0.4 m from its far wall, 3.95 m
# from where he was going; no contact, clearance 0.35 m. The human alone (--set
# navigation.mode=manual) is there in 13.5 s, 0.19 m to spare.
description: a 1.5 m corridor ends in a T-junction; the human turns left, no goal given, shared control at the defaults
seed: 1
duration: 25.0
world:
  floor: {friction: 0.9}
  start: {x: 0.0, y: 0.0, theta: 0.0}
  obstacles:
    - {type: wall, name: back_wall, start: [-1.05, -0.8], end: [-1.05, 0.8], thickness: 0.1, height: 1.0}
    - {type: wall, name: stem_left, start: [-1.0, 0.8], end: [6.0, 0.8], thickness: 0.1, height: 1.0}
    - {type: wall, name: stem_right, start: [-1.0, -0.8], end: [6.0, -0.8], thickness: 0.1, height: 1.0}
    - {type: wall, name: branch_left_near, start: [5.95, 0.75], end: [5.95, 9.0], thickness: 0.1, height: 1.0}
    - {type: wall, name: branch_right_near, start: [5.95, -0.75], end: [5.95, -9.0], thickness: 0.1, height: 1.0}
    - {type: wall, name: junction_far, start: [7.55, -9.0], end: [7.55, 9.0], thickness: 0.1, height: 1.0}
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
      mode: shared                    # no goal, no way-points: where to is the human's
  - name: human
    type: human
    node_id: 2
    params:
      pose_node_id: 4
      model:
        type: goal_seeking
        waypoints: [[6.75, 0.0]]      # the junction's middle
        goal: [6.75, 4.0]              # 3.25 m into the left-hand branch
criteria:
  - {criterion: no_collision}
  - {criterion: min_clearance, metres: 0.05}
  - {criterion: goal, position: [6.75, 4.0], tolerance: 0.3, within: 20}   # he got where he went
  - {criterion: max_heading_swings, count: 1}
  - {criterion: no_failsafe}
  - {criterion: max_jerk, value: 8.0}
expected_verdict: pass
