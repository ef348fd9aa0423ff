"""Exact curved bodies (landscape.exact) against their polygonal skeleton, on the test snake.

The 16-joint public-style snake of ``examples/urdf_robots.py`` (cylinder collisions) is frozen
in 72 shapes (six amplitudes π/24 … 11π/24 × ξ ∈ {0, 0.4, 1} × four phases of the two-wave
gait). Printed:

- **time**: the shapes' analyses (rest states and barriers) exact and on the skeleton alone,
  and their ratio;
- **settling**: how many of the skeleton's rest faces the exact body leaves (it settles more
  than 0.01 rad away), and the rest states reported either way;
- **heights**: the exact rest heights minus the skeleton's at the same faces (the sampling
  bound is r (1 − cos(π/32)) = 0.12 mm);
- **barriers**: exact minus skeleton, and the exact barrier against the mountain pass of the
  exact heights on a 40 000-point sphere grid (within its resolution or not).

Then the quasi-static rollout (:mod:`landscape.rolling`): the protocol's trials on the full
diagram grid (12 amplitudes × 16 spatial frequencies × 5 seeded trials × 3 cycles of 192
steps), once with every rest state exact and once on the skeleton alone (the rollout before
the exact one). Printed:

- **rollout time**: both, warm (the kernels compiled by a first small run), their ratio and
  the time per trial step;
- **rollout agreement**: trials whose righting count differs, cells whose predicted P_sr
  differs and by how much, and the largest difference of the final body roll γ.

Run: ``python benchmarks/exact.py`` (about 20 s).
"""

from __future__ import annotations

import importlib.util
import math
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from landscape import rollout as rollout_module
from landscape.barrier import analyse_all
from landscape.energy import Shapes
from landscape.sphere import grid_pass
from reduced.gait import Gait
from reduced.model.robot import RobotModel
from reduced.protocol import (
    CYCLES,
    GRID_AMPLITUDES,
    GRID_XIS,
    TRIALS,
    perturbation,
    trial_seed,
)

AMPLITUDES = np.arange(1, 13, 2) * math.pi / 24  # [rad]
XIS = (0.0, 0.4, 1.0)
PHASES = 2.0 * math.pi * np.arange(4) / 4  # [rad]
MOVED = 0.01  # [rad] a rest face the exact body settles farther than this from is left


def _snake() -> RobotModel:
    path = Path(__file__).resolve().parents[1] / "examples" / "urdf_robots.py"
    spec = importlib.util.spec_from_file_location("urdf_robots", path)
    robots = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(robots)
    with tempfile.TemporaryDirectory() as folder:
        urdf = Path(folder) / "snake.urdf"
        urdf.write_text(robots.snake_urdf())
        return RobotModel.from_urdf(urdf)


def _skeleton_only(build):
    """The shape table without its curved pieces: the rollout then descends the skeleton."""

    def table(model, Q, keep):
        built = build(model, Q, keep)
        built.pieces = None
        return built

    return table


def _run(model: RobotModel, gaits: list, perts: list) -> tuple[float, list]:
    t0 = time.perf_counter()
    runs = rollout_module.rollouts(model, gaits, perts)
    return time.perf_counter() - t0, runs


