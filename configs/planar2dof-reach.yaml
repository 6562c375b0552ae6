# The paper's planar 2-DOF space robot (configs/planar2dof.yaml) sent to a point in the plane
# instead of to joint angles: the end effector's position (x, y) and its angle about z, in the
# inertial frame (the base's frame at t = 0).
#
# The target is where the joint goal (pi/2, pi/3) brings the end effector along the
# straight joint path from the start, base rotation included, so it is reachable. The final
# joint angles are searched for; the base turns while the arm moves, so the angles that reach
# the target depend on the path. Limits, knots and durations are those of planar2dof.yaml.
robot:
  urdf: ../robots/planar2dof.urdf
  base: free-flyer
  end_effector: end_effector
task:
  start: {q: ["pi/18", "pi/25"]}
  goal:
    end_effector:
      position: [0.84913, 1.31614]   # m, x and y in the inertial frame
      orientation: {angle: 1.86611}  # rad about z
      frame: inertial
      tolerance: {position: 1.0e-4, orientation: 1.0e-3}  # m, rad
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
