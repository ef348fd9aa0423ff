"""The text each ``validate`` subcommand prints (its ``--json`` is the same data, one object)."""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from typing import Any

from reduced.model.units import format_angle
from reduced.protocol import SUCCESS_P_SR

Result = Mapping[str, Any]


def _states(counts: dict[str, int], template: str) -> str:
    """``template`` with ``{}`` replaced by e.g. ``2 tracking, 1 runaway``; empty if no count."""
    return template.format(", ".join(f"{n} {s}" for s, n in counts.items())) if counts else ""


def _rate(value: float | None) -> str:
    return "n/a" if value is None or value != value else f"{100 * value:.1f} %"


def run_lines(r: Result) -> Iterator[str]:
    """``validate run``: the trials, their medians and the cell's P_sr."""
    what = f"A = {format_angle(r['A_rad'])}, ξ = {r['xi']:g}"
    if "gait" in r:
        peak = format_angle(r["A_rad"])
        what = f"{r['family']} gait {r['gait']} (peak A* = {peak}, ξ = {r['xi']:g})"
    yield (
        f"leg {r['leg_cm']:g} cm, {what}: "
        f"{len(r['trials'])} trials × {r['cycles']:g} cycles, period {r['period_s']:g} s, "
        f"inverted start"
    )
    yield (
        "trial  seed                  rolls/cycle  lateral [BL/cycle]  tracking [rad]  "
        "settle [s]  wall [s]  health"
    )
    for t in r["trials"]:
        yield (
            f"{t['trial']:5d}  {t['seed']:<20d}  {t['rolls_per_cycle']:+11.2f}  "
            f"{t['lateral_bl_per_cycle']:+18.3f}  {t['tracking_error_rad']:14.4f}  "
            f"{t['settle_s']:10.2f}  {t['wall_s']:8.2f}  {t['health']}"
        )
    yield (
        f"medians: work per righting {r['median_work_per_righting_J']:.3f} J, time to right "
        f"{r['median_time_to_right_s']:.2f} s (over the trials that righted), work "
        f"{r['median_work_J']:.3f} J, peak torque {r['median_peak_torque_Nm']:.3f} N·m"
    )
    verdict = "rights" if r["succeeded"] else "does not right"
    invalid = _states(r["invalid_by_state"], "; invalid: {}")
    yield (
        f"P_sr = {r['P_sr']:.2f} over {r['valid_trials']} valid trials "
        f"(class: {verdict}, threshold {SUCCESS_P_SR}){invalid}"
    )
    if "gif" in r:
        yield (f"GIF of trial 0 written to {r['gif']}")


def sweep_lines(s: Result) -> Iterator[str]:
    """``validate sweep``: what ran, per leg the righting cells and A*(ξ), the plots."""
    summ = s["summary"]
    yield (
        f"{s['trials']} trials in {s['out']} ({summ.get('ran', 0)} run now in "
        f"{summ.get('run_wall_s', 0):.1f} s, {summ.get('invalid', 0)} invalid"
        f"{_states(summ.get('invalid_by_state', {}), ' ({})')}, "
        f"{summ.get('failed', 0)} failed to run)"
    )
    for leg in s["legs"]:
        yield (
            f"leg {leg['leg_cm']:g} cm: {leg['righting_cells']}/{leg['cells']} cells right "
            f"(P_sr ≥ {SUCCESS_P_SR}), {leg['invalid_trials']} invalid trials"
            f"{_states(leg['invalid_by_state'], ' ({})')}, max tracking error "
            f"{leg['max_tracking_error_rad']:.3f} rad; heatmap {leg['plot']}"
        )
        bounds = ", ".join(
            f"ξ={x:g}: {format_angle(a)}"
            for x, a in zip(leg["xi"], leg["boundary_A_rad"], strict=True)
        )
        yield (f"  minimal righting A per ξ: {bounds}")
        yield (f"  maps of work per righting {leg['work_plot']}, time to right {leg['time_plot']}")


def compare_lines(r: Result) -> Iterator[str]:
    """``validate compare``: per leg the agreement and the boundary offsets."""
    for leg in r["legs"]:
        yield (
            f"leg {leg['leg_cm']:g} cm: {leg['cells']} cells, same class in "
            f"{100 * leg['same_class']:.1f}%, mean |boundary offset| "
            f"{leg['mean_abs_offset_steps']:.2f} grid steps; plot {leg['plot']}"
        )
        if leg["invalid_by_state"]:
            states = ", ".join(
                f"{state} {n['trials']} trials in {n['cells']} cells"
                for state, n in leg["invalid_by_state"].items()
            )
            yield (f"  invalid simulated trials: {states}")
        offsets = ", ".join(
            f"ξ={x:g}: " + ("n/a" if o is None else f"{o:+d}")
            for x, o in zip(leg["xi"], leg["boundary_offset_steps"], strict=True)
        )
        yield (f"  boundary offset (simulated − predicted) per ξ: {offsets}")
        for measure, c in leg.get("efficiency", {}).items():
            yield (
                f"  {measure}, predicted vs simulated cell medians: {c['cells']} cells, "
                f"Pearson r {c['pearson_r']:.2f}, Spearman ρ {c['spearman_rho']:.2f}; "
                f"plot {leg['efficiency_plot']}"
            )


