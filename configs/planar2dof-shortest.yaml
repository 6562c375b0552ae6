# The paper's task (configs/planar2dof.yaml) asking for the shortest motion that keeps every
# limit: the total is free between 3 s and 8 s, split evenly (docs/formats.md, "Durations as a
# decision"). result.json's time block gives the shortest total found (every limit met at
# every instant) and the kinematic total below which no motion exists (certified by the LP).
robot:
  urdf: ../robots/planar2dof.urdf
  base: free-flyer
  end_effector: end_effector
task:
  start: {q: ["pi/18", "pi/25"]}
  goal:  {q: ["4*pi/3", "6*pi/5"]}
  knots: 2
  durations: {total: {min: 3, max: 8}, split: even}
limits:
  q: {lower: "-2*pi", upper: "2*pi"}
  v: 1.2
  a: 1.0
  tau: 3.0
  base_force: 5.0
  base_moment: 3.0
objective: time
ga:
  preset: default
  seed: 1
  population: 40
  generations: 100
sampling:
  per_segment: 50
