"""Predicted (quasi-static) versus simulated (PyBullet) behaviour diagrams.

Both sides write ``DIR/diagram.csv`` (:class:`reduced.diagram.table.Diagram` reads either).
Nothing else of either side is imported: the comparison reads the two files.

**Agreement** per leg length, over the cells both diagrams hold with a defined P_sr:

- *class agreement*: the fraction of cells in the same success class
  (P_sr ≥ reduced.protocol.SUCCESS_P_SR on both sides, or below it on both);
- *boundary offset* per ξ: the index of the minimal righting amplitude (the smallest grid A
  with P_sr ≥ SUCCESS_P_SR) on the simulated side minus the predicted side, in grid steps
  (positive: the simulation needs a larger amplitude). ``None`` when either side has no
  righting amplitude at that ξ.

**Efficiency** (when both files hold the trials' measures: ``landscape diagram --efficiency``
and a ``validate sweep``): per measure of :data:`EFFICIENCY`, the cells where both sides have
a median, their predicted and simulated medians, and Pearson's r of the two (Spearman's ρ,
the r of their ranks, beside it); NaN with fewer than three such cells.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from reduced.diagram.table import MATCH_DIGITS, Diagram
from reduced.errors import InvalidValue
from reduced.protocol import SUCCESS_P_SR
from validation.health import state_of

EFFICIENCY = ("work_per_righting_J", "time_to_right_s")  # measures compared per cell


@dataclass
class Correlation:
    """Predicted against simulated per-cell medians of one measure, for one leg length.

    Attributes:
        measure: The measure (a :data:`reduced.diagram.table.TRIAL_MEASURES` name).
        predicted: Predicted medians of the cells where both sides have one.
        simulated: Simulated medians of the same cells.
        pearson_r: Pearson's correlation coefficient (NaN with fewer than 3 cells).
        spearman_rho: Spearman's rank correlation (NaN with fewer than 3 cells).
    """

    measure: str
    predicted: np.ndarray
    simulated: np.ndarray
    pearson_r: float
    spearman_rho: float


def correlation(measure: str, predicted: np.ndarray, simulated: np.ndarray) -> Correlation:
    """:class:`Correlation` of two per-cell grids of one measure (NaN where undefined)."""
    both = np.isfinite(predicted) & np.isfinite(simulated)
    x, y = predicted[both], simulated[both]
    if len(x) < 3:
        return Correlation(measure, x, y, math.nan, math.nan)
    from scipy.stats import pearsonr, spearmanr

    return Correlation(
        measure, x, y, float(pearsonr(x, y).statistic), float(spearmanr(x, y).statistic)
    )


@dataclass
class Agreement:
    """How well the predicted diagram matches the simulated one, for one leg length.

    Attributes:
        leg_cm: Leg length [cm].
        cells: Cells compared (defined on both sides).
        same_class: Fraction of them in the same success class.
        boundary_offset: Per ξ (``xis``), simulated − predicted minimal righting amplitude
            index [grid steps], or ``None``.
        xis: The ξ values of ``boundary_offset``.
        predicted: The predicted diagram (this leg) restricted to the common grid.
        simulated: The simulated diagram (this leg) restricted to the common grid.
        efficiency: One :class:`Correlation` per :data:`EFFICIENCY` measure both files hold.
    """

    leg_cm: float
    cells: int
    same_class: float
    boundary_offset: list[int | None]
    xis: list[float]
    predicted: Diagram = field(repr=False)
    simulated: Diagram = field(repr=False)
    efficiency: list[Correlation] = field(default_factory=list, repr=False)

    def mean_abs_offset(self) -> float:
        """Mean |boundary offset| over the ξ where both sides have a boundary [grid steps]."""
        values = [abs(v) for v in self.boundary_offset if v is not None]
        return float(np.mean(values)) if values else math.nan


def agreement(predicted: Diagram, simulated: Diagram) -> Agreement:
    """Class agreement and boundary offsets of one leg length (each diagram holds that one
    leg) on the grid the two diagrams share."""
    amps = _common(predicted.amplitudes, simulated.amplitudes)
    xis = _common(predicted.xis, simulated.xis)
    leg = float(predicted.legs_cm[0])
    if len(amps) == 0 or len(xis) == 0:
        raise InvalidValue("diagrams", f"leg {leg:g} cm", "share no grid cell (A, ξ)")
    pred, sim = predicted.restrict(amps, xis), simulated.restrict(amps, xis)
    both = np.isfinite(pred.p_sr[0]) & np.isfinite(sim.p_sr[0])
    same = (pred.p_sr[0] >= SUCCESS_P_SR) == (sim.p_sr[0] >= SUCCESS_P_SR)
    cells = int(both.sum())
    offsets = [
        None if p is None or s is None else s - p
        for p, s in zip(pred.boundary(0), sim.boundary(0), strict=True)
    ]
    efficiency = [
        correlation(name, pred.measures[name][0], sim.measures[name][0])
        for name in EFFICIENCY
        if name in pred.measures and name in sim.measures
    ]
    return Agreement(
        leg,
        cells,
        float(same[both].mean()) if cells else math.nan,
        offsets,
        [float(x) for x in xis],
        pred,
        sim,
        efficiency,
    )


def _common(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Values of ``a`` that ``b`` holds too (matched to MATCH_DIGITS decimals)."""
    keys = {round(float(v), MATCH_DIGITS) for v in b}
    return np.array([v for v in a if round(float(v), MATCH_DIGITS) in keys])


def compare(predicted: str | Path, simulated: str | Path) -> list[Agreement]:
    """Agreement per leg length present in both diagram files."""
    pred, sim = Diagram.read_csv(predicted), Diagram.read_csv(simulated)
    legs = sorted(set(pred.legs_cm.tolist()) & set(sim.legs_cm.tolist()))
    if not legs:
        raise InvalidValue(
            "diagrams",
            f"legs {pred.legs_cm.tolist()} vs {sim.legs_cm.tolist()} cm",
            "no leg length in common",
        )
    return [agreement(pred.select([leg]), sim.select([leg])) for leg in legs]


def invalid_cells(simulated: str | Path) -> dict[float, dict[str, dict[str, int]]]:
    """Per leg length and health state, the invalid trials of a simulated diagram and the cells
    holding them: ``{leg_cm: {state: {"trials": n, "cells": m}}}`` (validation.health states;
    empty for a diagram without ``valid`` and ``health`` columns)."""
    path = Path(simulated)
    if path.is_dir():
        path = path / "diagram.csv"
    found: dict[float, dict[str, list[tuple[float, float]]]] = {}
    with open(path, newline="") as fh:
        for row in csv.DictReader(fh):
            if row.get("valid") != "0" or row.get("health") is None:
                continue
            cell = (round(float(row["A_rad"]), MATCH_DIGITS), round(float(row["xi"]), MATCH_DIGITS))
            found.setdefault(float(row["leg_cm"]), {}).setdefault(
                state_of(row["health"]), []
            ).append(cell)
    return {
        leg: {s: {"trials": len(c), "cells": len(set(c))} for s, c in sorted(states.items())}
        for leg, states in sorted(found.items())
    }
