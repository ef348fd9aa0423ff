"""What both sides write of a margin search: its printout, the map's CSV and its heatmap.

A **margin map** is one record per cell, :meth:`reduced.experiment.robustness.Margin.to_dict` with
the cell's ``A_rad`` and ``xi``. Its CSV (:data:`COLUMNS`, one row per cell, floats by
``repr``; :func:`read_margins` reads it back through :func:`reduced.schema.read_csv`) and its
heatmap (:func:`save_margin_heatmap`, the behaviour-diagram orientation of
:mod:`reduced.diagram.heatmap`) are the same for ``validate robustness --map`` and ``landscape
robustness --map``; so is the printout of one cell's margin (:func:`margin_lines`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from reduced.diagram.heatmap import save_heatmap
from reduced.diagram.table import MATCH_DIGITS, Diagram
from reduced.experiment.robustness import AXES, Axis
from reduced.model.units import format_angle
from reduced.protocol import SUCCESS_P_SR
from reduced.schema import Choice, Integer, Number, Spec, Text, csv_number, read_csv

COLUMNS: dict[str, tuple[Callable[[str], Any], Spec]] = {
    "leg_cm": (csv_number, Number(ge=0, unit="cm")),
    "A_rad": (csv_number, Number(ge=0, unit="rad")),
    "xi": (csv_number, Number()),
    "axis": (str, Choice(tuple(AXES))),
    "unit": (str, Text(nonempty=True)),
    "margin": (csv_number, Number(nan=True)),  # empty: no margin
    "censored": (str, Choice(("true", "false"))),
    "resolution": (csv_number, Number(gt=0, nan=True)),  # empty: given values, no bisection
    "evaluations": (csv_number, Integer(ge=0)),
    "non_monotone": (csv_number, Integer(ge=0)),
    "P_sr_mildest": (csv_number, Number(ge=0, le=1, nan=True)),  # empty: not defined
}  # the map's CSV, column by column (text parser, what it may hold), in the file's order
CSV_COLUMNS = tuple(COLUMNS)
READ_COLUMNS = ("leg_cm", "A_rad", "xi", "axis", "unit", "margin", "censored")  # read_margins'
INVALID_NOTE = "(P_sr counts an invalid trial as not righting; P_sr(valid) is the diagram's)"
NO_MARGIN = "no margin (does not right at the mildest value)"  # the heatmap's grey cells


def _mildest(record: dict[str, Any], severe: int) -> dict[str, Any]:
    """The evaluation of the mildest value (``evaluated`` ascends in value)."""
    return record["evaluated"][0 if severe > 0 else -1]


def csv_line(leg_cm: float, record: dict[str, Any], severe: int) -> str:
    """One CSV row of a map record (``severe`` as
    :attr:`reduced.experiment.robustness.Axis.severe`)."""
    mildest = _mildest(record, severe)
    cells = {
        "leg_cm": f"{leg_cm:g}",
        "A_rad": repr(float(record["A_rad"])),
        "xi": repr(float(record["xi"])),
        "axis": record["axis"],
        "unit": record["unit"],
        "margin": "" if record["margin"] is None else repr(float(record["margin"])),
        "censored": str(bool(record["censored"])).lower(),
        "resolution": "" if record["resolution"] is None else repr(float(record["resolution"])),
        "evaluations": str(len(record["evaluated"])),
        "non_monotone": str(len(record["non_monotone"])),
        "P_sr_mildest": "" if mildest["p_sr"] is None else repr(float(mildest["p_sr"])),
    }
    return ",".join(cells[name] for name in CSV_COLUMNS)


def map_csv(leg_cm: float, records: Sequence[dict[str, Any]], severe: int) -> str:
    """The map's CSV text: the header and one row per record, in the records' order."""
    lines = [",".join(CSV_COLUMNS), *(csv_line(leg_cm, r, severe) for r in records)]
    return "\n".join(lines) + "\n"


def margin_key(amplitude: float, xi: float) -> tuple[float, float]:
    """A cell's (A, ξ) as the map files match it (rounded to MATCH_DIGITS decimals)."""
    return round(float(amplitude), MATCH_DIGITS), round(float(xi), MATCH_DIGITS)


def read_margins(folder: str | Path, leg_cm: float) -> dict[str, dict[tuple, dict[str, object]]]:
    """The margins of leg ``leg_cm`` in every ``robustness_<axis>.csv`` of ``folder``, by axis
    and cell; {} when the folder holds none.

    Raises:
        InvalidField: A file cannot be read, lacks one of :data:`READ_COLUMNS`, or a field
            does not hold what :data:`COLUMNS` declares (naming the file, line and column).
    """
    out: dict[str, dict[tuple, dict[str, object]]] = {}
    for path in sorted(Path(folder).glob("robustness_*.csv")):
        for _, row in read_csv(path, COLUMNS, required=READ_COLUMNS):
            if abs(row["leg_cm"] - leg_cm) > 1e-9 or math.isnan(row["margin"]):
                continue
            out.setdefault(row["axis"], {})[margin_key(row["A_rad"], row["xi"])] = {
                "margin": row["margin"],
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
        values=margins[order],
        label=f"{axis.name} margin [{axis.unit}] ({robust} = more robust)",
        cmap="plasma" if axis.severe > 0 else "plasma_r",
        clim=(axis.lo, axis.hi),
        blank=NO_MARGIN,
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
