"""What each ``validate`` subcommand does once its arguments are parsed: call, print, save."""

from __future__ import annotations

import json
import math
import sys
import time
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np

from reduced.cli.progress import progress_bar
from reduced.cli.runner import UsageError
from reduced.diagram.table import Diagram
from reduced.experiment.robustness import Axis
from reduced.experiment.robustness_report import map_lines, margin_lines
from reduced.model.limits import no_load_speed, overspeed
from reduced.model.robot import RobotModel
from reduced.model.units import format_angle
from reduced.protocol import SUCCESS_P_SR, Cell, Grid, Protocol
from reduced.run.engine import Engine
from reduced.run.files import write_atomic
from reduced.run.lock import locks_folder
from validation import cell as cells
from validation.cell import run_cells
from validation.compare import compare, invalid_cells
from validation.health import invalid_by_state
from validation.plots import (
    plot_comparison,
    plot_diagram,
    plot_efficiency,
    plot_efficiency_comparison,
    plot_sidewind,
)
from validation.render import HEIGHT, WIDTH
from validation.sim import SimConfig
from validation.simulated_margins import cell_margin
from validation.store import DIAGRAM, json_safe
from validation.sweep import sweep


def _speed_note(models: list[RobotModel], peak: float, allowed: bool) -> dict[str, Any]:
    """The run's peak commanded speed [rad/s], whether it exceeds a robot's servos
    (reduced.model.limits.overspeed), and the warning."""
    limit = min(no_load_speed(m) for m in models)
    over = any(overspeed(m, peak) for m in models)
    if over and allowed:
        print(
            f"warning: peak commanded joint speed {peak:.3f} rad/s exceeds the servos' no-load "
            f"speed {limit:.3f} rad/s (--allow-overspeed): the joints will lag the gait",
            file=sys.stderr,
        )
    return {
        "peak_speed_rad_s": float(peak),
        "no_load_speed_rad_s": float(limit),
        "overspeed": bool(over),
    }


def _states(counts: dict[str, int], template: str) -> str:
    """``template`` with ``{}`` replaced by e.g. ``2 tracking, 1 runaway``; empty if no count."""
    return template.format(", ".join(f"{n} {s}" for s, n in counts.items())) if counts else ""


# ---- run ------------------------------------------------------------------------------------
def run_cell(
    model: RobotModel,
    cell: Cell,
    proto: Protocol,
    config: SimConfig,
    engine: Engine,
    gif: Path | None,
    allow_overspeed: bool = False,
    gif_size: tuple[int, int] = (WIDTH, HEIGHT),
    quiet: bool = True,
) -> dict[str, Any]:
    """Trials of one cell; the result as plain data (``gif_size``: width, height [px])."""
    result = cells.run_cell(
        model,
        cell,
        proto=proto,
        engine=engine,
        config=config,
        gif=gif,
        allow_overspeed=allow_overspeed,
        gif_size=gif_size,
        quiet=quiet,
    )
    out = result.to_dict()
    out.update(
        A_rad=cell.A_lat,
        cycles=proto.cycles,
        period_s=proto.period,
        seed=proto.seed,
        protocol=proto.constants(),
        config=asdict(config),
    )
    out.update(_speed_note([model], proto.gait(cell).peak_speed(), allow_overspeed))
    out["valid_trials"] = sum(r["valid"] for r in out["trials"])
    out["invalid_by_state"] = invalid_by_state(r["health"] for r in out["trials"])
    if gif is not None:
        out["gif"] = str(gif)
    return out


def run_gait(
    model: RobotModel,
    record: dict[str, Any],
    proto: Protocol,
    config: SimConfig,
    engine: Engine,
    gif: Path | None,
    gif_size: tuple[int, int] = (WIDTH, HEIGHT),
    allow_overspeed: bool = False,
    quiet: bool = True,
) -> dict[str, Any]:
    """Trials of a saved gait (``record``: :func:`reduced.joint_waves.read_gait_file`) on
    ``model``, which must be the robot it was made for, at ``proto.period`` [s]. The result as
    plain data, as :func:`run_cell`'s plus ``gait`` (the file) and ``family``."""
    if model.urdf_sha256 != record["urdf_sha256"] or model.leg_cm != record["leg_cm"]:
        raise UsageError(
            f"--gait {record['file']} was made for another robot (leg {record['leg_cm']:g} cm, "
            f"URDF sha256 {record['urdf_sha256'][:12]}…), not this one (leg "
            f"{model.leg_cm:g} cm, {model.urdf_sha256[:12]}…): pass its --leg or --robot"
        )
    waves, amplitude, xi = record["joint_waves"], record["A_star_rad"], record["xi"]
    if waves.n_joints != model.n_joints:
        raise UsageError(
            f"--gait {record['file']}: {waves.n_joints} joints, the robot has {model.n_joints}"
        )
    cell = Cell.two_wave(model.leg_cm, amplitude, xi)
    result = cells.run_gait(
        model, waves, cell, proto, engine, config, gif, gif_size, allow_overspeed, quiet
    )
    out = result.to_dict()
    out.update(
        A_rad=amplitude,
        cycles=proto.cycles,
        period_s=proto.period,
        seed=proto.seed,
        protocol=proto.constants(),
        config=asdict(config),
        gait=record["file"],
        family=record["family"],
    )
    out["invalid_by_state"] = invalid_by_state(t["health"] for t in out["trials"])
    out["valid_trials"] = sum(r["valid"] for r in out["trials"])
    if gif is not None:
        out["gif"] = str(gif)
    return out


