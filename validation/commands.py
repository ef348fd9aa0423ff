"""What each ``validate`` subcommand does once its arguments are parsed: call, print, save."""

from __future__ import annotations

import json
import math
from dataclasses import asdict, replace
from pathlib import Path
from typing import Any, TextIO

import numpy as np

from reduced.cli import UsageError
from reduced.engine import Engine
from reduced.errors import InvalidValue
from reduced.joint_waves import JointWaves
from reduced.model import RobotModel
from reduced.protocol import SUCCESS_P_SR
from validation import cell as cells
from validation.cell import run_cells
from validation.compare import compare, read_diagrams
from validation.plots import plot_comparison, plot_diagram, plot_sidewind
from validation.sim import SimConfig
from validation.store import DIAGRAM, json_safe, write_atomic
from validation.sweep import sweep


def _angle(x: float) -> str:
    k = x / (math.pi / 24)
    return f"{x:.6f} rad ({round(k)}π/24)" if abs(k - round(k)) < 1e-9 else f"{x:.6f} rad"


# ---- run ------------------------------------------------------------------------------------
def run_cell(
    model: RobotModel,
    leg_cm: float,
    amplitude: float,
    xi: float,
    trials: int,
    cycles: float,
    period: float,
    seed: int,
    config: SimConfig,
    engine: Engine,
    gif: Path | None,
) -> dict[str, Any]:
    """Trials of one cell; the result as plain data."""
    cell = cells.run_cell(
        model,
        leg_cm,
        amplitude,
        xi,
        trials=trials,
        cycles=cycles,
        period=period,
        seed=seed,
        config=config,
        engine=engine,
        gif=gif,
    )
    out = cell.to_dict()
    out.update(A_rad=amplitude, cycles=cycles, period_s=period, seed=seed, config=asdict(config))
    out["valid_trials"] = sum(r["valid"] for r in out["trials"])
    if gif is not None:
        out["gif"] = str(gif)
    return out


GAIT_FIELDS = ("family", "A_star_rad", "xi", "joint_waves", "leg_cm", "robot_sha256")


def read_gait(path: Path) -> dict[str, Any]:
    """The ``gait.json`` that ``optimal-gait`` wrote (``path`` or ``path/gait.json``), checked
    for the fields a trial needs (:data:`GAIT_FIELDS`); ``UsageError`` otherwise."""
    file = path / "gait.json" if path.is_dir() else path
    try:
        record = json.loads(file.read_text())
    except OSError as err:
        raise UsageError(f"--gait {path}: cannot read {file} ({err.strerror})") from err
    except (json.JSONDecodeError, UnicodeDecodeError) as err:
        raise UsageError(f"--gait {file}: not JSON ({err})") from err
    missing = [f for f in GAIT_FIELDS if not isinstance(record, dict) or f not in record]
    if missing:
        raise UsageError(
            f"--gait {file} lacks {', '.join(missing)} (not written by this optimal-gait: rerun it)"
        )
    if not isinstance(record["leg_cm"], int | float) or not isinstance(record["robot_sha256"], str):
        raise UsageError(f"--gait {file}: leg_cm must be a number, robot_sha256 a string")
    record["file"] = str(file)
    return record


def run_gait(
    model: RobotModel,
    record: dict[str, Any],
    trials: int,
    cycles: float,
    period: float | None,
    seed: int,
    config: SimConfig,
    engine: Engine,
    gif: Path | None,
) -> dict[str, Any]:
    """Trials of a saved gait (:func:`read_gait`) on ``model``, which must be the robot it was
    made for; at its own period unless ``period`` [s] is given. The result as plain data, as
    :func:`run_cell`'s plus ``gait`` (the file) and ``family``."""
    if model.urdf_sha256 != record["robot_sha256"] or model.leg_cm != record["leg_cm"]:
        raise UsageError(
            f"--gait {record['file']} was made for another robot (leg {record['leg_cm']:g} cm, "
            f"URDF sha256 {str(record['robot_sha256'])[:12]}…), not this one (leg "
            f"{model.leg_cm:g} cm, {model.urdf_sha256[:12]}…): pass its --leg or --robot"
        )
    try:
        waves = JointWaves.from_dict(record["joint_waves"])
        amplitude, xi = float(record["A_star_rad"]), float(record["xi"])
    except (InvalidValue, TypeError, ValueError) as err:
        raise UsageError(f"--gait {record['file']}: bad gait ({err})") from err
    if waves.n_joints != model.n_joints:
        raise UsageError(
            f"--gait {record['file']}: {waves.n_joints} joints, the robot has {model.n_joints}"
        )
    if period is not None:
        waves = replace(waves, period=period)
    cell = cells.run_gait(model, waves, amplitude, xi, trials, cycles, seed, config, engine, gif)
    out = cell.to_dict()
    out.update(
        A_rad=amplitude,
        cycles=cycles,
        period_s=waves.period,
        seed=seed,
        config=asdict(config),
        gait=record["file"],
        family=record["family"],
    )
    out["valid_trials"] = sum(r["valid"] for r in out["trials"])
    if gif is not None:
        out["gif"] = str(gif)
    return out


