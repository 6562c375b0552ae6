"""Load a robot named by a problem file: URDF or example-robot-data, root joint, spacecraft."""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator, Mapping
from pathlib import Path

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from jerkplan.errors import InputError
from jerkplan.robot.chain import base_dofs, build_chain, root_joint_id
from jerkplan.robot.configuration import configuration_of
from jerkplan.robot.examples import EXAMPLES, INSTEAD, LOCKED, example_urdf
from jerkplan.robot.manipulability import choose_task_rows
from jerkplan.robot.model import Robot
from jerkplan.robot.pinocchio_dynamics import generalized_jacobian_at
from jerkplan.robot.spec import BaseKind, RobotSpec, SpacecraftSpec
from jerkplan.robot.urdf_checks import read_urdf

Array = NDArray[np.float64]

__all__ = ["Robot", "load_robot", "load_urdf"]

_REVOLUTE = {"JointModelRX", "JointModelRY", "JointModelRZ", "JointModelRevoluteUnaligned"}
_PRISMATIC = {"JointModelPX", "JointModelPY", "JointModelPZ", "JointModelPrismaticUnaligned"}
_CONTINUOUS = {
    "JointModelRUBX",
    "JointModelRUBY",
    "JointModelRUBZ",
    "JointModelRevoluteUnboundedUnaligned",
}
_HUGE = 1e300


@contextlib.contextmanager
def _captured_stderr() -> Iterator[list[str]]:
    """Capture what C++ code writes to file descriptor 2 (urdfdom prints its errors there)."""
    out: list[str] = []
    with tempfile.TemporaryFile(mode="w+b") as tmp:
        saved = os.dup(2)
        os.dup2(tmp.fileno(), 2)
        try:
            yield out
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            tmp.seek(0)
            out.append(tmp.read().decode(errors="replace"))


def load_robot(spec: RobotSpec, *, file: Path | None = None) -> Robot:
    """Load the robot of a validated ``robot:`` block.

    Args:
        spec: the validated block.
        file: the problem file, named in every ``InputError``.

    Raises:
        InputError: a missing or unreadable URDF, a URDF failing the checks of
            ``urdf_checks.read_urdf`` (bad numbers, zero axis, mimic joint, DOCTYPE), an
            unknown example name, an unknown frame, a joint jerkplan cannot plan, or a robot
            whose mass makes the dynamics singular.
    """
    if spec.example is not None:
        path = example_urdf(spec.example)
        if path is None:
            known = ", ".join(sorted(EXAMPLES))
            raise InputError(
                f"unknown example robot {spec.example!r}; known: {known}",
                file=file,
                field="robot.example",
            )
        field = "robot.example"
        locked = LOCKED.get(spec.example)
    elif spec.urdf is not None:
        path = Path(spec.urdf)
        field = "robot.urdf"
        locked = None
    else:
        raise InputError("give either urdf or example", file=file, field="robot")
    try:
        return load_urdf(
            path,
            base=spec.base,
            end_effector=spec.end_effector,
            spacecraft=spec.spacecraft,
            file=file,
            field=field,
            locked=locked,
        )
    except InputError as exc:
        instead = INSTEAD.get(spec.example or "")
        if instead is None:
            raise
        raise InputError(
            f"{exc.message}; use example {instead!r}", file=file, field=field
        ) from None


def load_urdf(
    path: Path,
    *,
    base: BaseKind = "free-flyer",
    end_effector: str | None = None,
    spacecraft: SpacecraftSpec | None = None,
    file: Path | None = None,
    field: str = "robot.urdf",
    locked: Mapping[str, float] | None = None,
) -> Robot:
    """Load a URDF file with the given root joint; see ``load_robot``.

    ``locked`` maps joint names to the fixed position (rad or m) at which they are welded to
    their parent link before planning (``pin.buildReducedModel``); they are not planned.
    """
    if not path.is_file():
        raise InputError(f"URDF file not found: {path}", file=file, field=field)
    urdf_types = read_urdf(path, locked=locked or (), file=file, field=field)
    model = _build_model(path, base, file=file, field=field)
    if locked:
        model = _lock_joints(model, locked, path=path, file=file, field=field)
    model.gravity.setZero()
    root = root_joint_id(base)
    if spacecraft is not None:
        Y = pin.Inertia(
            float(spacecraft.mass),
            np.asarray(spacecraft.com, dtype=float).reshape(3),
            np.asarray(spacecraft.inertia, dtype=float).reshape(3, 3),
        )
        model.inertias[root] = model.inertias[root] + Y

    ids = list(range(root + 1, model.njoints))
    names = tuple(str(model.names[j]) for j in ids)
    if not ids:
        raise InputError(f"{path.name} has no movable joint to plan", file=file, field=field)
    continuous = np.zeros(len(ids), dtype=bool)
    for k, j in enumerate(ids):
        kind = model.joints[j].shortname()
        if kind in _CONTINUOUS:
            continuous[k] = True
        elif kind not in _REVOLUTE | _PRISMATIC:
            utype = urdf_types.get(names[k], kind)
            raise InputError(
                f"joint {names[k]!r} of type {utype!r} cannot be planned: jerkplan plans 1-dof "
                "revolute, continuous and prismatic arm joints only",
                file=file,
                field=field,
            )
    _check_masses(model, root, ids, names, path=path, file=file, field=field)

    ee_id, ee_name = _end_effector(model, end_effector, file=file)
    idx_q = np.array([model.joints[j].idx_q for j in ids], dtype=np.int64)
    idx_v = np.array([model.joints[j].idx_v for j in ids], dtype=np.int64)
    lo = np.array(model.lowerPositionLimit, dtype=float)[idx_q]
    hi = np.array(model.upperPositionLimit, dtype=float)[idx_q]
    none = continuous | (lo >= hi) | (np.abs(lo) >= _HUGE) | (np.abs(hi) >= _HUGE)
    lo = np.where(none, -np.inf, lo)
    hi = np.where(none, np.inf, hi)
    vlim = _limit(np.array(model.velocityLimit, dtype=float)[idx_v])
    tlim = _limit(np.array(model.effortLimit, dtype=float)[idx_v])

    def jacobian(q: Array) -> Array:
        x = configuration_of(model, base, idx_q, continuous, q)
        return generalized_jacobian_at(model, x, ee_id, base_dofs(base))[0]

    return Robot(
        name=str(model.name),
        urdf_path=path,
        base=base,
        model=model,
        joint_names=names,
        n_joints=len(ids),
        q_lower=lo,
        q_upper=hi,
        v_limit=vlim,
        tau_limit=tlim,
        ee_frame_id=ee_id,
        ee_frame_name=ee_name,
        chain=build_chain(model, base),
        idx_q=idx_q,
        continuous=continuous,
        task_rows=choose_task_rows(jacobian, lo, hi),
    )


