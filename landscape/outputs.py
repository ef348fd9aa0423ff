"""The files the ``landscape`` commands write, each folder written inside
:func:`reduced.run.folder.writing` (created, held against a second run, one-line errors).

- ``landscape compute`` (:func:`write_outputs`): ``landscape.csv``, ``rest_states.csv``,
  ``barriers.csv``, ``summary.json`` and the PNG plots of :mod:`landscape.plots`;
- ``landscape diagram`` (:func:`write_diagram`): ``diagram.csv`` (the one diagram codec), one
  ``heatmap_leg<L>cm.png`` per leg, with ``--efficiency`` the work and time maps, with
  ``--leg-sweep`` ``design_chart.csv`` and ``.png``, and ``meta.json``.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path
from typing import TYPE_CHECKING, Any

from landscape.plot_process import PlotProcess, draw
from reduced.run.files import write_atomic
from reduced.run.folder import writing

if TYPE_CHECKING:  # a diagram's files need no landscape analysis, and the reverse
    from landscape.compute import LandscapeReport
    from landscape.diagram import DesignChart
    from reduced.diagram.table import Diagram


def _write_csv(path: Path, header: list[str], rows: list[list[Any]]) -> None:
    with path.open("w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(header)
        writer.writerows(rows)


def write_outputs(
    report: LandscapeReport, out: Path, plots: PlotProcess | None = None
) -> list[Path]:
    """Write the CSV files, ``summary.json`` and the PNG plots to ``out``; return the paths.

    The plots are drawn by ``plots`` (a :class:`landscape.plot_process.PlotProcess` made
    before the computation) while the files are written, or in this process without one."""

    with writing(out, hold=False):  # written in one go, never resumed (reduced.run.folder)
        return _write_landscape(report, out, plots)


def _write_landscape(report: LandscapeReport, out: Path, plots: PlotProcess | None) -> list[Path]:
    if plots is not None:
        plots.start(report, out)
    rows = [
        ["straight", "", g, u, p]
        for g, u, p in zip(
            report.straight_profile.gamma,
            report.straight_profile.energy_J,
            report.straight_profile.pitch,
            strict=True,
        )
    ]
    for ph, prof in zip(report.phases, report.profiles, strict=True):
        rows += [
            ["gait", ph, g, u, p]
            for g, u, p in zip(prof.gamma, prof.energy_J, prof.pitch, strict=True)
        ]
    paths = [out / "landscape.csv", out / "rest_states.csv", out / "barriers.csv"]
    _write_csv(paths[0], ["shape", "phase_rad", "gamma_rad", "energy_J", "pitch_rad"], rows)
    rows = []
    for name, ph, a in [("straight", "", report.straight)] + [
        ("gait", ph, a) for ph, a in zip(report.phases, report.shapes, strict=True)
    ]:
        rows += [
            [name, ph, s.kind, s.energy_J, s.height_m, s.roll_rad, s.pitch_rad] for s in a.states
        ]
    _write_csv(
        paths[1],
        ["shape", "phase_rad", "kind", "energy_J", "height_m", "roll_rad", "pitch_rad"],
        rows,
    )
    rows = []
    for name, ph, a in [("straight", "", report.straight)] + [
        ("gait", ph, a) for ph, a in zip(report.phases, report.shapes, strict=True)
    ]:
        b = a.barrier
        rows.append(
            [
                name,
                ph,
                b.barrier_J,
                b.lift_m,
                b.start.roll_rad if b.start else "",
                b.target.roll_rad if b.target else "",
            ]
        )
    _write_csv(
        paths[2],
        ["shape", "phase_rad", "barrier_J", "lift_m", "start_roll_rad", "target_roll_rad"],
        rows,
    )
    paths.append(out / "summary.json")
    paths[-1].write_text(json.dumps(report.summary(), indent=2) + "\n")
    return paths + (draw("landscape.plots", report, out) if plots is None else plots.wait())


def write_diagram(
    out: Path,
    diagram: Diagram,
    summary: dict[str, Any],
    *,
    chart: DesignChart | None = None,
    efficiency: bool = False,
    plots: PlotProcess | None = None,
) -> list[str]:
    """Write a predicted diagram's files into ``out`` (module docstring); ``summary`` (the
    run's settings and A*, JSON data) goes into ``meta.json`` with the list of files. The
    pictures are drawn by ``plots`` (a :class:`landscape.plot_process.PlotProcess` of
    :mod:`landscape.diagram_plots` made before the computation) while the tables are written,
    or in this process without one. The paths written, ``meta.json`` last."""
    with writing(out):
        if plots is not None:
            plots.start(diagram, out, chart, efficiency)
        files = [out / "diagram.csv"]
        diagram.write_csv(files[0])
        if chart is not None:
            chart.write_csv(out / "design_chart.csv")
        if plots is None:
            pictures = draw("landscape.diagram_plots", diagram, out, chart, efficiency)
        else:
            pictures = plots.wait()
        legs = len(diagram.legs_cm)
        files += pictures[:legs]
        if chart is not None:
            files += [out / "design_chart.csv", pictures[legs]]
        files += pictures[legs + (chart is not None) :]
        names = [str(f) for f in [*files, out / "meta.json"]]
        write_atomic(out / "meta.json", json.dumps({**summary, "files": names}, indent=2) + "\n")
    return names
