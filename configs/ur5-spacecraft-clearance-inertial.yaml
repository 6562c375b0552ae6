# configs/ur5-spacecraft.yaml's unstow past an obstacle fixed in inertial space: a client
# satellite's antenna (a sphere of 5 cm radius) that drifts beside the servicer, so it does not
# move with the servicer's base. The base does move: the arm's reaction turns it by up to
# 1.6 deg and, the system's centre of mass staying put, shifts it by about 2 cm, so where the
# arm is relative to the antenna depends on the whole path, not on the joints alone. Without
# the zone, the optimal unstow takes the forearm's stand-in 6.5 cm into the antenna at
# t = 5.7 s; with it, the limit holds 2 cm from it at every instant, the base's motion included.
#
# The zone's frame is `inertial`: the base's frame at t = 0 (at the start the two coincide).
# The spacecraft and self clearances are configs/ur5-spacecraft-clearance.yaml's.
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
  # absorb (reaction wheels of ~1 N m, thrusters of a few N) and to a 2 deg pointing allowance
  # during the manoeuvre. The baseline (straight-line knots, mean velocity) peaks at 1.06 N,
  # 1.28 N m and 0.028 rad, so these limits are close to binding.
  base_force: 2.0        # N, norm
  base_moment: 1.5       # N m, norm, about the spacecraft+base centre of mass
  base_attitude: 0.0349  # rad (2 deg) from the start attitude
  clearance: {spacecraft: 0.01, self: 0.01, zones: 0.02}  # m, at every instant
zones:
  - name: client-antenna
    frame: inertial
    shape: sphere
    centre: [0.27, 0.23, 0.38]
    radius: 0.05
objective: segment-peak-sum
search:
  # Inter-knot box: the joints only need to travel between start and goal, so a box around
  # them keeps the GA away from the +-2 pi corners; knot speeds well below the URDF's 3 rad/s.
  q: {lower: [-0.5, -3.0, 0.5, -2.5, -2.5, -0.5], upper: [1.7, -0.5, 3.0, -1.0, -0.6, 1.1]}
  v: {lower: -0.6, upper: 0.6}
ga:
  preset: default
  seed: 1
  population: 100
  generations: 300
sampling:
  per_segment: 50
