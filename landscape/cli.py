"""``landscape``: quasi-static landscapes (``compute``) and behaviour diagrams (``diagram``)."""

from __future__ import annotations

import argparse

from reduced.cli import OneLineParser, run_main


def get_argument_parser() -> argparse.ArgumentParser:
    """The ``landscape`` argument parser."""
    parser = OneLineParser(
        prog="landscape",
        description="Quasi-static energy landscapes, barriers and predicted self-righting "
        "behaviour diagrams. Energies in [J], lengths [m] (--leg in cm), angles [rad].",
    )
    sub = parser.add_subparsers(dest="command", required=True, parser_class=OneLineParser)
    _add_compute(sub)
    _add_diagram(sub)
    return parser


# ---- landscape compute --------------------------------------------------------------------------
def _add_compute(sub: argparse._SubParsersAction) -> None:
    from reduced.cli import robot_arguments

    p = sub.add_parser(
        "compute",
        help="landscape, rest states and barriers of one robot",
        description="Quasi-static energy landscape of one robot: rest states, the mountain-pass "
        "barrier inverted → upright of the straight body, and the barrier along one cycle of the "
        "two-wave gait. Energies [J] (printed also in mJ), heights [m] (printed in mm), angles "
        "[rad]; --leg in centimetres.",
    )
    robot_arguments(p)
    p.add_argument(
        "--amplitude",
        default="pi/4",
        metavar="A",
        help="gait amplitude A_lat = A_vert: radians (0.785), pi/4-style or 45deg (default pi/4)",
    )
    p.add_argument("--xi", default="0", help="spatial frequency ξ (default 0: the rolling gait)")
    p.add_argument(
        "--phases",
        default="64",
        metavar="N",
        help="gait phases over one cycle ωt ∈ [0, 2π) (default 64)",
    )
    p.add_argument(
        "--grid",
        default="20000",
        metavar="N",
        help="points of the sphere grid that checks the exact barrier (default 20000)",
    )
    p.add_argument(
        "--out",
        default="landscape-out",
        metavar="DIR",
        help="output directory (default ./landscape-out)",
    )
    p.add_argument("--json", action="store_true", help="print the summary as one JSON object")
    p.set_defaults(func=_cmd_compute)


def _int_option(text: str, name: str, lo: int, hi: int) -> int:
    from reduced.errors import InvalidValue

    try:
        value = int(str(text).strip())
    except ValueError as err:
        raise InvalidValue(name, text, "expected an integer") from err
    if not lo <= value <= hi:
        raise InvalidValue(name, text, f"must be within {lo} … {hi}")
    return value


def _cmd_compute(args: argparse.Namespace) -> int:
    import json
    from pathlib import Path

    from landscape.compute import compute, write_outputs
    from reduced.cli import UsageError, robot_from_args
    from reduced.gait import Gait
    from reduced.units import parse_angle, parse_float

    amplitude = parse_angle(args.amplitude, "--amplitude")
    xi = parse_float(args.xi, "--xi")
    phases = _int_option(args.phases, "--phases", 1, 4096)
    grid = _int_option(args.grid, "--grid", 1000, 1_000_000)
    model = robot_from_args(args)
    report = compute(model, Gait.two_wave(amplitude, xi), phases, grid)
    out = Path(args.out)
    try:
        paths = write_outputs(report, out)
    except OSError as err:
        raise UsageError(f"cannot write to {out}: {err.strerror or err}") from err
    info = report.summary()
    if args.json:
        print(json.dumps(info))
    else:
        _print_compute(info, out, len(paths))
    return 0


def _print_compute(info: dict, out: object, n_files: int) -> None:
    st, gait = info["straight"], info["gait"]
    leg = "user robot" if info["leg_m"] is None else f"legs {info['leg_m'] * 100:g} cm"
    print(f"robot: {leg}, total mass {info['mass_kg'] * 1000:.1f} g")
    print("straight body, rest states (U = m g h, h the CoM height):")
    for s in st["rest_states"]:
        print(
            f"  {s['kind']:<8} {s['energy_J'] * 1000:9.1f} mJ  h {s['height_m'] * 1000:6.1f} mm"
            f"  roll {s['roll_rad']:+.3f} rad  pitch {s['pitch_rad']:+.3f} rad"
        )
    if st["barrier_J"] is None:
        print("straight barrier inverted → upright: none (no upright rest state)")
    else:
        print(
            f"straight barrier inverted → upright: {st['barrier_J']:.4f} J = "
            f"{st['barrier_mJ']:.1f} mJ = CoM lift {st['lift_m'] * 1000:.1f} mm"
        )
    if "saddle" in st:
        sd = st["saddle"]
        print(
            f"  saddle at roll {sd['roll_rad']:+.3f} rad, pitch {sd['pitch_rad']:+.3f} rad; "
            f"roll-only barrier (pitch relaxed) {st['roll_barrier_J'] * 1000:.1f} mJ"
        )
    if "grid_check" in st:
        gc = st["grid_check"]
        print(
            f"  sphere-grid check ({gc['points']} points): {gc['barrier_J'] * 1000:.1f} mJ "
            f"(grid resolution {gc['resolution_J'] * 1000:.1f} mJ)"
        )
    print(
        f"gait A_lat {gait['A_lat_rad']:.4f} rad, A_vert {gait['A_vert_rad']:.4f} rad, "
        f"ξ {gait['xi']:g}, {gait['phases']} phases over one cycle:"
    )
    low = gait["min_barrier_J"]
    low_text = "∞ (never an upright rest state)" if low is None else f"{low * 1000:.1f} mJ"
    print(f"  minimum barrier {low_text} at ωt = {gait['min_barrier_phase_rad']:.4f} rad")
    print(f"wrote {n_files} files to {out}")


# ---- landscape diagram --------------------------------------------------------------------------
def _add_diagram(sub: argparse._SubParsersAction) -> None:
    sub.add_parser("diagram", help="quasi-static predicted behaviour diagram")


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``landscape`` console script."""
    return run_main(get_argument_parser(), argv)
