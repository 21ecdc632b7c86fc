description: the paper's obstacle left out of the chair's map; sensed by its range sensors
seed: 1
duration: 31.0
world: worlds/open_floor_unmapped.yaml
nodes:
  - name: plant
    type: plant
    node_id: 3
    params:
      localization: {rate_hz: 2.0, position_sigma: 0.02, heading_sigma: 0.01}
      plant: {range_sensors: {}}
  - {name: estimator, type: estimator, node_id: 4}
  - name: navigation
    type: navigation
    node_id: 1
    params:
      mode: shared
      goal: [20, 0]
      deliberative: {obstacles: sensed}
  - name: joystick
    type: scripted_joystick
    node_id: 2
    params:
      script:
        - {t: 0.0, forward: 0, turn: 0}
        - {t: 1.0, forward: 479, turn: 0}
        - {t: 28.0, forward: 0, turn: 0}      # let go at B (the sensed detour is a little wider)
