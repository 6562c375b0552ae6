# 6-DOF UR5 example, 2 inter-knots, unequal durations, velocity and acceleration limits.
# D = 24: above the ~16 parameters where the default GA is known to weaken.
robot:
  example: ur5
task:
  start: {q: [0.0, -1.2, 1.0, -0.5, 0.3, 0.0]}
  goal:  {q: [1.5, -0.4, -0.6, 0.8, -1.0, 1.2]}
  knots: 2
  durations: [1.5, 2.0, 2.5]
limits:
  tau: none   # kinematic-only: lift the URDF's effort limit
  v: 1.0
  a: 1.2
objective: segment-peak-sum
