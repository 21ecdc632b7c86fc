"""The plant: the simulated chair in its world (pybullet), standing in for the real one.

No bus in here; the plant node (``wheelchair_sim.nodes.plant_node``) puts it on CAN.

- ``chair``: the chair's body (``ChairSpec``: dimensions, masses, motor limits, where its range
  sensors sit) and the URDF made from it, with the link and joint names the simulation looks up.
- ``urdf``: a chair's URDF loaded and checked by pybullet, and its drive geometry (wheel radius,
  track, limits, mass) read through pybullet's queries: what every node is told of the chair.
- ``world``: the world (floor, walls, boxes, cylinders, people walking a path, the start
  pose), from YAML.
- ``simulation``: ``Plant``, one pybullet client with the world and the chair, stepped at a
  fixed rate; its drive geometry, ground truth, contacts and clearances.
- ``motor``: a drive wheel's motor controller (set-point, limits, ramp).
- ``sensors``: wheel encoders and the IMU, with their noise.
- ``range_sensors``: the sonar ring and the lidar: mounts, parameters, beams, noise (no physics).
- ``rays``: their scans cast with pybullet's ``rayTestBatch``, one call a scan.
- ``render``: a headless picture of the world and the chair; a plan with the sensors' rays.
- ``manoeuvre``: the plant alone through wheel-speed phases (``wheelchair-sim drive``).
"""