def sidewind_lines(r: Result) -> Iterator[str]:
    """``validate sidewind``: the lateral displacement per robot and ξ."""
    yield (
        f"sidewinding from upright: A_lat = {format_angle(r['A_lat_rad'])}, "
        f"A_vert = {format_angle(r['A_vert_rad'])}, {r['cycles']:g} cycles of {r['period_s']:g} s"
    )
    for c in r["curves"]:
        yield (
            f"  leg {c['leg_cm']:g} cm, ξ = {c['xi']:.1f}: lateral "
            f"{c['lateral_bl_per_cycle']:+.3f} body lengths per cycle, "
            f"{c['rolls_per_cycle']:+.2f} rolls per cycle ({c['valid_trials']} valid trials)"
        )
    if "plot" in r:
        yield (f"plot written to {r['plot']}")


def recommend_lines(result: Result) -> Iterator[str]:
    """``validate recommend``: the three recommended cells and the file."""
    yield (f"recommended gaits, legs {result['leg_cm']:g} cm (simulated, {result['simulated']}):")
    for name, what in (("cheapest", "lowest work per righting"), ("fastest", "quickest to right"),
                       ("most_robust", "largest margins")):  # fmt: skip
        c = result[name]
        if c is None:
            why = "no margin map" if name == "most_robust" else "no cell rights"
            yield (f"  {name:<12} none ({why})")
            continue
        margins = ", ".join(
            f"{ax} {m['margin']:g} {m['unit']}{' (censored)' if m['censored'] else ''}"
            for ax, m in c["margins"].items()
        )
        yield (
            f"  {name:<12} A {format_angle(c['A_rad'])}, ξ {c['xi']:g} ({what}): P_sr "
            f"{c['P_sr']:.2f}, work/righting {c['median_work_per_righting_J']:.2f} J, time to "
            f"right {c['median_time_to_right_s']:.2f} s"
            + (f"; margins: {margins}" if margins else "")
        )
    yield (f"wrote {result['file']}")


def righting_lines(r: Result) -> Iterator[str]:
    """``validate righting``: the controller against the baseline, by tip-over kind."""
    first = r["first_attempt"]
    yield (
        f"righting, legs {r['leg_cm']:g} cm: {r['trials']} seeded tip-overs (seed {r['seed']}), "
        f"{r['tipped_trials']} tipped, {r['upright_trials']} upright; plan {r['plan']} (first: "
        f"{first['strategy']}, A {first['A_rad']:.3f} rad, ξ {first['xi']:g})"
    )
    for name, p in (("controller", ""), ("baseline", "baseline_")):
        yield (
            f"  {name:<10} success {_rate(r[p + 'success_rate'])}, time to right median "
            f"{r[p + 'time_to_right_median_s']:.2f} s, p95 {r[p + 'time_to_right_p95_s']:.2f} s, "
            f"work {r[p + 'work_J_median']:.2f} J, peak torque {r[p + 'peak_torque_Nm_median']:.2f}"
            f" N·m; failures {r[p + 'failures'] or 'none'}; upright starts turned over "
            f"{r[p + 'upright_turned_over']}"
        )
    for kind, e in r["by_kind"].items():
        yield (
            f"  {kind:<6} {e['trials']} trials, {e['tipped']} tipped: controller "
            f"{_rate(e['success_rate'])}, baseline {_rate(e['baseline_success_rate'])}"
        )
    if "gif" in r:
        yield (f"GIF of trial 0 written to {r['gif']}")


def sensitivity_lines(result: Result) -> Iterator[str]:
    """``validate sensitivity``: the boundary per value and leg against the baseline."""
    from reduced.experiment.sensitivity_report import report_lines

    yield from report_lines(result)


def robustness_lines(result: Result) -> Iterator[str]:
    """``validate robustness``: one cell's margin, or the map's summary."""
    from reduced.experiment.robustness_report import map_lines, margin_lines

    yield from map_lines(result) if "csv" in result else margin_lines(result)
