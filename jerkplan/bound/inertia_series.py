"""The free-floating mass matrix as an exact trigonometric polynomial of the joint angles.

For a chain of revolute joints, the joint-space mass matrix ``H(q)`` of the whole system
(base twist and joint rates, base (LOCAL) frame, Pinocchio's ``crba``) is
``sum_k J_k^T I_k J_k`` over the bodies, each Jacobian column expressed in its body's frame:
joint ``l`` enters body ``k``'s columns through one rotation by ``q_l`` (entries 1,
``cos q_l``, ``sin q_l``), so every entry of ``H`` is a trigonometric polynomial of degree at
most 2 in each ``q_l`` separately. Such a polynomial is fixed exactly by its values on the
tensor grid of 5 equispaced angles per joint; its Fourier coefficients ``c_k``,
``k in {-2..2}^n`` (the grid's discrete Fourier transform), give ``H`` and every derivative
``d^a H = sum_k c_k (i k)^a e^{i k.q}`` in closed form.

`jerkplan.bound.dynamics_enclosure` expands each term over a box of knots. The construction
checks the degree claim at random angles against ``crba`` (`DEGREE_CHECK`) and refuses a
chain that fails it or has a non-revolute joint.
"""

from __future__ import annotations

import itertools

import numpy as np
import pinocchio as pin

from jerkplan.problem.model import FloatArray
from jerkplan.robot.configuration import pin_configurations
from jerkplan.robot.model import Robot

DEGREE = 2
"""Largest degree of an entry of ``H`` in one joint angle."""

DEGREE_CHECK = 1e-10
"""Largest error, relative to the largest entry of ``H``, of the series against ``crba`` at
random angles that the construction accepts (round-off of the transform is about 1e-15)."""

MAX_TERMS = 5**6
"""Most Fourier terms (5 per joint) a series is built with: up to 6 joints (a UR5; a Panda's
7 joints would take 78,125 terms, about 200 MB a sample and model)."""


class UnsupportedChainError(ValueError):
    """The robot's mass matrix is not a degree-2 trigonometric polynomial, or too large."""


def _symmetric(M: FloatArray) -> FloatArray:
    return np.triu(M) + np.swapaxes(np.triu(M, 1), -1, -2)


def mass_matrices(robot: Robot, q: FloatArray) -> FloatArray:
    """``crba`` of the whole system at joint angles q (N, n): (N, nv, nv), symmetric."""
    model = robot.model
    data = model.createData()
    X = pin_configurations(robot, np.asarray(q, dtype=np.float64))
    return _symmetric(np.array([pin.crba(model, data, x) for x in X]))


class InertiaSeries:
    """``H(q)`` of one robot as its Fourier series (module docstring).

    Attributes:
        n: joints.
        nv: size of ``H`` (base dofs + n).
        modes: shape (T, n), the wave numbers ``k``, entries in -2..2.
        coefficients: shape (T, nv, nv), complex, ``c_k``.
    """

    def __init__(self, robot: Robot) -> None:
        n = robot.n_joints
        if 5**n > MAX_TERMS:
            raise UnsupportedChainError(f"{n} joints: the series would have 5^{n} terms")
        for joint in list(robot.model.joints)[1:]:
            name = joint.shortname()
            if name.startswith("JointModelFreeFlyer") or name.startswith("JointModelPlanar"):
                continue
            if not (name.startswith("JointModelR") and "Prismatic" not in name):
                raise UnsupportedChainError(f"joint type {name} is not revolute")
        self.n = n
        size = 2 * DEGREE + 1
        angles = 2.0 * np.pi * np.arange(size) / size
        grid = np.array(list(itertools.product(angles, repeat=n)))  # (5^n, n), C order
        H = mass_matrices(robot, grid)
        self.nv = H.shape[-1]
        values = H.reshape((size,) * n + (self.nv, self.nv))
        spectrum = np.fft.fftn(values, axes=tuple(range(n))) / size**n
        wave = np.fft.fftfreq(size, 1.0 / size).astype(np.int64)  # 0, 1, 2, -2, -1
        self.modes = np.array(list(itertools.product(wave, repeat=n)), dtype=np.float64)
        self.coefficients = spectrum.reshape(-1, self.nv, self.nv)
        # the degree claim, checked where the grid did not look
        rng = np.random.default_rng(0)
        probe = rng.uniform(-np.pi, np.pi, size=(4, n))
        exact = mass_matrices(robot, probe)
        series = self.values(probe)
        scale = max(float(np.abs(exact).max()), 1e-300)
        error = float(np.abs(series - exact).max()) / scale
        if not error <= DEGREE_CHECK:
            raise UnsupportedChainError(
                f"the mass matrix is not a degree-{DEGREE} trigonometric polynomial "
                f"(relative error {error:.2g} at random angles)"
            )
        self.scale = scale

    def values(self, q: FloatArray) -> FloatArray:
        """``H`` at angles q (N, n): (N, nv, nv), from the series."""
        phase = np.exp(1j * (np.asarray(q) @ self.modes.T))  # (N, T)
        return np.asarray(np.einsum("nt,tab->nab", phase, self.coefficients).real)
