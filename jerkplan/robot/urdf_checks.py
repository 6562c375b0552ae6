"""A plain XML read of a URDF, before Pinocchio's: the checks urdfdom does not make.

urdfdom (through ``pin.buildModelFromUrdf``) silently reads a malformed number such as
``izz="0,25"`` as something else, accepts ``nan`` and ``inf``, a zero joint axis and
``<mimic>`` joints (which jerkplan does not model). This module parses the file with the
standard library's expat, refusing any DOCTYPE (so no entity declaration, hence no entity
expansion bomb), and raises ``InputError`` naming the file and line, the link or joint, the
attribute, what was expected and what was found.
"""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from collections.abc import Collection
from pathlib import Path
from xml.parsers import expat

from jerkplan.errors import InputError

__all__ = ["read_urdf"]

# A decimal number as URDF writes it: no nan/inf, no "1_0" or "0,25" (which float() or C++
# stream parsing would take differently).
_NUMBER = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")
_AXIS_TOL = 1e-12
_INERTIA = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
_LIMIT = ("lower", "upper", "effort", "velocity")


class _RefusedError(Exception):
    """A DOCTYPE or entity declaration met while parsing."""


def _parse(
    path: Path, *, file: Path | None, field: str
) -> tuple[ET.Element, dict[ET.Element, int]]:
    """The element tree of ``path`` and the line of every element; DOCTYPE refused."""
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise InputError(f"cannot read {path}: {exc}", file=file, field=field) from None
    builder = ET.TreeBuilder()
    lines: dict[ET.Element, int] = {}
    parser = expat.ParserCreate()

    def start(tag: str, attrs: dict[str, str]) -> None:
        lines[builder.start(tag, attrs)] = parser.CurrentLineNumber

    def refuse(*_: object) -> None:
        raise _RefusedError

    parser.StartElementHandler = start
    parser.EndElementHandler = builder.end
    parser.StartDoctypeDeclHandler = refuse
    parser.EntityDeclHandler = refuse
    try:
        parser.Parse(data, True)
    except _RefusedError:
        raise InputError(
            f"{path}:{parser.CurrentLineNumber}: a DOCTYPE or ENTITY declaration is not "
            "accepted in a URDF (entity expansion); remove it",
            file=file,
            field=field,
        ) from None
    except expat.ExpatError as exc:
        raise InputError(
            f"{path}:{exc.lineno}: not well-formed XML ({expat.ErrorString(exc.code)})",
            file=file,
            field=field,
        ) from None
    return builder.close(), lines


def read_urdf(
    path: Path, *, locked: Collection[str] = (), file: Path | None = None, field: str = "robot.urdf"
) -> dict[str, str]:
    """Check the URDF at ``path``; return joint name -> URDF joint type.

    Checks: the root element is <robot>; every number of an inertial's origin (xyz, rpy),
    mass (value, >= 0) and inertia (ixx..izz), and of a joint's origin, axis and limit (lower,
    upper, effort, velocity) is a finite decimal number (3 of them for xyz, rpy); a moving
    joint's axis is not zero; no joint that stays a joint has a <mimic> (those in ``locked``
    are welded before planning, so they may).

    Raises:
        InputError: unreadable or not well-formed XML, a DOCTYPE, or a failed check.
    """
    root, lines = _parse(path, file=file, field=field)
    if root.tag != "robot":
        raise InputError(
            f"{path} is not a URDF: root element <{root.tag}>, expected <robot>",
            file=file,
            field=field,
        )

    def fail(el: ET.Element, owner: str, what: str) -> InputError:
        return InputError(f"{path}:{lines.get(el, 0)}: {owner}: {what}", file=file, field=field)

    def numbers(el: ET.Element | None, owner: str, attr: str, count: int) -> list[float] | None:
        """The ``count`` numbers of attribute ``attr`` of ``el``, None if el or attr is absent."""
        if el is None or attr not in el.attrib:
            return None
        text = el.attrib[attr]
        parts = text.split()
        ok = len(parts) == count and all(_NUMBER.fullmatch(p) for p in parts)
        values = [float(p) for p in parts] if ok else []
        if not ok or not all(math.isfinite(v) for v in values):
            expected = "a finite number" if count == 1 else f"{count} finite numbers"
            found = text if len(text) <= 40 else text[:37] + "..."
            raise fail(el, owner, f"<{el.tag} {attr}>: expected {expected}, found {found!r}")
        return values

    for link in root.iter("link"):
        owner = f"link {link.get('name', '?')!r}"
        inertial = link.find("inertial")
        if inertial is None:
            continue
        origin = inertial.find("origin")
        numbers(origin, owner, "xyz", 3)
        numbers(origin, owner, "rpy", 3)
        mass_el = inertial.find("mass")
        mass = numbers(mass_el, owner, "value", 1)
        if mass_el is not None and mass is not None and mass[0] < 0.0:
            raise fail(mass_el, owner, f"<mass value>: expected >= 0 kg, found {mass[0]!r}")
        inertia = inertial.find("inertia")
        for attr in _INERTIA:
            numbers(inertia, owner, attr, 1)

    types: dict[str, str] = {}
    for joint in root.iter("joint"):
        name = joint.get("name", "")
        kind = joint.get("type", "")
        types[name] = kind
        owner = f"joint {name!r}"
        origin = joint.find("origin")
        numbers(origin, owner, "xyz", 3)
        numbers(origin, owner, "rpy", 3)
        axis_el = joint.find("axis")
        axis = numbers(axis_el, owner, "xyz", 3)
        limit = joint.find("limit")
        for attr in _LIMIT:
            numbers(limit, owner, attr, 1)
        if kind == "fixed":
            continue
        if axis_el is not None and axis is not None and math.hypot(*axis) < _AXIS_TOL:
            raise fail(
                axis_el,
                owner,
                f"<axis xyz>: expected a non-zero axis, found {axis_el.get('xyz')!r}",
            )
        mimic = joint.find("mimic")
        if mimic is not None and name not in locked:
            raise fail(
                mimic,
                owner,
                f"<mimic joint={mimic.get('joint', '?')!r}>: expected an independent joint, "
                "found a mimic joint (not modelled by jerkplan); make it fixed, or remove "
                "<mimic> to plan it on its own",
            )
    return types
