"""Benchmark: the whole predicted behaviour diagram (legs 0 and 11 cm, 12 × 16 cells, 5 trials,
3 cycles) by the quasi-static rollout; prints wall time, cost per cell and per trial, and A*(ξ).

Run: ``python benchmarks/diagram.py [--steps-per-cycle M] [--repeat N]``. The machine may be
shared with other work while it runs: the figures are wall-clock times of this process.

Step convergence, measured by running it at M and 2M and comparing the trials' roll counts
(1920 trials): M = 48 → 96 changes 30, 96 → 192 changes 20 (two limbless cells near the edge
of the rolling region change P_sr; two legged cells with more than two rolls per cycle keep
P_sr = 1), 192 → 384 changes 5 (one cell: limbless, A = 11π/24, ξ = 1.5, P_sr 1 → 0); hence
``landscape.rollout.STEPS_PER_CYCLE`` = 192.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from pathlib import Path

# benchmarks/landscape.py would shadow the landscape package: keep this folder off the path
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != Path(__file__).parent.resolve()]

import numpy as np  # noqa: E402

from landscape.diagram import predict_diagram  # noqa: E402
from landscape.rollout import STEPS_PER_CYCLE  # noqa: E402
from reduced.model import RobotModel  # noqa: E402
from reduced.morphology import Morphology  # noqa: E402
from reduced.protocol import CYCLES, GRID_AMPLITUDES, GRID_LEGS_CM, GRID_XIS, TRIALS  # noqa: E402


def main() -> None:
    """Time the diagram and print the figures."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--steps-per-cycle", type=int, default=STEPS_PER_CYCLE)
    parser.add_argument("--repeat", type=int, default=1, help="timed runs (the best is kept)")
    args = parser.parse_args()
    robots = [(leg, RobotModel.from_morphology(Morphology.reference(leg))) for leg in GRID_LEGS_CM]
    cells = len(GRID_AMPLITUDES) * len(GRID_XIS)
    print(f"cores: {os.cpu_count()}, load average {os.getloadavg()[0]:.2f} (machine shared)")
    print(
        f"grid: legs {GRID_LEGS_CM} cm × {len(GRID_AMPLITUDES)} A × {len(GRID_XIS)} ξ = "
        f"{cells * len(robots)} cells, {TRIALS} trials, {CYCLES} cycles, "
        f"{args.steps_per_cycle} steps/cycle"
    )
    per_leg = {}
    for leg, model in robots:
        best, cpu = math.inf, math.inf
        for _ in range(args.repeat):
            start, start_cpu = time.perf_counter(), time.process_time()
            d = predict_diagram([(leg, model)], steps_per_cycle=args.steps_per_cycle)
            best = min(best, time.perf_counter() - start)
            cpu = min(cpu, time.process_time() - start_cpu)
        per_leg[leg] = (best, d)
        print(
            f"leg {leg:g} cm: {best:.2f} s wall ({cpu:.2f} s CPU), {1000 * best / cells:.1f} "
            f"ms/cell, {1000 * best / cells / TRIALS:.2f} ms/trial"
        )
    total = sum(t for t, _ in per_leg.values())
    n = cells * len(robots)
    print(f"whole diagram: {total:.2f} s, {1000 * total / n:.1f} ms/cell (goal ≤ 1 s)")
    print("A*(ξ) [rad (deg)], lowest A with P_sr ≥ 0.5:")
    print("    ξ" + "".join(f"{f'leg {leg:g} cm':>18}" for leg in per_leg))
    stars = {leg: d.minimal_amplitudes()[0] for leg, (_, d) in per_leg.items()}
    for k, xi in enumerate(GRID_XIS):
        row = ""
        for leg in per_leg:
            a = stars[leg][k]
            row += f"{'none' if np.isnan(a) else f'{a:.4f} ({math.degrees(a):.1f}°)':>18}"
        print(f"{xi:5g}{row}")


if __name__ == "__main__":
    main()
