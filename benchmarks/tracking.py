"""Tracking error over a simulated sweep: its distribution and the trials the health bound flags.

Reads a sweep's ``diagram.csv`` (``validate sweep --out DIR``) and prints, per leg length, the
percentiles of the per-trial tracking error (``tracking_error_rad``: the largest
|commanded − measured| joint angle over the trial's samples and joints), the largest errors,
the gap around :data:`validation.health.TRACKING_ERROR_MAX` (largest error at or below it,
smallest above it) and the trials above it, cell by cell. ``--plot PNG`` draws the histogram
(log-spaced bins) with the bound.

Run: ``python benchmarks/tracking.py DIR [--plot tracking.png]``.
"""

from __future__ import annotations

import argparse
import csv
import math
from pathlib import Path

import numpy as np

from validation.health import TRACKING_ERROR_MAX

PERCENTILES = (50, 90, 95, 99, 99.5, 100)
LARGEST = 10  # largest errors listed per leg


def _angle(x: float) -> str:
    k = x / (math.pi / 24)
    return f"{round(k)}π/24" if abs(k - round(k)) < 1e-9 else f"{x:.4f} rad"


def read(path: Path) -> list[dict[str, str]]:
    """The rows of a sweep's diagram.csv (or of ``DIR/diagram.csv``) that ran."""
    if path.is_dir():
        path = path / "diagram.csv"
    with open(path, newline="") as fh:
        return [r for r in csv.DictReader(fh) if math.isfinite(float(r["tracking_error_rad"]))]


def report(rows: list[dict[str, str]], bound: float) -> None:
    """Print the distribution per leg and the trials above ``bound`` [rad]."""
    for leg in sorted({float(r["leg_cm"]) for r in rows}):
        mine = [r for r in rows if float(r["leg_cm"]) == leg]
        e = np.array([float(r["tracking_error_rad"]) for r in mine])
        pct = ", ".join(
            f"p{p:g} {v:.3f}"
            for p, v in zip(PERCENTILES, np.percentile(e, PERCENTILES), strict=True)
        )
        print(f"leg {leg:g} cm, {len(e)} trials: tracking error [rad] {pct}")
        print(f"  largest: {', '.join(f'{v:.3f}' for v in np.sort(e)[::-1][:LARGEST])}")
        below, above = e[e <= bound], e[e > bound]
        smallest = f", smallest {above.min():.3f}" if len(above) else ""
        print(
            f"  at or below {bound:g} rad: {len(below)} trials, largest "
            f"{below.max(initial=0.0):.3f}; above: {len(above)} trials{smallest}"
        )
        for r in sorted(mine, key=lambda r: (float(r["A_rad"]), float(r["xi"]), int(r["trial"]))):
            if float(r["tracking_error_rad"]) > bound:
                print(
                    f"    A = {_angle(float(r['A_rad']))}, ξ = {float(r['xi']):g}, trial "
                    f"{r['trial']}: {float(r['tracking_error_rad']):.3f} rad ({r['health']})"
                )
    flagged = sum(float(r["tracking_error_rad"]) > bound for r in rows)
    print(f"bound {bound:g} rad flags {flagged} of {len(rows)} trials")


def plot(rows: list[dict[str, str]], bound: float, path: Path) -> None:
    """Histogram of the tracking error per leg (log-spaced bins) with the bound, as a PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    e_all = np.array([float(r["tracking_error_rad"]) for r in rows])
    bins = np.geomspace(max(e_all.min(), 1e-3), max(e_all.max(), bound) * 1.1, 60)
    fig, ax = plt.subplots(figsize=(7, 4))
    for leg in sorted({float(r["leg_cm"]) for r in rows}):
        e = [float(r["tracking_error_rad"]) for r in rows if float(r["leg_cm"]) == leg]
        ax.hist(e, bins=bins, histtype="step", linewidth=1.5, label=f"leg {leg:g} cm")
    ax.axvline(bound, color="k", linestyle="--", label=f"bound {bound:g} rad")
    ax.set(xscale="log", yscale="log", xlabel="tracking error [rad]", ylabel="trials")
    ax.set_title("max |commanded − measured| joint angle per trial")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    print(f"histogram written to {path}")


def main() -> None:
    """Parse the arguments, print the report, draw the histogram if asked."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sweep", type=Path, help="sweep directory or its diagram.csv")
    parser.add_argument(
        "--bound",
        type=float,
        default=TRACKING_ERROR_MAX,
        help=f"bound [rad] (default validation.health.TRACKING_ERROR_MAX = {TRACKING_ERROR_MAX})",
    )
    parser.add_argument("--plot", type=Path, help="histogram PNG")
    args = parser.parse_args()
    rows = read(args.sweep)
    report(rows, args.bound)
    if args.plot is not None:
        plot(rows, args.bound, args.plot)


if __name__ == "__main__":
    main()
