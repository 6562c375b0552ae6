# Planar 2-DOF, 3 inter-knots, unequal segment durations, nonzero goal velocity. D = 12.
robot:
  urdf: ../../robots/planar2dof.urdf
  base: free-flyer
  end_effector: end_effector
task:
  start: {q: [0.0, 0.5]}
  goal:  {q: [2.5, -1.0], v: [0.1, 0.0]}
  knots: 3
  durations: [1.0, 2.5, 1.5, 3.0]
limits:
  tau: none   # kinematic-only: lift the URDF's effort limit
  q: {lower: "-2*pi", upper: "2*pi"}
objective: segment-peak-sum
