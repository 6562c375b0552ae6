# The paper's task (configs/planar2dof.yaml: Huang, Xu and Liang 2006, section 5) as a
# trade-off: the jerk objective against the base's attitude disturbance. Minimising jerk
# alone turns the spacecraft by 1.25 rad; `jerkplan solve` on this file returns the Pareto
# front between the two (front CSV and figure), and writes its knee as the trajectory.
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
objective: [segment-peak-sum, base-attitude]
ga:
  preset: front
  seed: 1
sampling:
  per_segment: 50