def _limit(x: Array) -> Array:
    """URDF |limit| values with none (0 or pinocchio's max double) turned into inf."""
    return np.where((x <= 0.0) | (x >= _HUGE), np.inf, x)


def _lock_joints(
    model: pin.Model,
    locked: Mapping[str, float],
    *,
    path: Path,
    file: Path | None,
    field: str,
) -> pin.Model:
    """``model`` with the joints of ``locked`` welded at the given positions."""
    q_ref = pin.neutral(model)
    ids: list[int] = []
    for name, value in locked.items():
        if not model.existJointName(name):
            raise InputError(f"{path.name} has no joint {name!r} to lock", file=file, field=field)
        j = int(model.getJointId(name))
        if model.joints[j].nq != 1:
            raise InputError(f"cannot lock joint {name!r}: not 1-dof", file=file, field=field)
        q_ref[model.joints[j].idx_q] = float(value)
        ids.append(j)
    return pin.buildReducedModel(model, sorted(ids), q_ref)


def _build_model(path: Path, base: BaseKind, *, file: Path | None, field: str) -> pin.Model:
    """``pin.buildModelFromUrdf`` with the chosen root joint, errors turned into InputError."""
    try:
        with _captured_stderr() as err:
            if base == "free-flyer":
                return pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
            if base == "planar":
                return pin.buildModelFromUrdf(str(path), pin.JointModelPlanar())
            return pin.buildModelFromUrdf(str(path))
    except (ValueError, RuntimeError) as exc:
        detail = " ".join((err[0] if err else "").split()) or str(exc)
        raise InputError(
            f"{path} is not a valid URDF: {detail[:300]}", file=file, field=field
        ) from None


def _check_masses(
    model: pin.Model,
    root: int,
    ids: list[int],
    names: tuple[str, ...],
    *,
    path: Path,
    file: Path | None,
    field: str,
) -> None:
    """Reject negative masses, joints that move no inertia, and a singular free base."""
    for k, j in enumerate(ids):
        Y = model.inertias[j]
        if Y.mass < 0 or np.min(np.linalg.eigvalsh(Y.inertia)) < -1e-12:
            raise InputError(
                f"link of joint {names[k]!r} has a negative mass or inertia", file=file, field=field
            )
    # Subtree inertia of each joint (composite, in its own frame): a joint that moves no mass
    # and no inertia has a zero row in the joint-space inertia matrix.
    sub = [pin.Inertia(model.inertias[j]) for j in range(model.njoints)]
    for j in reversed(range(root + 1, model.njoints)):
        p = model.parents[j]
        sub[p] = sub[p] + model.jointPlacements[j].act(sub[j])
    for k, j in enumerate(ids):
        if sub[j].mass <= 0.0 and np.max(np.abs(sub[j].inertia)) <= 0.0:
            raise InputError(
                f"joint {names[k]!r} moves no mass: its links have no <inertial> (or zero "
                "mass and inertia); give them one",
                file=file,
                field=field,
            )
    if root > 0:
        Ic = sub[root].matrix()
        nb = 6 if model.joints[root].nv == 6 else 3
        sel = [0, 1, 2, 3, 4, 5] if nb == 6 else [0, 1, 5]
        block = Ic[np.ix_(sel, sel)]
        if np.min(np.linalg.eigvalsh(block)) <= 1e-12 * max(1.0, np.max(np.abs(block))):
            raise InputError(
                f"{path.name}: the robot's total spatial inertia is singular (no mass on the "
                "base or arm); a free-floating base needs mass: add <inertial> or a spacecraft",
                file=file,
                field=field,
            )


def _end_effector(model: pin.Model, name: str | None, *, file: Path | None) -> tuple[int, str]:
    """The end-effector frame: ``name``, or the last BODY frame in model order."""
    if name is None:
        bodies = [i for i, f in enumerate(model.frames) if f.type == pin.FrameType.BODY]
        fid = bodies[-1] if bodies else len(model.frames) - 1
        return fid, str(model.frames[fid].name)
    if not model.existFrame(name):
        avail = [str(f.name) for f in model.frames if f.type == pin.FrameType.BODY]
        few = ", ".join(avail[-8:])
        raise InputError(
            f"no frame named {name!r} in the URDF; available links include: {few}",
            file=file,
            field="robot.end_effector",
        )
    return int(model.getFrameId(name)), name
