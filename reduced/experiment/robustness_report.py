"""What both sides write of a margin search: its printout, the map's CSV and its heatmap.

A **margin map** is one record per cell, :meth:`reduced.experiment.robustness.Margin.to_dict` with
the cell's ``A_rad`` and ``xi``. Its CSV (:data:`CSV_COLUMNS`, one row per cell, floats by
``repr``) and its heatmap (:func:`save_margin_heatmap`, the behaviour-diagram orientation of
:mod:`reduced.diagram.heatmap`) are the same for ``validate robustness --map`` and ``landscape
robustness --map``; so is the printout of one cell's margin (:func:`margin_lines`).
"""

from __future__ import annotations

import csv
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from reduced.diagram.heatmap import save_heatmap
from reduced.diagram.table import MATCH_DIGITS, Diagram
from reduced.experiment.robustness import Axis
from reduced.model.units import format_angle
from reduced.protocol import SUCCESS_P_SR

CSV_COLUMNS = (
    "leg_cm",
    "A_rad",
    "xi",
    "axis",
    "unit",
    "margin",
    "censored",
    "resolution",
    "evaluations",
    "non_monotone",
    "P_sr_mildest",
)
INVALID_NOTE = "(P_sr counts an invalid trial as not righting; P_sr(valid) is the diagram's)"
NO_MARGIN = "no margin (does not right at the mildest value)"  # the heatmap's grey cells


def _mildest(record: dict[str, Any], severe: int) -> dict[str, Any]:
    """The evaluation of the mildest value (``evaluated`` ascends in value)."""
    return record["evaluated"][0 if severe > 0 else -1]


def csv_line(leg_cm: float, record: dict[str, Any], severe: int) -> str:
    """One CSV row of a map record (``severe`` as
    :attr:`reduced.experiment.robustness.Axis.severe`)."""
    mildest = _mildest(record, severe)
    cells = [
        f"{leg_cm:g}",
        repr(float(record["A_rad"])),
        repr(float(record["xi"])),
        record["axis"],
        record["unit"],
        "" if record["margin"] is None else repr(float(record["margin"])),
        str(bool(record["censored"])).lower(),
        "" if record["resolution"] is None else repr(float(record["resolution"])),
        str(len(record["evaluated"])),
        str(len(record["non_monotone"])),
        "" if mildest["p_sr"] is None else repr(float(mildest["p_sr"])),
    ]
    return ",".join(cells)


def map_csv(leg_cm: float, records: Sequence[dict[str, Any]], severe: int) -> str:
    """The map's CSV text: the header and one row per record, in the records' order."""
    lines = [",".join(CSV_COLUMNS), *(csv_line(leg_cm, r, severe) for r in records)]
    return "\n".join(lines) + "\n"


def margin_key(amplitude: float, xi: float) -> tuple[float, float]:
    """A cell's (A, ξ) as the map files match it (rounded to MATCH_DIGITS decimals)."""
    return round(float(amplitude), MATCH_DIGITS), round(float(xi), MATCH_DIGITS)


def read_margins(folder: str | Path, leg_cm: float) -> dict[str, dict[tuple, dict[str, object]]]:
    """The margins of leg ``leg_cm`` in every ``robustness_<axis>.csv`` of ``folder``, by axis
    and cell; {} when the folder holds none."""
    out: dict[str, dict[tuple, dict[str, object]]] = {}
    for path in sorted(Path(folder).glob("robustness_*.csv")):
        with path.open(newline="") as fh:
            for row in csv.DictReader(fh):
                if abs(float(row["leg_cm"]) - leg_cm) > 1e-9 or row["margin"] == "":
                    continue
                out.setdefault(row["axis"], {})[margin_key(row["A_rad"], row["xi"])] = {
                    "margin": float(row["margin"]),
                    "unit": row["unit"],
                    "censored": row["censored"] == "true",
                }
    return out


def _position(values: np.ndarray, value: float) -> int:
    return int(np.argmin(np.abs(values - value)))


