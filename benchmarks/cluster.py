"""Trials per minute on the local engine and on a Dask cluster; the Dask path's overhead.

Prints:
- real protocol trials (cells spread over the grid, both leg lengths, 3 cycles) on
  ``LocalEngine`` with 1 and 2 worker processes and on a 2-worker ``LocalCluster``
  (``DaskEngine``): trials per minute, and the same rows on every engine (wall time aside);
- the overhead per job of each path, from jobs that do almost nothing
  (``reduced.protocol.perturbation`` of a seed);
- the load average before and after (the machine may be shared).

Run: ``python benchmarks/cluster.py [--sample 24] [--jobs 400]`` (needs ``selfright[cluster]``).
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import time
from collections.abc import Callable

from distributed import LocalCluster
from sweep import sample_jobs  # benchmarks/sweep.py: the same sample of cells

from reduced.model.morphology import Morphology
from reduced.model.robot import RobotModel
from reduced.protocol import GRID_LEGS_CM, perturbation
from reduced.run.engine import DaskEngine, Engine, LocalEngine
from validation.sim import SimConfig
from validation.trial_jobs import run_job


def timed(engine: Engine, fn: Callable, jobs: list) -> tuple[float, list]:
    """Wall time [s] and results of the jobs on ``engine``."""
    start = time.perf_counter()
    results = list(engine.map_unordered(fn, jobs))
    return time.perf_counter() - start, results


def _rows(rows: list) -> list:
    """Rows sorted by key, wall time cleared (the only field that varies)."""
    return sorted((dataclasses.replace(r, wall_s=0.0) for r in rows), key=lambda r: r.key())


def main() -> None:
    """Run the benchmark and print its figures."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sample", type=int, default=24, help="trials per leg (default 24)")
    parser.add_argument("--jobs", type=int, default=400, help="no-op jobs (default 400)")
    args = parser.parse_args()
    print(f"load average before: {os.getloadavg()} (2-core machine, shared with others)")
    models = {leg: RobotModel.from_morphology(Morphology.reference(leg)) for leg in GRID_LEGS_CM}
    jobs = sample_jobs(models, args.sample, SimConfig())
    noop = list(range(args.jobs))
    walls, reference = {}, None

    def report(name: str, engine: Engine) -> None:
        nonlocal reference
        with engine:
            wall, rows = timed(engine, run_job, jobs)
        walls[name] = wall
        same = reference is None or _rows(rows) == reference
        reference = reference or _rows(rows)
        print(
            f"{name}: {len(rows)} trials in {wall:.1f} s = {len(rows) / wall * 60:.1f} "
            f"trials/min ({'same rows' if same else 'ROWS DIFFER'})"
        )

    def overhead(name: str, engine: Engine) -> None:
        with engine:
            wall, _ = timed(engine, perturbation, noop)
        print(f"{name}: {len(noop)} no-op jobs, {wall / len(noop) * 1000:.2f} ms per job")

    report("local, 1 worker", LocalEngine(1))
    report("local, 2 workers", LocalEngine(2))
    overhead("local, 1 worker", LocalEngine(1))
    overhead("local, 2 workers", LocalEngine(2))
    with LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        address = cluster.scheduler_address
        with DaskEngine(address) as warm:  # the workers import and build the robots once
            timed(warm, run_job, jobs[: 2 * len(models)])
        report("Dask LocalCluster, 2 workers", DaskEngine(address))
        extra = walls["Dask LocalCluster, 2 workers"] - walls["local, 2 workers"]
        print(f"Dask vs local 2 workers on trials: {extra / len(jobs) * 1000:+.0f} ms per trial")
        overhead("Dask, 1 task per worker thread", DaskEngine(address))
        overhead("Dask, 4 tasks ahead per worker thread", DaskEngine(address, max_pending=4))
    print(f"load average after: {os.getloadavg()}")


if __name__ == "__main__":
    main()