def _rollouts(model: RobotModel) -> None:
    gaits = [Gait.two_wave(float(a), float(x)) for a in GRID_AMPLITUDES for x in GRID_XIS]
    perts = [
        [perturbation(trial_seed(0, 0.0, g.A_lat, g.xi, k)) for k in range(TRIALS)] for g in gaits
    ]
    rollout_module.rollouts(model, gaits[:2], [p[:1] for p in perts[:2]])  # compile
    t_exact, exact = _run(model, gaits, perts)
    build = rollout_module._Table.build
    rollout_module._Table.build = _skeleton_only(build)
    try:
        rollout_module.rollouts(model, gaits[:2], [p[:1] for p in perts[:2]])
        t_skeleton, skeleton = _run(model, gaits, perts)
    finally:
        rollout_module._Table.build = build
    trials = len(gaits) * TRIALS
    steps = trials * (len(exact[0][0].t) - 1)
    print(f"{trials} trials of {CYCLES} cycles on the 16-joint snake ({len(gaits)} cells)")
    print(
        f"rollout time: exact {t_exact:.2f} s, skeleton {t_skeleton:.2f} s "
        f"(ratio {t_exact / t_skeleton:.1f}×; {t_exact / steps * 1e6:.0f} µs vs "
        f"{t_skeleton / steps * 1e6:.0f} µs per trial step)"
    )
    count = sum(
        a.count.rightings != b.count.rightings
        for ca, cb in zip(exact, skeleton, strict=True)
        for a, b in zip(ca, cb, strict=True)
    )
    p_exact = np.array([np.mean([r.rights() for r in c]) for c in exact])
    p_skeleton = np.array([np.mean([r.rights() for r in c]) for c in skeleton])
    moved = np.flatnonzero(p_exact != p_skeleton)
    final = max(
        abs(a.gamma[-1] - b.gamma[-1])
        for ca, cb in zip(exact, skeleton, strict=True)
        for a, b in zip(ca, cb, strict=True)
    )
    print(f"rollout agreement: {count} of {trials} trials count different rightings")
    largest = np.max(np.abs(p_exact - p_skeleton), initial=0.0)
    print(f"predicted P_sr differs in {len(moved)} of {len(gaits)} cells (largest {largest:.2f})")
    print(f"largest |Δγ| at the end of a trial: {final:.3f} rad")


def main() -> int:
    model = _snake()
    Q = np.vstack(
        [
            Gait(A_lat=a, A_vert=a, xi=xi).angles_at_phase(PHASES, model.roles)
            for a in AMPLITUDES
            for xi in XIS
        ]
    )
    shapes = Shapes.from_angles(model, Q)
    t0 = time.perf_counter()
    exact = analyse_all(shapes)
    t_exact = time.perf_counter() - t0
    t0 = time.perf_counter()
    skeleton = analyse_all(replace(shapes, rounds=None))
    t_skeleton = time.perf_counter() - t0
    print(f"{len(Q)} shapes of the 16-joint snake")
    print(
        f"time: exact {t_exact:.2f} s, skeleton {t_skeleton:.3f} s "
        f"(ratio {t_exact / t_skeleton:.0f}×)"
    )
    faces = moved = 0
    rise = []
    for a in exact:
        for f in np.flatnonzero(a.graph.rest):
            u, h = a.graph.exact.rest(a.graph.normals[f])
            faces += 1
            moved += bool(np.linalg.norm(u - a.graph.normals[f]) > MOVED)
            if np.linalg.norm(u - a.graph.normals[f]) <= MOVED:
                rise.append(h - a.graph.heights[f])
    print(
        f"settling: {moved} of {faces} skeleton rest faces settle elsewhere; rest states "
        f"{sum(len(a.states) for a in exact)} exact, {sum(len(a.states) for a in skeleton)} "
        "on the skeleton"
    )
    rise = np.array(rise) * 1e3
    print(f"heights where the body stays: exact − skeleton {rise.min():.4f} … {rise.max():.4f} mm")
    diff, within, checked = [], 0, 0
    for a, b in zip(exact, skeleton, strict=True):
        if math.isfinite(a.barrier.barrier_J) and math.isfinite(b.barrier.barrier_J):
            diff.append(a.barrier.barrier_J - b.barrier.barrier_J)
        bar = a.barrier
        if bar.start is not None and bar.target is not None:
            grid = grid_pass(a.graph, a.mass, bar.start.up, bar.target.up, 40_000)
            checked += 1
            within += abs(bar.barrier_J - (grid.level_J - bar.start.energy_J)) <= grid.resolution_J
    diff = np.array(diff) * 1e3
    print(
        f"barriers: exact − skeleton {diff.min():+.1f} … {diff.max():+.1f} mJ "
        f"(median |Δ| {np.median(np.abs(diff)):.2f} mJ, {len(diff)} shapes with both finite)"
    )
    print(f"barriers within the exact sphere grid's resolution: {within} of {checked}")
    _rollouts(model)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