def save_margin_heatmap(
    records: Sequence[dict[str, Any]],
    leg_cm: float,
    axis: Axis,
    grid: tuple[Sequence[float], Sequence[float]],
    path: str | Path,
    side: str,
) -> Path:
    """The margin of each cell of a map as a heatmap; returns the PNG path.

    The tiles are the margins [axis unit] on the axis's range (a censored one at its range
    end), brighter = more robust (the colour map reversed for the axes whose smaller values
    are more robust); a cell that was run but does not right at the mildest value is grey. The
    boundary drawn is A*(ξ) of the mildest value's P_sr.

    Args:
        records: The map's records (each with ``A_rad``, ``xi``).
        leg_cm: Leg length [cm] (the title).
        axis: The axis.
        grid: (amplitudes [rad], ξ) of the map.
        path: The PNG.
        side: "predicted (quasi-static)" or "simulated (PyBullet)", for the title.
    """
    amplitudes, xis = np.asarray(grid[0], dtype=float), np.asarray(grid[1], dtype=float)
    p = np.full((1, len(amplitudes), len(xis)), np.nan)
    margins = np.full((len(amplitudes), len(xis)), np.nan)
    for r in records:
        j, k = _position(amplitudes, r["A_rad"]), _position(xis, r["xi"])
        mildest = _mildest(r, axis.severe)["p_sr"]
        p[0, j, k] = math.nan if mildest is None else mildest
        margins[j, k] = math.nan if r["margin"] is None else r["margin"]
    order = np.argsort(amplitudes)
    diagram = Diagram(np.array([float(leg_cm)]), amplitudes[order], xis, p[:, order])
    robust = "larger" if axis.severe > 0 else "smaller"
    return save_heatmap(
        diagram,
        0,
        path,
        f"{side} {axis.name} margin, legs {leg_cm:g} cm (range end = at least)",
        margins[order],
        f"{axis.name} margin [{axis.unit}] ({robust} = more robust)",
        "plasma" if axis.severe > 0 else "plasma_r",
        (axis.lo, axis.hi),
        NO_MARGIN,
    )


def margin_lines(r: dict[str, Any], note: str = INVALID_NOTE) -> list[str]:
    """The printout of one cell's margin: ``r`` is :meth:`Margin.to_dict` with ``cell``,
    ``protocol`` and ``elapsed_s``; ``note`` says how P_sr counts the invalid trials."""
    c, unit = r["cell"], r["unit"]
    how = (
        "given values" if r["resolution"] is None else f"bisection, resolution {r['resolution']:g}"
    )
    lines = [
        f"leg {c['leg_cm']:g} cm, A = {format_angle(c['A_rad'])}, ξ = {c['xi']:g}: "
        f"{r['axis']} margin ({how}; {r['protocol']['trials']} trials per value)",
        f"{r['axis'] + ' [' + unit + ']':>24}  P_sr  valid  P_sr(valid)  class",
    ]
    for e in r["evaluated"]:
        valid = e["p_sr_valid"]
        valid = "nan" if valid is None or math.isnan(valid) else f"{valid:.2f}"
        verdict = "rights" if e["rights"] else "does not right"
        lines.append(
            f"{e['value']:24g}  {e['p_sr']:.2f}  {e['valid_trials']:>2}/{e['trials']:<2}  "
            f"{valid:>11}  {verdict}"
        )
    lines.append(note)
    if r["margin"] is None:
        lines.append(
            f"margin: none (does not right at the mildest value; threshold {SUCCESS_P_SR})"
        )
    else:
        beyond = " (rights over the whole range: at least this)" if r["censored"] else ""
        lines.append(f"margin: {r['margin']:g} {unit}{beyond} — {r['meaning']}")
    for pair in r["non_monotone"]:
        lines.append(
            f"non-monotone: P_sr rises from {pair['milder']:g} to {pair['severer']:g} {unit}"
        )
    lines.append(f"{r['elapsed_s']:.1f} s")
    return lines


def map_lines(s: dict[str, Any]) -> list[str]:
    """The printout of a margin map's summary (``validate``/``landscape robustness --map``)."""
    found = [m for m in s["margins"] if m["margin"] is not None]
    lines = [
        f"{s['axis']} margins of leg {s['leg_cm']:g} cm [{s['unit']}]: {len(s['margins'])}/"
        f"{s['cells']} cells ({s['ran']} run now, {s['resumed']} resumed, "
        f"{len(s['failed'])} failed) in {s['run_wall_s']:.1f} s; {len(found)} with a margin; "
        f"{s['csv']}, {s['png']}"
    ]
    for f in s["failed"]:
        lines.append(f"  failed: A = {format_angle(f['A_rad'])}, ξ = {f['xi']:g}: {f['error']}")
    return lines
