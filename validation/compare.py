"""Predicted (quasi-static) versus simulated (PyBullet) behaviour diagrams.

Both sides write ``DIR/diagram.csv``, tidy, with at least the columns leg_cm, A_rad, xi and
P_sr (the cell's value, repeated on each of its rows). Nothing else of either side is
imported: the comparison reads the two files.

**Agreement** per leg length, over the cells both diagrams hold with a defined P_sr:

- *class agreement*: the fraction of cells in the same success class
  (P_sr ≥ reduced.protocol.SUCCESS_P_SR on both sides, or below it on both);
- *boundary offset* per ξ: the index of the minimal righting amplitude (the smallest grid A
  with P_sr ≥ SUCCESS_P_SR) on the simulated side minus the predicted side, in grid steps
  (positive: the simulation needs a larger amplitude). ``None`` when either side has no
  righting amplitude at that ξ.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from reduced.errors import InvalidValue
from reduced.protocol import SUCCESS_P_SR
from validation.health import state_of

REQUIRED = ("leg_cm", "A_rad", "xi", "P_sr")
MATCH_DIGITS = 9  # A and ξ are matched after rounding to this many decimals


@dataclass
class Diagram:
    """One leg length's P_sr over the grid.

    Attributes:
        leg_cm: Leg length [cm].
        amplitudes: Sorted amplitudes A [rad], shape (nA,).
        xis: Sorted spatial frequencies ξ, shape (nξ,).
        p_sr: P_sr per cell, shape (nA, nξ); NaN where the file has no (defined) value.
    """

    leg_cm: float
    amplitudes: np.ndarray
    xis: np.ndarray
    p_sr: np.ndarray

    def boundary(self) -> list[int | None]:
        """Per ξ, the index of the smallest amplitude that rights (P_sr ≥ SUCCESS_P_SR)."""
        out: list[int | None] = []
        for j in range(len(self.xis)):
            hits = np.nonzero(self.p_sr[:, j] >= SUCCESS_P_SR)[0]
            out.append(int(hits[0]) if len(hits) else None)
        return out


def read_diagrams(path: str | Path) -> dict[float, Diagram]:
    """The diagrams per leg length in a ``diagram.csv`` file (or a directory holding one)."""
    path = Path(path)
    if path.is_dir():
        path = path / "diagram.csv"
    try:
        with open(path, newline="") as fh:
            reader = csv.DictReader(fh)
            missing = [c for c in REQUIRED if c not in (reader.fieldnames or [])]
            if missing:
                raise InvalidValue(str(path), reader.fieldnames, f"lacks columns {missing}")
            cells: dict[float, dict[tuple[float, float], float]] = {}
            for line, row in enumerate(reader, start=2):
                try:
                    leg, A, xi = (float(row[c]) for c in REQUIRED[:3])
                    value = float(row["P_sr"]) if row["P_sr"] not in ("", "nan") else math.nan
                except (TypeError, ValueError) as err:
                    raise InvalidValue(f"{path}:{line}", row, "is not numeric") from err
                key = (round(A, MATCH_DIGITS), round(xi, MATCH_DIGITS))
                cells.setdefault(leg, {})[key] = value
    except OSError as err:
        raise InvalidValue("diagram", str(path), f"cannot be read ({err.strerror})") from err
    out = {}
    for leg, values in sorted(cells.items()):
        amps = np.array(sorted({a for a, _ in values}))
        xis = np.array(sorted({x for _, x in values}))
        grid = np.full((len(amps), len(xis)), np.nan)
        for (a, x), v in values.items():
            grid[np.searchsorted(amps, a), np.searchsorted(xis, x)] = v
        out[leg] = Diagram(leg, amps, xis, grid)
    return out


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
        predicted: The predicted diagram restricted to the common grid.
        simulated: The simulated diagram restricted to the common grid.
    """

    leg_cm: float
    cells: int
    same_class: float
    boundary_offset: list[int | None]
    xis: list[float]
    predicted: Diagram = field(repr=False)
    simulated: Diagram = field(repr=False)

    def mean_abs_offset(self) -> float:
        """Mean |boundary offset| over the ξ where both sides have a boundary [grid steps]."""
        values = [abs(v) for v in self.boundary_offset if v is not None]
        return float(np.mean(values)) if values else math.nan


def _restrict(d: Diagram, amps: np.ndarray, xis: np.ndarray) -> Diagram:
    ia = np.searchsorted(d.amplitudes, amps)
    ix = np.searchsorted(d.xis, xis)
    return Diagram(d.leg_cm, amps, xis, d.p_sr[np.ix_(ia, ix)])


def agreement(predicted: Diagram, simulated: Diagram) -> Agreement:
    """Class agreement and boundary offsets on the grid the two diagrams share."""
    amps = np.intersect1d(predicted.amplitudes, simulated.amplitudes)
    xis = np.intersect1d(predicted.xis, simulated.xis)
    if len(amps) == 0 or len(xis) == 0:
        raise InvalidValue("diagrams", f"leg {predicted.leg_cm:g} cm", "share no grid cell (A, ξ)")
    pred, sim = _restrict(predicted, amps, xis), _restrict(simulated, amps, xis)
    both = np.isfinite(pred.p_sr) & np.isfinite(sim.p_sr)
    same = (pred.p_sr >= SUCCESS_P_SR) == (sim.p_sr >= SUCCESS_P_SR)
    cells = int(both.sum())
    offsets = [
        None if p is None or s is None else s - p
        for p, s in zip(pred.boundary(), sim.boundary(), strict=True)
    ]
    return Agreement(
        predicted.leg_cm,
        cells,
        float(same[both].mean()) if cells else math.nan,
        offsets,
        [float(x) for x in xis],
        pred,
        sim,
    )


def compare(predicted: str | Path, simulated: str | Path) -> list[Agreement]:
    """Agreement per leg length present in both diagram files."""
    pred, sim = read_diagrams(predicted), read_diagrams(simulated)
    legs = sorted(set(pred) & set(sim))
    if not legs:
        raise InvalidValue(
            "diagrams", f"legs {sorted(pred)} vs {sorted(sim)} cm", "no leg length in common"
        )
    return [agreement(pred[leg], sim[leg]) for leg in legs]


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