def print_run(r: dict[str, Any]) -> None:
    """Readable summary of :func:`run_cell` or :func:`run_gait`."""
    what = f"A = {format_angle(r['A_rad'])}, ξ = {r['xi']:g}"
    if "gait" in r:
        peak = format_angle(r["A_rad"])
        what = f"{r['family']} gait {r['gait']} (peak A* = {peak}, ξ = {r['xi']:g})"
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
    print(
        f"medians: work per righting {r['median_work_per_righting_J']:.3f} J, time to right "
        f"{r['median_time_to_right_s']:.2f} s (over the trials that righted), work "
        f"{r['median_work_J']:.3f} J, peak torque {r['median_peak_torque_Nm']:.3f} N·m"
    )
    verdict = "rights" if r["succeeded"] else "does not right"
    invalid = _states(r["invalid_by_state"], "; invalid: {}")
    print(
        f"P_sr = {r['P_sr']:.2f} over {r['valid_trials']} valid trials "
        f"(class: {verdict}, threshold {SUCCESS_P_SR}){invalid}"
    )
    if "gif" in r:
        print(f"GIF of trial 0 written to {r['gif']}")


# ---- sweep ----------------------------------------------------------------------------------
@locks_folder("out")  # the heatmaps too, not only the trials
def run_sweep(
    models: dict[float, RobotModel],
    out: Path,
    grid: Grid,
    proto: Protocol,
    config: SimConfig,
    engine: Engine,
    quiet: bool,
    allow_overspeed: bool = False,
) -> dict[str, Any]:
    """Run or resume a sweep, plot per leg the P_sr heatmap and the efficiency maps; the
    summary as plain data."""
    total = len(models) * len(grid.amplitudes) * len(grid.xis) * proto.trials
    rows = sweep(models, out, grid, proto, config, engine, None, quiet, allow_overspeed)
    legs = []
    diagram = Diagram.read_csv(out / DIAGRAM)
    for i, leg in enumerate(diagram.legs_cm.tolist()):
        png = plot_diagram(diagram, leg, out / f"diagram_leg{leg:g}cm.png")
        work_png, time_png = plot_efficiency(diagram, leg, out)
        mine = [r for r in rows if r.leg_cm == leg]
        p = diagram.p_sr[i]
        legs.append(
            {
                "leg_cm": leg,
                "cells": int(np.isfinite(p).sum()),
                "righting_cells": int((p >= SUCCESS_P_SR).sum()),
                "invalid_trials": sum(not r.valid for r in mine),
                "failed_trials": sum(r.failed for r in mine),
                "invalid_by_state": invalid_by_state(r.health for r in mine),
                "max_tracking_error_rad": max(
                    (r.tracking_error_rad for r in mine if not r.failed), default=math.nan
                ),
                "boundary_A_rad": [
                    None if j is None else float(diagram.amplitudes[j]) for j in diagram.boundary(i)
                ],
                "xi": [float(x) for x in diagram.xis],
                "plot": str(png),
                "work_plot": str(work_png),
                "time_plot": str(time_png),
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
        f"{summ.get('run_wall_s', 0):.1f} s, {summ.get('invalid', 0)} invalid"
        f"{_states(summ.get('invalid_by_state', {}), ' ({})')}, "
        f"{summ.get('failed', 0)} failed to run)"
    )
    for leg in s["legs"]:
        print(
            f"leg {leg['leg_cm']:g} cm: {leg['righting_cells']}/{leg['cells']} cells right "
            f"(P_sr ≥ {SUCCESS_P_SR}), {leg['invalid_trials']} invalid trials"
            f"{_states(leg['invalid_by_state'], ' ({})')}, max tracking error "
            f"{leg['max_tracking_error_rad']:.3f} rad; heatmap {leg['plot']}"
        )
        bounds = ", ".join(
            f"ξ={x:g}: {format_angle(a)}"
            for x, a in zip(leg["xi"], leg["boundary_A_rad"], strict=True)
        )
        print(f"  minimal righting A per ξ: {bounds}")
        print(f"  maps of work per righting {leg['work_plot']}, time to right {leg['time_plot']}")


# ---- compare --------------------------------------------------------------------------------
def run_compare(predicted: str, simulated: str, out: Path) -> dict[str, Any]:
    """Agreement per leg, the side-by-side plots and agreement.json in ``out``."""
    agreements = compare(predicted, simulated)
    invalid = invalid_cells(simulated)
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
                "invalid_by_state": invalid.get(agr.leg_cm, {}),
                "plot": str(png),
            }
        )
        if agr.efficiency:
            scatter = plot_efficiency_comparison(agr, out / f"efficiency_leg{agr.leg_cm:g}cm.png")
            legs[-1]["efficiency"] = {
                c.measure: {
                    "cells": len(c.predicted),
                    "pearson_r": c.pearson_r,
                    "spearman_rho": c.spearman_rho,
                }
                for c in agr.efficiency
            }
            legs[-1]["efficiency_plot"] = str(scatter)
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
        if leg["invalid_by_state"]:
            states = ", ".join(
                f"{state} {n['trials']} trials in {n['cells']} cells"
                for state, n in leg["invalid_by_state"].items()
            )
            print(f"  invalid simulated trials: {states}")
        offsets = ", ".join(
            f"ξ={x:g}: " + ("n/a" if o is None else f"{o:+d}")
            for x, o in zip(leg["xi"], leg["boundary_offset_steps"], strict=True)
        )
        print(f"  boundary offset (simulated − predicted) per ξ: {offsets}")
        for measure, c in leg.get("efficiency", {}).items():
            print(
                f"  {measure}, predicted vs simulated cell medians: {c['cells']} cells, "
                f"Pearson r {c['pearson_r']:.2f}, Spearman ρ {c['spearman_rho']:.2f}; "
                f"plot {leg['efficiency_plot']}"
            )


