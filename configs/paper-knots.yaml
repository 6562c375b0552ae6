# The inter-knots published by Huang, Xu and Liang (2006), section 5, for
# `jerkplan evaluate configs/planar2dof.yaml --knots configs/paper-knots.yaml`.
# One row per inter-knot, one column per joint (joint1, joint2).
# They break the velocity limit of configs/planar2dof.yaml (|v1| reaches about 4.3 rad/s):
# evaluating them reproduces the paper, it is not a feasible plan.
q:
  - [-0.8779, 0.0302]
  - [0.2613, 1.8693]
v:
  - [-1.2203, 0.0557]
  - [3.8885, 2.0571]
