"""Speed of the PyBullet validation: raw stepping, trials per minute, projected full grid.

Prints:
- raw stepping of the chain at 240 Hz with one motor command per step [steps/s per core];
- a sample of real protocol trials (cells spread over the grid, both leg lengths) with 1 and
  2 worker processes: trials per minute, simulated seconds per wall second per core;
- the projected time of the full behaviour diagram (2 legs × 12 A × 16 ξ × 5 trials);
- optionally (``--full``) that full sweep, measured, in a temporary directory;
- the load average before and after (the machine may be shared).

Run: ``python benchmarks/sweep.py [--sample 24] [--full]``.
"""

from __future__ import annotations

import argparse
import math
import os
import tempfile
import time
from pathlib import Path

import numpy as np

from reduced.gait import Gait
from reduced.model.morphology import Morphology
from reduced.model.robot import RobotModel
from reduced.protocol import GRID_AMPLITUDES, GRID_LEGS_CM, GRID_XIS, TRIALS, Cell, Protocol
from reduced.run.engine import LocalEngine
from reduced.run.job import RunContext
from validation.sim import SimConfig, Simulator
from validation.sweep import sweep
from validation.trial_jobs import cell_jobs, run_job

RAW_STEPS = 4000


def raw_stepping(model: RobotModel) -> float:
    """Steps per second of the settled chain under a constant position command."""
    with Simulator(model) as sim:
        sim.trial(Gait.two_wave(math.pi / 4), cycles=0.1)  # loads and settles the world
        p, cid, body = sim.p, sim.client, sim.body
        joints = list(range(model.n_joints))
        target = [0.2] * model.n_joints
        forces = model.effort_limit.tolist()
        gains = [sim.config.position_gain] * model.n_joints
        start = time.perf_counter()
        for _ in range(RAW_STEPS):
            p.setJointMotorControlArray(
                body,
                joints,
                p.POSITION_CONTROL,
                targetPositions=target,
                forces=forces,
                positionGains=gains,
                physicsClientId=cid,
            )
            p.stepSimulation(physicsClientId=cid)
        return RAW_STEPS / (time.perf_counter() - start)


def sample_jobs(models: dict[float, RobotModel], n: int, config: SimConfig) -> list:
    """``n`` trials per leg at cells spread evenly over the grid (trial 0 of each)."""
    rng = np.random.default_rng(0)
    cells = [(A, xi) for A in GRID_AMPLITUDES for xi in GRID_XIS]
    pick = rng.choice(len(cells), size=n, replace=False)
    return [
        cell_jobs(model, Cell.two_wave(leg, *cells[i]), Protocol(trials=1), config)[0]
        for leg, model in models.items()
        for i in pick
    ]


def timed(jobs: list, workers: int) -> tuple[float, list]:
    """Wall time [s] and rows of the jobs on ``workers`` processes."""
    start = time.perf_counter()
    rows = list(LocalEngine(workers).map_unordered(run_job, jobs))
    return time.perf_counter() - start, rows


def main() -> None:
    """Run the benchmark and print its figures."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sample", type=int, default=24, help="trials per leg (default 24)")
    parser.add_argument("--full", action="store_true", help="also run the full grid")
    args = parser.parse_args()
    print(f"load average before: {os.getloadavg()[0]:.2f} (2-core machine, shared)")
    models = {leg: RobotModel.from_morphology(Morphology.reference(leg)) for leg in GRID_LEGS_CM}
    for leg, model in models.items():
        print(f"raw stepping, leg {leg:g} cm: {raw_stepping(model):,.0f} steps/s per core")
    config = SimConfig()
    jobs = sample_jobs(models, args.sample, config)
    rates = {}
    for workers in (1, 2):
        wall, rows = timed(jobs, workers)
        sim_s = sum(r.steps for r in rows) * config.timestep
        rates[workers] = len(rows) / wall * 60.0
        invalid = sum(not r.valid for r in rows)
        print(
            f"{workers} worker(s): {len(rows)} trials in {wall:.1f} s = {rates[workers]:.1f} "
            f"trials/min, {sim_s / wall / workers:.1f} sim-s per wall-s per core, "
            f"{invalid} invalid, max tracking error "
            f"{max(r.tracking_error_rad for r in rows):.3f} rad"
        )
    print(f"scaling 1 → 2 workers: ×{rates[2] / rates[1]:.2f}")
    full = len(GRID_LEGS_CM) * len(GRID_AMPLITUDES) * len(GRID_XIS) * TRIALS
    print(
        f"projected full grid ({full} trials, 2 legs × {len(GRID_AMPLITUDES)} A × "
        f"{len(GRID_XIS)} ξ × {TRIALS}): {full / rates[2]:.1f} min with 2 workers"
    )
    if args.full:
        with tempfile.TemporaryDirectory() as tmp:
            start = time.perf_counter()
            rows = sweep(models, Path(tmp), run=RunContext(LocalEngine(2)))
            wall = time.perf_counter() - start
        print(
            f"measured full grid: {len(rows)} trials in {wall / 60:.1f} min "
            f"({sum(not r.valid for r in rows)} invalid)"
        )
    print(f"load average after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
