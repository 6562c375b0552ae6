# The paper's task (configs/planar2dof.yaml) with the torque and base limits removed:
# only q, |v| <= 1.2 and |a| <= 1.0 remain. 2 joints, 2 knots, D = 8.
robot:
  urdf: ../../robots/planar2dof.urdf
  base: free-flyer
  end_effector: end_effector
task:
  start: {q: ["pi/18", "pi/25"]}
  goal:  {q: ["4*pi/3", "6*pi/5"]}
  knots: 2
  durations: [2, 2, 2]
limits:
  tau: none   # kinematic-only: lift the URDF's effort limit
  q: {lower: "-2*pi", upper: "2*pi"}
  v: 1.2
  a: 1.0
objective: segment-peak-sum
