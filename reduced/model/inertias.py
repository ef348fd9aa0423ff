"""What a user's URDF says about its inertias that a person should know before trusting it."""

from __future__ import annotations

import xml.etree.ElementTree as ET

_LIST_SHOWN = 4  # link names a warning line lists
_INERTIA_KEYS = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")


def _names(names: list[str]) -> str:
    shown = ", ".join(names[:_LIST_SHOWN])
    return shown + (f" and {len(names) - _LIST_SHOWN} more" if len(names) > _LIST_SHOWN else "")


def _count(names: list[str]) -> str:
    return f"{len(names)} link" + ("s" if len(names) > 1 else "")


def placeholder_warnings(root: ET.Element) -> tuple[str, ...]:
    """One line per kind of placeholder inertia: 0 kg links, 1 kg unit-inertia links."""
    massless, unit = [], []
    for link in root.findall("link"):
        inertial = link.find("inertial")
        mass_el = None if inertial is None else inertial.find("mass")
        mass = 0.0 if mass_el is None else float(mass_el.get("value", "0"))
        inertia = None if inertial is None else inertial.find("inertia")
        values = [] if inertia is None else [float(inertia.get(k, "0")) for k in _INERTIA_KEYS]
        if mass == 0.0:
            massless.append(link.get("name", ""))
        elif mass == 1.0 and values == [1.0, 0.0, 0.0, 1.0, 0.0, 1.0]:
            unit.append(link.get("name", ""))
    lines = []
    if massless:
        lines.append(
            f"warning: {_count(massless)} of 0 kg (no <inertial> or mass 0; loaded as 0 kg "
            f"in Pinocchio and PyBullet alike): {_names(massless)}"
        )
    if unit:
        lines.append(
            f"warning: {_count(unit)} of 1 kg with unit inertia (placeholder values, loaded "
            f"as given): {_names(unit)}"
        )
    return tuple(lines)
