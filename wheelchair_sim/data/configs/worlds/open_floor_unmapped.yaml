# The paper's open floor (worlds/open_floor.yaml) with its obstacle left out of the chair's map:
# the box stands 12 m from A in the world, and only the range sensors can tell the chair so.
floor: {friction: 0.9}
start: {x: 0.0, y: 0.0, theta: 0.0}
obstacles:
  - {type: box, name: obstacle, x: 12.0, y: 0.0, size: [0.6, 0.6, 0.8], mapped: false}
