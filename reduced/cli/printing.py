"""The text ``python -m reduced`` prints (its ``--json`` is the same data, one object)."""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from typing import Any


def summary_lines(info: Mapping[str, Any]) -> Iterator[str]:
    """The summary of ``python -m reduced`` as a person reads it."""
    com = info["com_m"]
    yield f"robot: {info['n_links']} links, {len(info['joints'])} revolute joints"
    yield f"total mass      {info['mass_kg'] * 1000:8.1f} g"
    yield f"body length     {info['body_length_m'] * 1000:8.1f} mm (straight)"
    yield f"CoM (head frame) x={com[0] * 1000:.1f} y={com[1] * 1000:.1f} z={com[2] * 1000:.1f} mm"
    yield (
        f"CoM height      {info['com_height_upright_m'] * 1000:8.1f} mm upright, "
        f"{info['com_height_inverted_m'] * 1000:.1f} mm inverted (straight body on flat ground)"
    )
    if "legs" in info:
        legs = info["legs"]
        if legs["links"]:
            yield (
                f"legs            {legs['length_m'] * 100:.1f} cm, "
                f"tilt {legs['tilt_rad']:.3f} rad, "
                f"{legs['bar_mass_kg'] * 1000:.2f} g per bar, on {len(legs['links'])} links"
            )
        else:
            yield "legs            none (limbless)"
    yield (
        "links:  " + "  ".join(f"{ln['name']} {ln['mass_kg'] * 1000:.1f} g" for ln in info["links"])
    )
    yield "joints (head to tail):"
    for j, joint in enumerate(info["joints"], start=1):
        yield (
            f"  {j:2d} {joint['name']:<12} {joint['role']:<8} ±{joint['upper_rad']:.3f} rad, "
            f"{joint['effort_Nm']:.2f} N·m, {joint['velocity_rad_s']:.2f} rad/s"
        )
    yield f"URDF written to {info['urdf']}"