def print_run(r: dict[str, Any]) -> None:
    """Readable summary of :func:`run_cell` or :func:`run_gait`."""
    what = f"A = {_angle(r['A_rad'])}, ξ = {r['xi']:g}"
    if "gait" in r:
        what = f"{r['family']} gait {r['gait']} (peak A* = {_angle(r['A_rad'])}, ξ = {r['xi']:g})"
    print(
        f"leg {r['leg_cm']:g} cm, {what}: "
        f"{len(r['trials'])} trials × {r['cycles']:g} cycles, period {r['period_s']:g} s, "
        f"inverted start"
    )
    print(
        "trial  seed                  rolls/cycle  lateral [BL/cycle]  tracking [rad]  "
        "settle [s]  wall [s]  health"
    )
    for t in r["trials"]:
        print(
            f"{t['trial']:5d}  {t['seed']:<20d}  {t['rolls_per_cycle']:+11.2f}  "
            f"{t['lateral_bl_per_cycle']:+18.3f}  {t['tracking_error_rad']:14.4f}  "
            f"{t['settle_s']:10.2f}  {t['wall_s']:8.2f}  {t['health']}"
        )
    verdict = "rights" if r["succeeded"] else "does not right"
    print(
        f"P_sr = {r['P_sr']:.2f} over {r['valid_trials']} valid trials "
        f"(class: {verdict}, threshold {SUCCESS_P_SR})"
    )
    if "gif" in r:
        print(f"GIF of trial 0 written to {r['gif']}")


# ---- sweep ----------------------------------------------------------------------------------
def run_sweep(
    models: dict[float, RobotModel],
    out: Path,
    amplitudes: Any,
    xis: Any,
    trials: int,
    cycles: float,
    period: float,
    seed: int,
    config: SimConfig,
    engine: Engine,
    progress: TextIO | None,
) -> dict[str, Any]:
    """Run or resume a sweep, plot one heatmap per leg; the summary as plain data."""
    total = len(models) * len(amplitudes) * len(xis) * trials
    rows = sweep(
        models,
        out,
        amplitudes,
        xis,
        trials=trials,
        cycles=cycles,
        seed=seed,
        period=period,
        config=config,
        engine=engine,
        progress=progress,
    )
    legs = []
    for leg, d in read_diagrams(out / DIAGRAM).items():
        png = plot_diagram(
            d, out / f"diagram_leg{leg:g}cm.png", f"simulated P_sr (PyBullet), leg {leg:g} cm"
        )
        mine = [r for r in rows if r.leg_cm == leg]
        legs.append(
            {
                "leg_cm": leg,
                "cells": int(d.p_sr.size),
                "righting_cells": int((d.p_sr >= SUCCESS_P_SR).sum()),
                "invalid_trials": sum(not r.valid for r in mine),
                "failed_trials": sum(r.failed for r in mine),
                "max_tracking_error_rad": max(
                    (r.tracking_error_rad for r in mine if not r.failed), default=math.nan
                ),
                "boundary_A_rad": [
                    None if i is None else float(d.amplitudes[i]) for i in d.boundary()
                ],
                "xi": [float(x) for x in d.xis],
                "plot": str(png),
            }
        )
    meta = json.loads((out / "meta.json").read_text())
    return {
        "out": str(out),
        "trials": len(rows),
        "expected": total,
        "legs": legs,
        "summary": meta.get("summary", {}),
    }


def print_sweep(s: dict[str, Any]) -> None:
    """Readable summary of :func:`run_sweep`."""
    summ = s["summary"]
    print(
        f"{s['trials']} trials in {s['out']} ({summ.get('ran', 0)} run now in "
        f"{summ.get('run_wall_s', 0):.1f} s, {summ.get('invalid', 0)} invalid, "
        f"{summ.get('failed', 0)} failed to run)"
    )
    for leg in s["legs"]:
        print(
            f"leg {leg['leg_cm']:g} cm: {leg['righting_cells']}/{leg['cells']} cells right "
            f"(P_sr ≥ {SUCCESS_P_SR}), {leg['invalid_trials']} invalid trials, max tracking "
            f"error {leg['max_tracking_error_rad']:.3f} rad; heatmap {leg['plot']}"
        )
        bounds = ", ".join(
            f"ξ={x:g}: " + ("none" if a is None else f"{a / (math.pi / 24):.0f}π/24")
            for x, a in zip(leg["xi"], leg["boundary_A_rad"], strict=True)
        )
        print(f"  minimal righting A per ξ: {bounds}")


