"""Where a one-leg diagram's righting boundary lies, and how far it moved from a baseline.

The summaries of a sensitivity study (:mod:`reduced.experiment.sensitivity`), for either side:

- A*(ξ): the minimal righting amplitude per ξ [rad] (None where no amplitude rights);
- the largest ξ at which some amplitude rights (None when none does);
- the number of fractional cells (0 < P_sr < 1);
- the **boundary shift** per ξ: index of A*(ξ) of the value − index of A*(ξ) of the baseline,
  in grid steps of A (None where either has no A*; the ξ where exactly one has an A* are
  counted apart, :func:`unmatched_xis`); and the shift of the largest righting ξ, in grid
  steps of ξ.

Each takes leg 0 of a :class:`~reduced.diagram.table.Diagram`; :func:`on_grid` first places
a leg on the study's whole grid.
"""

from __future__ import annotations

import math

import numpy as np

from reduced.diagram.table import MATCH_DIGITS, Diagram
from reduced.protocol import SUCCESS_P_SR, Grid


def on_grid(diagram: Diagram, grid: Grid, index: int = 0) -> Diagram:
    """Leg ``index`` of ``diagram`` (:meth:`Diagram.select_index`) placed on the whole grid
    (cells it lacks are NaN; A and ξ matched to MATCH_DIGITS decimals)."""
    leg = diagram.select_index([index])
    amps, xis = np.array(grid.amplitudes), np.array(grid.xis)
    p = np.full((1, len(amps), len(xis)), np.nan)
    ia = {round(float(a), MATCH_DIGITS): j for j, a in enumerate(amps)}
    ix = {round(float(x), MATCH_DIGITS): k for k, x in enumerate(xis)}
    for j, a in enumerate(leg.amplitudes):
        for k, x in enumerate(leg.xis):
            jj, kk = ia.get(round(float(a), MATCH_DIGITS)), ix.get(round(float(x), MATCH_DIGITS))
            if jj is not None and kk is not None:
                p[0, jj, kk] = leg.p_sr[0, j, k]
    return Diagram(leg.legs_cm, amps, xis, p)


def max_righting_xi(diagram: Diagram) -> float | None:
    """The largest ξ at which some amplitude rights (P_sr ≥ SUCCESS_P_SR), or None."""
    index = _max_righting_index(diagram)
    return None if index is None else float(diagram.xis[index])


def _max_righting_index(diagram: Diagram) -> int | None:
    rights = (diagram.p_sr[0] >= SUCCESS_P_SR).any(axis=0)
    return int(np.nonzero(rights)[0][-1]) if rights.any() else None


def fractional_cells(diagram: Diagram) -> int:
    """The number of cells with 0 < P_sr < 1."""
    p = diagram.p_sr[0]
    return int(((p > 0) & (p < 1)).sum())


def a_star(diagram: Diagram) -> dict[str, float | None]:
    """A*(ξ) as ``{"<xi>": rad or None}``."""
    row = diagram.minimal_amplitudes()[0]
    pairs = zip(diagram.xis, row, strict=True)
    return {f"{x:g}": None if math.isnan(a) else float(a) for x, a in pairs}


def boundary_shift(diagram: Diagram, baseline: Diagram) -> list[int | None]:
    """Per ξ, A*-index of ``diagram`` − A*-index of ``baseline`` [grid steps of A]."""
    return [
        None if b is None or b0 is None else b - b0
        for b, b0 in zip(diagram.boundary(0), baseline.boundary(0), strict=True)
    ]


def xi_shift(diagram: Diagram, baseline: Diagram) -> int | None:
    """Shift of the largest righting ξ against the baseline [grid steps of ξ], or None."""
    k, k0 = _max_righting_index(diagram), _max_righting_index(baseline)
    return None if k is None or k0 is None else k - k0


def unmatched_xis(diagram: Diagram, baseline: Diagram) -> int:
    """The number of ξ at which exactly one of the two has an A* (one rights, the other not):
    a change the boundary shift cannot measure in steps."""
    return sum(
        (b is None) != (b0 is None)
        for b, b0 in zip(diagram.boundary(0), baseline.boundary(0), strict=True)
    )
