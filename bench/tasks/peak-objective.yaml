# Planar 2-DOF, the paper's motion with the `peak` objective (max |jerk| over the whole
# motion), 3 knots, unequal durations, velocity limit. D = 12.
robot:
  urdf: ../../robots/planar2dof.urdf
  base: free-flyer
  end_effector: end_effector
task:
  start: {q: ["pi/18", "pi/25"]}
  goal:  {q: ["4*pi/3", "6*pi/5"]}
  knots: 3
  durations: [1.5, 2.0, 2.0, 2.5]
limits:
  tau: none   # kinematic-only: lift the URDF's effort limit
  q: {lower: "-2*pi", upper: "2*pi"}
  v: 0.8
objective: peak
