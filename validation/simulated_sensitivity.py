"""The dynamic sensitivity study: the simulated diagram of each (parameter, value), resumably.

Each value of each parameter is one :func:`validation.sweep.sweep` into its own subfolder of
the study folder (``DIR/<param>=<value>/``; the baseline in ``DIR/baseline/``), with that
parameter changed on every baseline robot; a rerun resumes every subfolder from its journal,
and the study folder is locked for the whole run (reduced.run.lock). A value equal to the
baseline (same robot description and protocol) reuses the baseline's folder.

The cells run are the grid's, or (``boundary``) only those within one grid step of A of the
*predicted* boundary of each value, per ξ: the A*(ξ) that ``landscape sensitivity`` wrote for
that (parameter, value, leg) in its ``sensitivity.json`` (for a parameter the rollout does
not depend on, the baseline's). A ξ where nothing is predicted to right has no such cells.
With a subset, a simulated A* can sit at most one step below the predicted one (lower cells
were not run) and the summaries read the cells that were run.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np

from reduced.diagram.table import Diagram
from reduced.errors import InvalidValue
from reduced.experiment.boundary import on_grid
from reduced.experiment.params import Param, format_value
from reduced.experiment.sensitivity import (
    Entry,
    Sensitivity,
    Variant,
    json_value,
    references,
    variants,
)
from reduced.experiment.sensitivity_report import SENSITIVITY_JSON, read_study
from reduced.model.robot import RobotModel
from reduced.protocol import FULL_GRID, STANDARD, Cell, Grid, Protocol
from reduced.run.folder import writes
from reduced.run.job import RunContext
from validation.sim import SimConfig
from validation.store import DIAGRAM
from validation.sweep import check_sweep, sweep

BASELINE = "baseline"

Cells = dict[float, list[Cell]]


def plan(
    params: list[Param],
    robots: list[tuple[float, RobotModel]],
    grid: Grid = FULL_GRID,
    protocol: Protocol = STANDARD,
    config: SimConfig | None = None,
    allow_overspeed: bool = False,
) -> tuple[list[Variant], list[Variant], list[dict]]:
    """Baselines, variants and skipped pairs, every value checked (robot, protocol, settings,
    joint limits and servo speed) before anything runs."""
    sim = asdict(config or SimConfig())
    bases, todo, skipped = variants(params, robots, protocol, sim)
    for v in [*bases, *todo]:
        SimConfig(**v.sim)
        check_sweep({v.label_cm: v.model}, grid, v.protocol, allow_overspeed, "--amplitudes")
    return bases, todo, skipped


def folder_name(param: str, value: object) -> str:
    """The subfolder of one value: ``<param>=<value>`` (``+`` joins link sets)."""
    return f"{param}={format_value(value)}".replace("/", "_")


def boundary_cells(
    predicted: dict[str, Any], variant: Variant, grid: Grid, param: Param | None
) -> Cells:
    """The cells within one grid step of A of the predicted A*(ξ) of ``variant``.

    Args:
        predicted: The ``sensitivity.json`` of ``landscape sensitivity``.
        variant: The variant (or a baseline).
        grid: The study's grid.
        param: The variant's parameter (None for a baseline).

    Raises:
        InvalidValue: The prediction lacks this variant.
    """
    record = None
    if param is None or param.quasi_static() is not None:
        record = next((b for b in predicted.get("baseline", []) if _same_leg(b, variant)), None)
    else:
        value = json_value(variant.value)
        record = next(
            (
                r
                for r in predicted.get("results", [])
                if r["param"] == variant.param and r["value"] == value and _same_leg(r, variant)
            ),
            None,
        )
    if record is None:
        what = "the baseline" if param is None else f"{variant.param}={format_value(variant.value)}"
        raise InvalidValue(
            "--boundary", what, f"has no prediction for leg {variant.leg_cm:g} cm in that folder"
        )
    amps = list(grid.amplitudes)
    cells = []
    for x in grid.xis:
        a = record["A_star"].get(f"{x:g}")
        if a is None:
            continue
        j = min(range(len(amps)), key=lambda n: abs(amps[n] - a))
        for n in range(max(j - 1, 0), min(j + 2, len(amps))):
            cells.append(Cell.two_wave(variant.label_cm, amps[n], x))
    return {variant.label_cm: cells}


def _same_leg(record: dict[str, Any], variant: Variant) -> bool:
    return abs(float(record["leg_cm"]) - variant.leg_cm) < 1e-9


def read_predicted(folder: Path) -> dict[str, Any]:
    """The ``sensitivity.json`` of a ``landscape sensitivity`` folder (``--boundary``)."""
    if not (Path(folder) / SENSITIVITY_JSON).is_file():
        raise InvalidValue("--boundary", str(folder), f"has no {SENSITIVITY_JSON}")
    return read_study(folder)


@writes("out")
def simulate_sensitivity(
    params: list[Param],
    robots: list[tuple[float, RobotModel]],
    out: Path,
    grid: Grid = FULL_GRID,
    protocol: Protocol = STANDARD,
    config: SimConfig | None = None,
    *,
    run: RunContext | None = None,
    predicted: dict[str, Any] | None = None,
    on_value: Callable[[str, int, int], None] | None = None,
) -> Sensitivity:
    """Run (or resume) the simulated diagram of the baseline and of every variant.

    Args:
        params: The parameters and their values.
        robots: Baseline robots as (leg label [cm], model) pairs.
        out: The study folder (one sweep subfolder per value).
        grid: Amplitudes [rad] and ξ.
        protocol: The baseline protocol.
        config: The baseline simulation settings.
        run: The engine of the trials (default: every CPU), the progress bars, and whether
            gaits faster than the servos run (see :func:`validation.sweep.sweep`).
        predicted: A ``landscape sensitivity`` result: run only the cells near its boundaries.
        on_value: Called as ``on_value(folder name, done, total)`` after each sweep.

    Raises:
        FolderLocked: Another run holds ``out``.
    """
    out, run = Path(out), run or RunContext()
    bases, todo, skipped = plan(params, robots, grid, protocol, config, run.allow_overspeed)
    by_name = {p.name: p for p in params}
    groups: dict[str, list[Variant]] = {BASELINE: bases}
    for v in todo:
        same = all(v.key() == b.key() for b in bases if b.leg_cm == v.leg_cm)
        name = BASELINE if same else folder_name(v.param, v.value)
        if name != BASELINE:
            groups.setdefault(name, []).append(v)
    diagrams: dict[tuple[str, float], Diagram] = {}
    for n, (name, members) in enumerate(groups.items()):
        cells: Cells | None = None
        if predicted is not None:
            cells = {}
            for v in members:
                cells.update(boundary_cells(predicted, v, grid, by_name.get(v.param)))
        first = members[0]
        sweep(
            {v.label_cm: v.model for v in members},
            out / name,
            grid,
            first.protocol,
            SimConfig(**first.sim),
            run=run,
            cells=cells,
        )
        d = Diagram.read_csv(Path(out) / name / DIAGRAM) if _has_rows(out, name) else None
        for v in members:
            diagrams[(name, v.leg_cm)] = _leg_of(d, v.label_cm, grid)
        if on_value is not None:
            on_value(name, n + 1, len(groups))
    entries = []
    for v in todo:
        same = all(v.key() == b.key() for b in bases if b.leg_cm == v.leg_cm)
        name = BASELINE if same else folder_name(v.param, v.value)
        entries.append(Entry(v.param, v.value, v.leg_cm, diagrams[(name, v.leg_cm)]))
    baseline = {b.leg_cm: diagrams[(BASELINE, b.leg_cm)] for b in bases}
    return Sensitivity(params, references(params, bases), baseline, entries, skipped, grid)


def _has_rows(out: Path, name: str) -> bool:
    path = Path(out) / name / DIAGRAM
    return path.exists() and len(path.read_text().splitlines()) > 1


def _leg_of(d: Diagram | None, label_cm: float, grid: Grid) -> Diagram:
    """The simulated diagram of one robot on the whole grid (NaN where not run)."""
    if d is None or not np.isclose(d.legs_cm, label_cm, rtol=0.0, atol=1e-9).any():
        nan = np.full((1, 1, 1), np.nan)
        return on_grid(Diagram(np.array([label_cm]), np.zeros(1), np.zeros(1), nan), grid)
    return on_grid(d, grid, d.index(label_cm))
