"""The text each ``landscape`` subcommand prints (its ``--json`` is the same data, one object)."""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from typing import Any

from reduced.model.units import format_angle

Result = Mapping[str, Any]


def compute_lines(info: Result) -> Iterator[str]:
    """``landscape compute``: rest states, the straight barrier, the gait's lowest barrier."""
    st, gait = info["straight"], info["gait"]
    leg = "user robot" if info["leg_m"] is None else f"legs {info['leg_m'] * 100:g} cm"
    yield f"robot: {leg}, total mass {info['mass_kg'] * 1000:.1f} g"
    yield "straight body, rest states (U = m g h, h the CoM height):"
    for s in st["rest_states"]:
        yield (
            f"  {s['kind']:<8} {s['energy_J'] * 1000:9.1f} mJ  h {s['height_m'] * 1000:6.1f} mm"
            f"  roll {s['roll_rad']:+.3f} rad  pitch {s['pitch_rad']:+.3f} rad"
            + ("  (neutral: rolls at no cost)" if s["neutral"] else "")
        )
    if st["barrier_J"] is None:
        yield "straight barrier inverted → upright: none (no upright rest state)"
    else:
        yield (
            f"straight barrier inverted → upright: {st['barrier_J']:.4f} J = "
            f"{st['barrier_mJ']:.1f} mJ = CoM lift {st['lift_m'] * 1000:.1f} mm"
        )
    if "saddle" in st:
        sd = st["saddle"]
        yield (
            f"  saddle at roll {sd['roll_rad']:+.3f} rad, pitch {sd['pitch_rad']:+.3f} rad; "
            f"roll-only barrier (pitch relaxed) {st['roll_barrier_J'] * 1000:.1f} mJ"
        )
    if "grid_check" in st:
        gc = st["grid_check"]
        yield (
            f"  sphere-grid check ({gc['points']} points): {gc['barrier_J'] * 1000:.1f} mJ "
            f"(grid resolution {gc['resolution_J'] * 1000:.1f} mJ)"
        )
    yield (
        f"gait A_lat {format_angle(gait['A_lat_rad'])}, A_vert {format_angle(gait['A_vert_rad'])}, "
        f"ξ {gait['xi']:g}, {gait['phases']} phases over one cycle:"
    )
    low = gait["min_barrier_J"]
    low_text = "∞ (never an upright rest state)" if low is None else f"{low * 1000:.1f} mJ"
    yield f"  minimum barrier {low_text} at ωt = {gait['min_barrier_phase_rad']:.4f} rad"
    yield f"wrote {len(info.context['files'])} files to {info.context['out']}"


def diagram_lines(result: Result) -> Iterator[str]:
    """``landscape diagram``: the grid, A*(ξ) per leg, the design chart, the files."""
    legs = [f"{leg:g}" for leg in result["legs_cm"]]
    if result["robot"].lower().endswith(".urdf"):
        yield f"robot {result['robot']}: its own legs, labelled leg 0 cm in the outputs"
    yield (
        f"predicted diagram: legs {', '.join(legs)} cm; {len(result['amplitudes_rad'])} "
        f"amplitudes × {len(result['xis'])} ξ; {result['trials']} trials × "
        f"{result['cycles']:g} cycles; {result['steps_per_cycle']} steps/cycle; "
        f"{result['elapsed_s']:.1f} s"
    )
    yield "minimal righting amplitude A*(ξ) = lowest grid A with P_sr ≥ 0.5:"
    yield "    ξ" + "".join(f"{'leg ' + leg + ' cm':>22}" for leg in legs)
    for xi in result["xis"]:
        cells = [format_angle(result["A_star"][leg][f"{xi:g}"]) for leg in legs]
        yield f"{xi:5g}" + "".join(f"{c:>22}" for c in cells)
    for row in result.get("design_chart", []):
        best = format_angle(row["A_star_best"])
        if row["best_xi"] is not None:
            best += f" at ξ = {row['best_xi']:g}"
        yield (
            f"design chart: leg {row['leg_cm']:g} cm: A* one-shot "
            f"{format_angle(row['A_star_one_shot'])}, best ξ {best}"
        )
    yield "wrote " + ", ".join(result["files"])


def sensitivity_lines(result: Result) -> Iterator[str]:
    """``landscape sensitivity``: the boundary per value and leg against the baseline."""
    from reduced.experiment.sensitivity_report import report_lines

    yield from report_lines(result)


def robustness_lines(result: Result) -> Iterator[str]:
    """``landscape robustness``: one cell's margin, or each leg's map."""
    from landscape.predicted_margins import note
    from reduced.experiment.robustness_report import map_lines, margin_lines

    if "maps" in result:
        for summary in result["maps"]:
            yield from map_lines(summary)
        yield f"{result['elapsed_s']:.1f} s"
    else:
        yield from margin_lines(result, note(result["axis"]))
