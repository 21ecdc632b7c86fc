# A hallway 3 m wide with a person crossing it 4 m ahead of the chair's start: they step out
# from the right-hand wall 1 s after time zero and walk to the left-hand one at 1 m/s, then
# back. Nobody's map holds a person: only the chair's range sensors see them.
floor: {friction: 0.9}
start: {x: 0.0, y: 0.0, theta: 0.0}
obstacles:
  - {type: wall, name: left_wall, start: [-1.0, 1.5], end: [12.0, 1.5], thickness: 0.1, height: 1.0}
  - {type: wall, name: right_wall, start: [-1.0, -1.5], end: [12.0, -1.5], thickness: 0.1, height: 1.0}
movers:
  - {name: person, path: [[4.0, -1.2], [4.0, 1.2]], speed: 1.0, start_time: 1.0,
     repeat: back_and_forth, radius: 0.25, height: 1.7}
