# A Franka Panda (example-robot-data) on a free-floating 250 kg spacecraft: unstow to grasp.
#
# example-robot-data's panda.urdf has 7 arm joints and 2 prismatic finger joints. With
# `example: panda` jerkplan would plan all 9; `example: panda_arm` (jerkplan/robot/examples.py,
# LOCKED) loads the same URDF with both finger joints welded open at 0.04 m (a pre-grasp hand,
# pin.buildReducedModel), so the fingers' and hand's inertia stays on the last link and the task
# has exactly the 7 arm joints panda_joint1..7.
#
# The arm starts folded (joint 2 back, elbow closed near its limit) and ends in a forward,
# downward reach, 10 s in all over 3 segments (2 inter-knots).
#
# Spacecraft: a 1.2 m cube of 250 kg (m (a^2 + b^2) / 12 = 60 kg m^2), centre of mass 0.6 m
# below panda_link0's origin (the arm's mounting flange).
robot:
  example: panda_arm
  base: free-flyer
  end_effector: panda_hand_tcp
  spacecraft:
    mass: 80.0
    inertia: [12.0, 12.0, 12.0]
    com: [0.0, 0.0, -0.6]
task:
  start: {q: [0.0, -1.5, 0.0, -2.9, 0.0, 1.5, "pi/4"]}
  goal:  {q: [0.8, 0.3, 0.2, -1.8, -0.1, 2.1, 1.2]}
  knots: 2
  durations: 10.0
limits:
  # Position, velocity and effort limits are the URDF's (keys omitted on purpose):
  #   q: the Panda's joint ranges (e.g. joint4 in [-3.0718, -0.0698], joint6 in [-0.0175, 3.7525]);
  #   v: 2.175 rad/s (joints 1-4), 2.61 rad/s (5-7); tau: 87 N m (joints 1-4), 12 N m (5-7).
  # Acceleration: a slow space motion, 0.5 rad/s^2 on every joint (Franka's own is 7.5-20).
  a: 0.5
  # Base reaction and attitude: reaction wheels of ~1 N m, thrusters of ~1 N, a 5 deg pointing
  # allowance. The baseline (straight-line knots, mean velocity) peaks at 0.77 N, 0.99 N m and
  # 0.074 rad (the folded-to-reach motion turns the lighter spacecraft more), close to binding.
  base_force: 1.0        # N, norm
  base_moment: 0.25       # N m
  base_attitude: 0.16    # rad
objective: segment-peak-sum
search:
  q:
    lower: [-0.4, -1.76, -0.4, -3.07, -0.5, 1.0, 0.3]
    upper: [1.2, 0.7, 0.6, -1.4, 0.4, 2.6, 1.7]
  v: {lower: -0.6, upper: 0.6}
ga:
  preset: default
  seed: 1
  population: 100
  # The paper task's budget (60,000 evaluations), so that no method gets less at D = 24-28
  # than at D = 8; solve's stall rule ends its GA long before (generation 61).
  generations: 600
sampling:
  per_segment: 50