# ---- sidewind -------------------------------------------------------------------------------
def run_sidewind(
    models: dict[float, RobotModel],
    a_lat: float,
    a_vert: float,
    xis: list[float],
    proto: Protocol,
    config: SimConfig,
    engine: Engine,
    plot: Path | None,
    allow_overspeed: bool = False,
    quiet: bool = True,
) -> dict[str, Any]:
    """Lateral displacement per cycle from an upright start, per robot and ξ."""
    waves = [(a_lat, a_vert, float(x)) for x in xis]
    cells = run_cells(
        models, waves, proto, engine, config, False, None, allow_overspeed, quiet=quiet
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
        "cycles": proto.cycles,
        "period_s": proto.period,
        "seed": proto.seed,
        "protocol": proto.constants(),
        "curves": curves,
    }
    peak = proto.gait(Cell(0.0, a_lat, a_vert, 0.0)).peak_speed()  # the same at every ξ
    result.update(_speed_note(list(models.values()), peak, allow_overspeed))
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
        f"sidewinding from upright: A_lat = {format_angle(r['A_lat_rad'])}, "
        f"A_vert = {format_angle(r['A_vert_rad'])}, {r['cycles']:g} cycles of {r['period_s']:g} s"
    )
    for c in r["curves"]:
        print(
            f"  leg {c['leg_cm']:g} cm, ξ = {c['xi']:.1f}: lateral "
            f"{c['lateral_bl_per_cycle']:+.3f} body lengths per cycle, "
            f"{c['rolls_per_cycle']:+.2f} rolls per cycle ({c['valid_trials']} valid trials)"
        )
    if "plot" in r:
        print(f"plot written to {r['plot']}")


# ---- robustness -----------------------------------------------------------------------------
def run_robustness(
    model: RobotModel,
    cell: Cell,
    proto: Protocol,
    config: SimConfig,
    axis: Axis,
    values: tuple[float, ...] | None,
    engine: Engine,
    quiet: bool = True,
) -> dict[str, Any]:
    """The margin of one cell along ``axis`` (validation.simulated_margins), as plain data with the
    cell, the protocol, the settings and the wall time [s]."""
    start = time.perf_counter()
    expected = len(values) if values is not None else math.ceil(math.log2(len(axis.grid()))) + 2
    with progress_bar(expected, f"{axis.name} values", quiet, "value") as bar:
        margin = cell_margin(
            model, cell, proto, config, axis, values, engine, lambda _: bar.update()
        )
    return {
        **margin.to_dict(),
        "cell": {"leg_cm": cell.leg_cm, "A_rad": cell.A_lat, "xi": cell.xi},
        "protocol": proto.constants(),
        "config": asdict(config),
        "elapsed_s": time.perf_counter() - start,
    }


def print_robustness(r: dict[str, Any]) -> None:
    """Readable summary of :func:`run_robustness`."""
    print("\n".join(margin_lines(r)))


def print_robustness_map(s: dict[str, Any]) -> None:
    """Readable summary of :func:`validation.margin_map.robustness_map`."""
    print("\n".join(map_lines(s)))
