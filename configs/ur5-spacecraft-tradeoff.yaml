# A UR5 (example-robot-data) on a free-floating 400 kg spacecraft: unstow to a grasp pose, as a
# trade-off between smoothness (jerk) and the spacecraft's attitude disturbance. The task and
# limits are configs/ur5-spacecraft.yaml's without its 2 deg attitude limit: `jerkplan solve`
# returns the Pareto front between the two objectives and writes its knee.
#
# The arm starts folded on the spacecraft's top face (stowed: shoulder lifted back, elbow closed,
# wrist tucked) and ends with the tool reaching out and down in front of the base, pan turned
# by about 70 deg (a pre-grasp pose for a handle). 2 inter-knots, 3 segments, 10 s in all.
#
# Spacecraft: a 1.5 m cube of 400 kg (solid-box inertia m (a^2 + b^2) / 12 = 150 kg m^2), its
# centre of mass 0.8 m below the arm's mounting flange (base_link's origin), so the arm's
# reaction has a lever arm about the base centre of mass.
robot:
  example: ur5
  base: free-flyer
  end_effector: tool0
  spacecraft:
    mass: 400.0
    inertia: [150.0, 150.0, 150.0]
    com: [0.0, 0.0, -0.8]
task:
  # joints: shoulder_pan, shoulder_lift, elbow, wrist_1, wrist_2, wrist_3
  start: {q: [0.0, "-5*pi/6", 2.6, "-pi/2", "-pi/2", 0.0]}
  goal:  {q: [1.2, -1.0, 1.4, -1.9, "-pi/2", 0.6]}
  knots: 2
  durations: [3.0, 4.0, 3.0]
limits:
  # Position, velocity and effort limits are the URDF's (keys omitted on purpose):
  #   q: +-2 pi (elbow +-pi); v: 3.15 rad/s (joints 1-3), 3.2 rad/s (wrist);
  #   tau: 150 N m (joints 1-3), 28 N m (wrist).
  # Acceleration: a slow, space-qualified motion (0.5 rad/s^2 on every joint).
  a: 0.5
  # Base reaction and attitude, sized to what a spacecraft of this size's attitude control can
  # absorb (reaction wheels of ~1 N m, thrusters of a few N). The baseline (straight-line knots,
  # mean velocity) peaks at 1.06 N and 1.28 N m, so these limits are close to binding.
  base_force: 2.0        # N, norm
  base_moment: 1.5       # N m, norm, about the spacecraft+base centre of mass
  # Clearance (m, at every instant, stand-ins fitted to the UR5's collision meshes): without
  # it, the attitude end of the front brings the wrist's ee_link inside the spacecraft box and
  # the shoulder against the forearm.
  clearance: {spacecraft: 0.01, self: 0.01}
objective: [segment-peak-sum, base-attitude]
search:
  # Inter-knot box: the joints only need to travel between start and goal, so a box around
  # them keeps the GA away from the +-2 pi corners; knot speeds well below the URDF's 3 rad/s.
  q: {lower: [-0.5, -3.0, 0.5, -2.5, -2.5, -0.5], upper: [1.7, -0.5, 3.0, -1.0, -0.6, 1.1]}
  v: {lower: -0.6, upper: 0.6}
ga:
  preset: front
  seed: 1
  population: 100
  generations: 300
sampling:
  per_segment: 50
