# A small study of the paper's planar task: inter-knot count x seed, with a torque limit
# that binds (so the GA runs and the seed matters). 2 x 2 = 4 runs, a few seconds each.
# jerkplan sweep examples/planar-study.yaml -o out/planar-study
problem: ../configs/planar2dof.yaml
set:
  task.durations: 6          # one total, split evenly over knots + 1 segments
  ga.population: 40
  ga.generations: 60
  sampling.per_segment: 20
grid:
  task.knots: 1..2
  ga.seed: [1, 2]
solve:
  polish: true
