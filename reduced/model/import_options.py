"""The import options of a user's URDF as a person types them: ``--roles``, ``--dorsal-axis``,
``--spine``, ``--lock`` (:func:`reduced.model.imported.import_urdf` takes their values)."""

from __future__ import annotations

import numpy as np

from reduced.errors import InvalidValue
from reduced.model.morphology import ROLES
from reduced.model.units import parse_angle

DORSAL_AXES = {
    f"{sign}{axis}": value * np.eye(3)[k]
    for k, axis in enumerate("xyz")
    for sign, value in (("+", 1.0), ("-", -1.0), ("", 1.0))
}


def parse_dorsal_axis(text: str) -> np.ndarray:
    """The base link's dorsal axis from ``±x``, ``±y`` or ``±z`` (unit vector)."""
    key = text.strip().lower()
    if key not in DORSAL_AXES:
        raise InvalidValue("--dorsal-axis", text, "expected one of +x, -x, +y, -y, +z, -z")
    return DORSAL_AXES[key]


def parse_spine(text: str) -> tuple[str, ...]:
    """Spine joint names, base to far end, from ``J1,J2,…``."""
    names = tuple(n.strip() for n in text.split(",") if n.strip())
    if not names:
        raise InvalidValue("--spine", text, "expected joint names J1,J2,…")
    if len(set(names)) != len(names):
        raise InvalidValue("--spine", text, "names a joint twice")
    return names


def _pairs(text: str, option: str, value: str) -> list[tuple[str, str, str]]:
    """(name, value text, item) of each ``NAME=VALUE`` item of ``text``, empty items skipped
    (``value`` names the right-hand side in the error)."""
    out = []
    for item in text.split(","):
        if not item.strip():
            continue
        name, sep, right = item.partition("=")
        if not sep or not name.strip():
            raise InvalidValue(option, item, f"expected NAME={value}")
        out.append((name.strip(), right.strip(), item))
    return out


def parse_lock(text: str) -> dict[str, float]:
    """Locked joint angles [rad] from ``NAME=ANGLE,…`` (any angle notation)."""
    return {
        name: parse_angle(v, f"--lock {name}") for name, v, _ in _pairs(text, "--lock", "ANGLE")
    }


def parse_roles(text: str) -> dict[str, str]:
    """Joint roles from ``name=role,name=role`` text (role ``vertical`` or ``lateral``)."""
    roles = {}
    for name, role, item in _pairs(text, "--roles", f"ROLE with ROLE in {ROLES}"):
        if role not in ROLES:
            raise InvalidValue("--roles", item, f"expected NAME=ROLE with ROLE in {ROLES}")
        roles[name] = role
    return roles