# ---- compare --------------------------------------------------------------------------------
def run_compare(predicted: str, simulated: str, out: Path) -> dict[str, Any]:
    """Agreement per leg, the side-by-side plots and agreement.json in ``out``."""
    agreements = compare(predicted, simulated)
    out.mkdir(parents=True, exist_ok=True)
    legs = []
    for agr in agreements:
        png = plot_comparison(agr, out / f"compare_leg{agr.leg_cm:g}cm.png")
        legs.append(
            {
                "leg_cm": agr.leg_cm,
                "cells": agr.cells,
                "same_class": agr.same_class,
                "boundary_offset_steps": agr.boundary_offset,
                "xi": agr.xis,
                "mean_abs_offset_steps": agr.mean_abs_offset(),
                "plot": str(png),
            }
        )
    result = {"predicted": str(predicted), "simulated": str(simulated), "legs": legs}
    write_atomic(out / "agreement.json", json.dumps(json_safe(result), indent=2) + "\n")
    return result


def print_compare(r: dict[str, Any]) -> None:
    """Readable summary of :func:`run_compare`."""
    for leg in r["legs"]:
        print(
            f"leg {leg['leg_cm']:g} cm: {leg['cells']} cells, same class in "
            f"{100 * leg['same_class']:.1f}%, mean |boundary offset| "
            f"{leg['mean_abs_offset_steps']:.2f} grid steps; plot {leg['plot']}"
        )
        offsets = ", ".join(
            f"ξ={x:g}: " + ("n/a" if o is None else f"{o:+d}")
            for x, o in zip(leg["xi"], leg["boundary_offset_steps"], strict=True)
        )
        print(f"  boundary offset (simulated − predicted) per ξ: {offsets}")


# ---- sidewind -------------------------------------------------------------------------------
def run_sidewind(
    models: dict[float, RobotModel],
    a_lat: float,
    a_vert: float,
    xis: list[float],
    trials: int,
    cycles: float,
    period: float,
    seed: int,
    config: SimConfig,
    engine: Engine,
    plot: Path | None,
) -> dict[str, Any]:
    """Lateral displacement per cycle from an upright start, per robot and ξ."""
    cells = run_cells(
        models,
        [(a_lat, a_vert, float(x)) for x in xis],
        trials,
        cycles,
        period,
        seed,
        config,
        engine,
        inverted=False,
    )
    curves = [
        {
            "leg_cm": c.leg_cm,
            "xi": c.xi,
            "lateral_bl_per_cycle": c.mean_lateral(),
            "valid_trials": sum(r.valid for r in c.rows),
            "rolls_per_cycle": float(
                np.mean([r.rolls_per_cycle for r in c.rows if r.valid] or [math.nan])
            ),
            "trials": [asdict(r) for r in c.rows],
        }
        for c in cells
    ]
    result: dict[str, Any] = {
        "A_lat_rad": a_lat,
        "A_vert_rad": a_vert,
        "cycles": cycles,
        "period_s": period,
        "seed": seed,
        "curves": curves,
    }
    if len(xis) == 1 and len(models) == 1:
        result["lateral_bl_per_cycle"] = curves[0]["lateral_bl_per_cycle"]
        result["xi"] = curves[0]["xi"]
        result["leg_cm"] = curves[0]["leg_cm"]
    if plot is not None:
        result["plot"] = str(plot_sidewind(curves, a_lat, a_vert, plot))
    return result


def print_sidewind(r: dict[str, Any]) -> None:
    """Readable summary of :func:`run_sidewind`."""
    print(
        f"sidewinding from upright: A_lat = {_angle(r['A_lat_rad'])}, "
        f"A_vert = {_angle(r['A_vert_rad'])}, {r['cycles']:g} cycles of {r['period_s']:g} s"
    )
    for c in r["curves"]:
        print(
            f"  leg {c['leg_cm']:g} cm, ξ = {c['xi']:.1f}: lateral "
            f"{c['lateral_bl_per_cycle']:+.3f} body lengths per cycle, "
            f"{c['rolls_per_cycle']:+.2f} rolls per cycle ({c['valid_trials']} valid trials)"
        )
    if "plot" in r:
        print(f"plot written to {r['plot']}")
