"""Recommended gaits of one leg length, read from a simulated diagram and its margin maps.

Among the cells of ``validate sweep``'s diagram that right (P_sr ≥
:data:`reduced.protocol.SUCCESS_P_SR`) and have medians of the trials' measures:

- **cheapest**: the lowest median work per righting [J];
- **fastest**: the lowest median time to right [s];
- **most robust**: the best margin along :data:`ROBUST_AXES` in turn (the steepest slope that
  rights first, then the lowest torque fraction), from the ``robustness_<axis>.csv`` maps of
  ``validate robustness --map``; among the cells both maps hold (or the one map present).

Ties go to the smaller amplitude, then the smaller |ξ|. Each recommendation carries its cell's
P_sr, medians and margins.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from reduced.diagram.table import Diagram
from reduced.errors import InvalidValue
from reduced.experiment.robustness import axis_named
from reduced.experiment.robustness_report import margin_key
from reduced.protocol import SUCCESS_P_SR
from reduced.run.files import json_safe

ROBUST_AXES = ("slope", "torque")  # the axes of "most robust", in order of precedence


@dataclass
class Choice:
    """One cell that rights and what is known of it.

    Attributes:
        amplitude: A [rad].
        xi: ξ.
        p_sr: Simulated P_sr.
        medians: The cell's medians by measure name (``work_per_righting_J``, …).
        margins: Margin per axis (``{"margin": value, "unit": …, "censored": bool}``).
    """

    amplitude: float
    xi: float
    p_sr: float
    medians: dict[str, float]
    margins: dict[str, dict[str, object]] = field(default_factory=dict)

    def record(self) -> dict[str, object]:
        """A JSON-ready record."""
        return {
            "A_rad": self.amplitude,
            "xi": self.xi,
            "P_sr": self.p_sr,
            **{f"median_{k}": json_safe(v) for k, v in self.medians.items()},
            "margins": self.margins,
        }


def choices(diagram: Diagram, leg_cm: float, margins: dict) -> list[Choice]:
    """The cells of leg ``leg_cm`` that right and have medians of work and time to right."""
    i = diagram.index(leg_cm)
    need = ("work_per_righting_J", "time_to_right_s")
    missing = [m for m in need if m not in diagram.measures]
    if missing:
        raise InvalidValue("simulated diagram", missing, "has no such measures (rerun the sweep)")
    out = []
    for j, a in enumerate(diagram.amplitudes):
        for k, x in enumerate(diagram.xis):
            medians = {name: float(grid[i, j, k]) for name, grid in diagram.measures.items()}
            if diagram.p_sr[i, j, k] >= SUCCESS_P_SR and all(
                math.isfinite(medians[m]) for m in need
            ):
                key = margin_key(a, x)
                cell_margins = {ax: cells[key] for ax, cells in margins.items() if key in cells}
                out.append(
                    Choice(float(a), float(x), float(diagram.p_sr[i, j, k]), medians, cell_margins)
                )
    return out


def _tie(c: Choice) -> tuple[float, float]:
    return (c.amplitude, abs(c.xi))


def recommend(candidates: list[Choice]) -> dict[str, Choice | None]:
    """The cheapest, fastest and most robust of ``candidates`` (module docstring)."""
    if not candidates:
        return {"cheapest": None, "fastest": None, "most_robust": None}
    cheapest = min(candidates, key=lambda c: (c.medians["work_per_righting_J"], *_tie(c)))
    fastest = min(candidates, key=lambda c: (c.medians["time_to_right_s"], *_tie(c)))
    axes = [ax for ax in ROBUST_AXES if any(ax in c.margins for c in candidates)]
    held = [c for c in candidates if all(ax in c.margins for ax in axes)]
    robust = None
    if axes and held:

        def score(c: Choice) -> tuple:
            # larger is better on every axis: a −1-severity axis's margin counts negated
            return tuple(axis_named(ax).severe * float(c.margins[ax]["margin"]) for ax in axes)

        robust = max(held, key=lambda c: (*score(c), *(-v for v in _tie(c))))
    return {"cheapest": cheapest, "fastest": fastest, "most_robust": robust}
