r"""The behaviour diagram: P_sr over the (A, ξ) grid per leg length, for both sides.

The quasi-static prediction (``landscape diagram``) and the PyBullet simulation
(``validate sweep``) both produce a :class:`Diagram`, and ``validate compare`` reads two of
them back from their ``diagram.csv`` files (one codec for both: :mod:`reduced.diagram.codec`).
A cell that was not run holds NaN.

The **minimal righting amplitude** A*(ξ) is the smallest amplitude of the grid whose cell has
:math:`P_\text{sr} \ge` :data:`reduced.protocol.SUCCESS_P_SR` (NaN / ``None`` when none does).

A file may hold per-trial measures (:data:`TRIAL_MEASURES`: time to right [s], work [J], work
to right [J], peak torque [N·m], work per righting [J]; the simulated one has them) and a
``valid`` column (0/1); :meth:`Diagram.read_csv` then gives each cell's medians of them
(:func:`cell_median` over its valid trials).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from reduced.diagram.codec import (
    COMMON_COLUMNS,
    MATCH_DIGITS,
    TRIAL_MEASURES,
    read_cells,
    write_diagram_csv,
)
from reduced.diagram.codec import DIAGRAM_CSV as DIAGRAM_CSV  # re-exported: read here before 0.3.0
from reduced.diagram.codec import REQUIRED as REQUIRED  # re-exported, as DIAGRAM_CSV
from reduced.errors import InvalidValue
from reduced.protocol import SUCCESS_P_SR
from reduced.run.files import json_safe

CSV_HEADER = COMMON_COLUMNS  # the predicted file's columns (then the measures, when computed)


def cell_median(values: list[float]) -> float:
    """The median of a cell's trials' values where defined (finite); NaN when none is.

    A trial that never righted has no time or work to right and no work per righting
    (NaN), so their medians are over the trials that righted.
    """
    finite = [v for v in values if math.isfinite(v)]
    return float(np.median(finite)) if finite else math.nan


@dataclass
class Diagram:
    """P_sr over (leg, A, ξ), with the trials behind it when they are known.

    Attributes:
        legs_cm: Leg lengths (L,) [cm], ascending.
        amplitudes: Amplitudes A (nA,) [rad], ascending.
        xis: Spatial frequencies ξ (nX,), ascending.
        p_sr: Self-righting probability per cell (L, nA, nX); NaN where not run (or no valid
            trial).
        seeds: Trial seeds (L, nA, nX, R), or None when read from a file.
        rolls: Signed rolls per cycle of each trial (L, nA, nX, R), or None.
        measures: Per-cell medians (L, nA, nX) of the :data:`TRIAL_MEASURES` known, by the
            measure's name (NaN where a cell has no value).
        trial_measures: Each trial's :data:`TRIAL_MEASURES`, in that order
            (L, nA, nX, R, len(TRIAL_MEASURES)), when they were computed with the trials
            (then written as columns of ``diagram.csv``); None otherwise.
    """

    legs_cm: np.ndarray
    amplitudes: np.ndarray
    xis: np.ndarray
    p_sr: np.ndarray
    seeds: np.ndarray | None = None
    rolls: np.ndarray | None = None
    measures: dict[str, np.ndarray] = field(default_factory=dict)
    trial_measures: np.ndarray | None = None

    @property
    def trials(self) -> int | None:
        """Trials per cell, when the trials are known."""
        return None if self.rolls is None else int(self.rolls.shape[-1])

    def index(self, leg_cm: float) -> int:
        """Index of a leg length in :attr:`legs_cm`."""
        hits = np.nonzero(np.isclose(self.legs_cm, float(leg_cm), rtol=0.0, atol=1e-9))[0]
        if len(hits) == 0:
            raise InvalidValue("leg_cm", leg_cm, f"is not in the diagram ({self.legs_cm})")
        return int(hits[0])

    def minimal_amplitudes(self) -> np.ndarray:
        """A*(ξ) [rad] per leg (L, nX); NaN where no amplitude of the grid rights."""
        return first_righting(self.p_sr, self.amplitudes)

    def boundary(self, index: int) -> list[int | None]:
        """Per ξ, the amplitude index of A*(ξ) for leg ``index`` (None where none rights)."""
        ok = self.p_sr[index] >= SUCCESS_P_SR
        return [int(np.argmax(col)) if col.any() else None for col in ok.T]

    def a_star(self) -> dict[str, dict[str, float | None]]:
        """A*(ξ) as ``{leg_cm: {xi: rad or None}}`` (keys formatted with ``%g``)."""
        table = self.minimal_amplitudes()
        return {
            f"{leg:g}": {
                f"{xi:g}": None if math.isnan(a) else float(a)
                for xi, a in zip(self.xis, row, strict=True)
            }
            for leg, row in zip(self.legs_cm, table, strict=True)
        }

    def cells(self) -> list[dict[str, float | None]]:
        """One ``{leg_cm, A, xi, P_sr}`` record per cell that was run, with the medians of
        :attr:`measures` (``median_<measure>``, None where undefined) when there are any."""
        return [
            {
                "leg_cm": float(leg),
                "A": float(a),
                "xi": float(x),
                "P_sr": float(self.p_sr[i, j, k]),
                **{
                    f"median_{name}": json_safe(grid[i, j, k])
                    for name, grid in self.measures.items()
                },
            }
            for i, leg in enumerate(self.legs_cm)
            for j, a in enumerate(self.amplitudes)
            for k, x in enumerate(self.xis)
            if np.isfinite(self.p_sr[i, j, k])
        ]

    def select(self, legs_cm: list[float]) -> Diagram:
        """The diagram of these leg lengths only."""
        return self.select_index([self.index(leg) for leg in legs_cm])

    def select_index(self, indices: list[int]) -> Diagram:
        """The diagram of the legs at these indices of :attr:`legs_cm` only (the way to pick a
        robot when several share a leg label), with their trials and measures."""
        idx = list(indices)
        pick = None if self.seeds is None else self.seeds[idx]
        rolls = None if self.rolls is None else self.rolls[idx]
        measures = {k: v[idx] for k, v in self.measures.items()}
        per_trial = None if self.trial_measures is None else self.trial_measures[idx]
        return Diagram(
            self.legs_cm[idx],
            self.amplitudes,
            self.xis,
            self.p_sr[idx],
            pick,
            rolls,
            measures,
            per_trial,
        )

    def restrict(self, amplitudes: np.ndarray, xis: np.ndarray) -> Diagram:
        """The diagram on a sub-grid of its amplitudes and ξ (values it holds)."""
        ia = _positions(self.amplitudes, amplitudes, "amplitudes")
        ix = _positions(self.xis, xis, "xis")
        sub = np.ix_(range(len(self.legs_cm)), ia, ix)
        seeds = None if self.seeds is None else self.seeds[sub]
        rolls = None if self.rolls is None else self.rolls[sub]
        measures = {k: v[sub] for k, v in self.measures.items()}
        per_trial = None if self.trial_measures is None else self.trial_measures[sub]
        return Diagram(
            self.legs_cm,
            self.amplitudes[ia],
            self.xis[ix],
            self.p_sr[sub],
            seeds,
            rolls,
            measures,
            per_trial,
        )

    def write_csv(self, path: str | Path) -> None:
        """Write the tidy table of the trials atomically (:mod:`reduced.diagram.codec`): one
        row per trial, header :data:`CSV_HEADER`, then the :data:`TRIAL_MEASURES` when
        :attr:`trial_measures` holds them."""
        if self.seeds is None or self.rolls is None:
            raise InvalidValue("diagram", "P_sr only", "has no trials to write")
        extra = self.trial_measures
        columns = CSV_HEADER + (() if extra is None else TRIAL_MEASURES)
        rows = (
            [
                float(self.legs_cm[i]),
                float(self.amplitudes[j]),
                float(self.xis[k]),
                r,
                int(seed),
                float(self.rolls[i, j, k, r]),
                float(self.p_sr[i, j, k]),
                *([] if extra is None else [float(v) for v in extra[i, j, k, r]]),
            ]
            for (i, j, k, r), seed in np.ndenumerate(self.seeds)
        )
        write_diagram_csv(path, columns, rows)

    @classmethod
    def read_csv(cls, path: str | Path) -> Diagram:
        """The diagram in a ``diagram.csv`` (or a directory holding one), either side's
        (:func:`reduced.diagram.codec.read_cells`).

        Cells absent from the file are NaN; the per-cell medians of the
        :data:`TRIAL_MEASURES` present become :attr:`measures`.
        """
        values, found = read_cells(path)
        legs, amps, xis = (np.array(sorted({key[n] for key in values})) for n in range(3))
        medians = {
            name: {key: cell_median(trials) for key, trials in cells.items()}
            for name, cells in found.items()
        }
        grids = {}
        for name, table in (("P_sr", values), *medians.items()):
            grid = np.full((len(legs), len(amps), len(xis)), np.nan)
            for (leg, a, x), v in table.items():
                at = np.searchsorted(legs, leg), np.searchsorted(amps, a), np.searchsorted(xis, x)
                grid[at] = v
            grids[name] = grid
        return cls(legs, amps, xis, grids.pop("P_sr"), measures=grids)


def first_righting(p: np.ndarray, amplitudes: np.ndarray) -> np.ndarray:
    """Smallest amplitude along axis −2 of ``p`` with P_sr ≥ SUCCESS_P_SR, NaN if none."""
    ok = np.asarray(p) >= SUCCESS_P_SR
    a = np.where(ok, np.asarray(amplitudes)[:, None], np.inf).min(axis=-2)
    return np.where(np.isfinite(a), a, np.nan)


def _positions(have: np.ndarray, want: np.ndarray, name: str) -> np.ndarray:
    """Indices of ``want`` in ``have`` (both matched to MATCH_DIGITS decimals)."""
    keys = {round(float(v), MATCH_DIGITS): i for i, v in enumerate(have)}
    try:
        return np.array([keys[round(float(v), MATCH_DIGITS)] for v in want], dtype=int)
    except KeyError as err:
        raise InvalidValue(name, float(err.args[0]), "is not in the diagram") from err
