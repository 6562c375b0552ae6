# Planar 2-DOF, the paper's motion with tighter |v| <= 1.1 and |a| <= 0.7: both bind at the
# LP optimum (2.952 with both; 2.735 with |v| alone, 2.262 with |a| alone). D = 8.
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
  v: 1.1
  a: 0.7
objective: segment-peak-sum
