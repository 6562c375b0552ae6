# The paper's task (Huang, Xu and Liang 2006, section 5) on the planar 2-DOF space robot,
# with the limits jerkplan fixes in docs/method.md section 9.
robot:
  urdf: ../robots/planar2dof.urdf
  base: free-flyer
  end_effector: end_effector
task:
  start: {q: ["pi/18", "pi/25"]}
  goal:  {q: ["4*pi/3", "6*pi/5"]}
  knots: 2
  durations: [2, 2, 2]
limits:
  q: {lower: "-2*pi", upper: "2*pi"}
  v: 1.2
  a: 1.0
  tau: 3.0
  base_force: 5.0
  base_moment: 3.0
objective: segment-peak-sum
ga:
  preset: default
  seed: 1
  population: 100
  generations: 600
sampling:
  per_segment: 50
