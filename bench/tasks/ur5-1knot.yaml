# 6-DOF UR5 example, 1 inter-knot, two segments, velocity and acceleration limits. D = 12.
robot:
  example: ur5
task:
  start: {q: [0.0, -1.2, 1.0, -0.5, 0.3, 0.0]}
  goal:  {q: [1.5, -0.4, -0.6, 0.8, -1.0, 1.2]}
  knots: 1
  durations: [2.0, 2.5]
limits:
  tau: none   # kinematic-only: lift the URDF's effort limit
  v: 1.0
  a: 1.2
objective: segment-peak-sum
