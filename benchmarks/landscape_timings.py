"""Timings of the quasi-static landscape: whole `landscape compute --leg 11` and design-chart
(`landscape diagram --leg-sweep 0:12:1`) processes, first run on an empty kernel cache and
cached; U(γ), exact barrier, 2-D map, gait-phase scans and the 12 × 16 grid of scans.

Run: ``python benchmarks/landscape_timings.py``. Prints best-of-repeats and median wall times; the
machine's load average is printed with them (the machine may be shared).
"""

from __future__ import annotations

import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from landscape.barrier import analyse, gait_barriers
from landscape.energy import Shapes
from landscape.hull import hull_graph
from landscape.maps import energy_map, roll_grid, roll_profile
from landscape.sphere import grid_pass, sphere_grid
from reduced.gait import Gait, rolling
from reduced.model.morphology import Morphology
from reduced.model.robot import RobotModel
from reduced.protocol import GRID_AMPLITUDES, GRID_XIS

SCAN_PHASES = 64  # phases of one gait-phase scan
COMPUTE_REPEATS = 3  # whole `landscape compute --leg 11` processes timed (median)
CHART_REPEATS = 3  # whole design-chart processes (`landscape diagram --leg-sweep 0:12:1`)
GRID_SCAN_PHASES = 16  # phases per scan in the 12 × 16 (A, ξ) grid


def _time(fn: Callable[[], object], repeats: int) -> tuple[float, float, float]:
    """Best and median wall time and median CPU time [s] of ``fn`` over ``repeats`` calls."""
    fn()
    wall, cpu = [], []
    for _ in range(repeats):
        t, c = time.perf_counter(), time.process_time()
        fn()
        wall.append(time.perf_counter() - t)
        cpu.append(time.process_time() - c)
    return min(wall), statistics.median(wall), statistics.median(cpu)


def _line(name: str, best: float, median: float, cpu: float) -> None:
    print(
        f"  {name:<50} wall best {best * 1e3:8.3f} ms, median {median * 1e3:8.3f} ms; "
        f"CPU {cpu * 1e3:8.3f} ms"
    )


def _process(command: list[str], out: str, env: dict[str, str]) -> float:
    """Wall time [s] of one ``landscape`` command process writing to ``out``, start to exit."""
    t = time.perf_counter()
    subprocess.run(
        [sys.executable, "-m", "landscape", *command, "--out", out],
        check=True,
        stdout=subprocess.DEVNULL,
        env=env,
    )
    return time.perf_counter() - t


def _command_line(command: list[str], repeats: int) -> None:
    """``landscape COMMAND`` as a whole process: the first run with an empty cache of compiled
    kernels and sphere grid, then the median of ``repeats`` cached runs."""
    with tempfile.TemporaryDirectory() as tmp:
        env = {**os.environ, "SELFRIGHT_CACHE_DIR": str(Path(tmp) / "cache")}
        env.pop("NUMBA_CACHE_DIR", None)
        first = _process(command, str(Path(tmp) / "out"), env)
        times = [_process(command, str(Path(tmp) / "out"), env) for _ in range(repeats)]
    print(
        f"  landscape {' '.join(command)}, whole process: first run (empty cache) {first:.2f} s; "
        f"cached median of {repeats} {statistics.median(times):.2f} s (best {min(times):.2f} s)"
    )


def main() -> None:
    """Print every figure."""
    print(f"load average before: {os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs (shared)")
    _command_line(["compute", "--leg", "11"], COMPUTE_REPEATS)
    _command_line(["diagram", "--leg-sweep", "0:12:1", "--quiet"], CHART_REPEATS)
    gamma = roll_grid(360)
    for leg in (0.0, 11.0):
        model = RobotModel.from_morphology(Morphology.reference(leg))
        q = rolling(math.pi / 4).angles_at_phase(np.array([1.9]), model.roles)
        shapes = Shapes.from_angles(model, q)
        a = analyse(shapes)
        print(
            f"legs {leg:g} cm: {shapes.points.shape[1]} body points, "
            f"{len(a.graph.vertices)} hull vertices, {a.graph.n_faces} faces, "
            f"{len(a.graph.edges)} tipping edges (A = π/4 shape at ωt = 1.9)"
        )
        _line(
            "U(γ), 360 rolls, pitch relaxed (hull given)",
            *_time(lambda a=a: roll_profile(a.graph, a.frame, a.mass, gamma), 50),
        )
        _line(
            "U(γ), 360 rolls, pitch relaxed (from body points)",
            *_time(
                lambda a=a, s=shapes: roll_profile(hull_graph(s.points[0]), a.frame, a.mass, gamma),
                50,
            ),
        )
        _line(
            "hull graph (compiled quickhull + faces + tipping edges)",
            *_time(lambda s=shapes: hull_graph(s.points[0]), 50),
        )
        _line(
            "exact barrier (hull, rest states, mountain pass)",
            *_time(lambda s=shapes: analyse(s), 50),
        )
        _line(
            "2-D map, 360 rolls × 181 pitches",
            *_time(lambda a=a: energy_map(a.graph, a.frame, a.mass), 10),
        )
        sphere_grid(40_000)
        b = a.barrier
        _line(
            "sphere-grid check, 40 000 points (grid cached)",
            *_time(
                lambda a=a, b=b: grid_pass(
                    a.graph.vertices, a.mass, b.start.up, b.target.up, 40_000
                ),
                3,
            ),
        )
        _line(
            f"gait-phase scan, {SCAN_PHASES} phases (A = π/4, ξ = 0)",
            *_time(lambda m=model: gait_barriers(m, rolling(math.pi / 4), SCAN_PHASES), 5),
        )
        gaits = [Gait.two_wave(float(amp), float(xi)) for amp in GRID_AMPLITUDES for xi in GRID_XIS]
        t, c = time.perf_counter(), time.process_time()
        lows = [gait_barriers(model, g, GRID_SCAN_PHASES).min_barrier_J for g in gaits]
        total, cpu = time.perf_counter() - t, time.process_time() - c
        n_shapes = len(gaits) * GRID_SCAN_PHASES
        print(
            f"  whole {len(GRID_AMPLITUDES)} × {len(GRID_XIS)} (A, ξ) grid of scans, "
            f"{GRID_SCAN_PHASES} phases each ({n_shapes} shapes): wall {total:.2f} s, CPU "
            f"{cpu:.2f} s ({cpu / n_shapes * 1e3:.3f} ms CPU per shape); lowest barrier in the "
            f"grid {min(lows) * 1e3:.1f} mJ"
        )
    print(f"load average after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
