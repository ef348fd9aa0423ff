"""Benchmark: the whole predicted behaviour diagram (legs 0 and 11 cm, 12 × 16 cells, 5 trials,
3 cycles) by the quasi-static rollout against the simulated one (PyBullet) of the same grid.

Prints the predicted diagram's wall time (best of ``--repeat``; compiled kernels loaded
beforehand), cost per cell and per trial, and A*(ξ); then runs ``--sample`` PyBullet trials per
leg (trial 0 of cells spread evenly over the grid, on 2 worker processes as ``validate sweep``
runs by default), scales their time to the grid's 1920 trials, and prints both times and their
ratio.

Run: ``python benchmarks/diagram.py [--steps-per-cycle M] [--repeat N] [--sample K]``. The
machine may be shared with other work while it runs: the figures are wall-clock times of this
process, with the load average.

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
import time

import numpy as np

from landscape.diagram import predict_diagram
from landscape.rollout import STEPS_PER_CYCLE
from reduced.model.morphology import Morphology
from reduced.model.robot import RobotModel
from reduced.protocol import (
    CYCLES,
    GRID_AMPLITUDES,
    GRID_LEGS_CM,
    GRID_XIS,
    TRIALS,
    Cell,
    Grid,
    Protocol,
)
from reduced.run.engine import LocalEngine
from validation.sim import SimConfig
from validation.trial_jobs import cell_jobs, run_job

SIM_WORKERS = 2  # validate sweep's default on this 2-core machine


def simulated_seconds(robots: list[tuple[float, RobotModel]], sample: int) -> tuple[float, int]:
    """Wall time [s] of ``sample`` PyBullet trials per leg (trial 0 of cells spread evenly
    over the grid) on :data:`SIM_WORKERS` processes, and the number of trials run."""
    cells = [(a, xi) for a in GRID_AMPLITUDES for xi in GRID_XIS]
    pick = np.random.default_rng(0).choice(len(cells), size=sample, replace=False)
    config = SimConfig()
    jobs = [
        cell_jobs(model, Cell.two_wave(leg, *cells[i]), Protocol(trials=1), config)[0]
        for leg, model in robots
        for i in pick
    ]
    start = time.perf_counter()
    rows = list(LocalEngine(SIM_WORKERS).map_unordered(run_job, jobs))
    return time.perf_counter() - start, len(rows)


def main() -> None:
    """Time the diagram and print the figures."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--steps-per-cycle", type=int, default=STEPS_PER_CYCLE)
    parser.add_argument("--repeat", type=int, default=3, help="timed runs (the best is kept)")
    parser.add_argument(
        "--sample", type=int, default=12, help="PyBullet trials per leg (0: the prediction only)"
    )
    args = parser.parse_args()
    robots = [(leg, RobotModel.from_morphology(Morphology.reference(leg))) for leg in GRID_LEGS_CM]
    cells = len(GRID_AMPLITUDES) * len(GRID_XIS)
    print(f"cores: {os.cpu_count()}, load average {os.getloadavg()[0]:.2f} (machine shared)")
    print(
        f"grid: legs {GRID_LEGS_CM} cm × {len(GRID_AMPLITUDES)} A × {len(GRID_XIS)} ξ = "
        f"{cells * len(robots)} cells, {TRIALS} trials, {CYCLES} cycles, "
        f"{args.steps_per_cycle} steps/cycle"
    )
    predict_diagram(robots, Grid((GRID_AMPLITUDES[0],), (0.0,)))  # loads the compiled kernels
    whole, whole_cpu = math.inf, math.inf
    for _ in range(args.repeat):
        start, start_cpu = time.perf_counter(), time.process_time()
        predict_diagram(robots, steps_per_cycle=args.steps_per_cycle)
        whole = min(whole, time.perf_counter() - start)
        whole_cpu = min(whole_cpu, time.process_time() - start_cpu)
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
    n = cells * len(robots)
    print(
        f"whole diagram, both legs in one call: {whole:.2f} s wall ({whole_cpu:.2f} s CPU), "
        f"{1000 * whole / n:.1f} ms/cell (goal ≤ 1 s)"
    )
    print("A*(ξ) [rad (deg)], lowest A with P_sr ≥ 0.5:")
    print("    ξ" + "".join(f"{f'leg {leg:g} cm':>18}" for leg in per_leg))
    stars = {leg: d.minimal_amplitudes()[0] for leg, (_, d) in per_leg.items()}
    for k, xi in enumerate(GRID_XIS):
        row = ""
        for leg in per_leg:
            a = stars[leg][k]
            row += f"{'none' if np.isnan(a) else f'{a:.4f} ({math.degrees(a):.1f}°)':>18}"
        print(f"{xi:5g}{row}")

    if args.sample > 0:
        sim_wall, sim_n = simulated_seconds(robots, args.sample)
        full = n * TRIALS
        sim_full = sim_wall / sim_n * full
        print(
            f"simulated (PyBullet, {SIM_WORKERS} workers): {sim_n} trials in {sim_wall:.1f} s → "
            f"{sim_full:.0f} s ({sim_full / 60:.1f} min) for the grid's {full} trials"
        )
        print(f"ratio simulated / predicted: ×{sim_full / whole:.0f} (goal ≥ ×300)")
    print(f"load average after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
