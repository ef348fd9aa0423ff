"""Benchmark: a quasi-static sensitivity study, 3 parameters × 4 values on legs 0 and 11 cm,
full grid (12 × 16 cells, 5 trials, 3 cycles); prints the wall time against the 60 s goal.

Run: ``python benchmarks/sensitivity.py [--workers N]``. The parameters are ``legs.tilt``
(0°, 10°, 20°, 30°), ``legs.mount`` (0, ⅓, ⅔, 1) and ``perturbation_scale`` (½, 1, 2, 4):
``legs.*`` is skipped on the limbless robot and the values equal to the baseline (tilt 0,
mount 0, scale 1) are the baseline, so the study predicts 2 + 3 + 3 + 2 × 3 = 14 one-leg
diagrams instead of 2 × 12 + 2. The machine may be shared: the figures are wall-clock times.
"""

from __future__ import annotations

import argparse
import os
import time

from landscape.predicted_sensitivity import predict_sensitivity
from reduced.experiment.params import parse_param
from reduced.experiment.sensitivity import variants
from reduced.model.morphology import Morphology
from reduced.model.robot import RobotModel
from reduced.protocol import GRID_LEGS_CM, STANDARD
from reduced.run.engine import LocalEngine

PARAMS = (
    "legs.tilt=0,10deg,20deg,30deg",
    "legs.mount=0,0.3333,0.6667,1",
    "perturbation_scale=0.5,1,2,4",
)
GOAL_S = 60.0  # [s]


def main() -> None:
    """Time the study and print the figures."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--workers", type=int, default=2, help="engine workers (default 2)")
    args = parser.parse_args()
    params = [parse_param(text) for text in PARAMS]
    robots = [(leg, RobotModel.from_morphology(Morphology.reference(leg))) for leg in GRID_LEGS_CM]
    bases, todo, skipped = variants(params, robots, STANDARD)
    print(f"cores: {os.cpu_count()}, load average {os.getloadavg()[0]:.2f} (machine shared)")
    start, before = time.perf_counter(), os.times()
    with LocalEngine(args.workers) as engine:
        study = predict_sensitivity(params, robots, engine=engine)
    wall, after = time.perf_counter() - start, os.times()
    cpu = sum(after[:4]) - sum(before[:4])  # this process and its (finished) workers
    distinct = len({v.key() for v in [*bases, *todo]})
    print(
        f"{len(params)} parameters × 4 values × legs {GRID_LEGS_CM} cm: {len(todo)} variants "
        f"({len(skipped)} parameter-leg pairs skipped), {distinct} distinct one-leg diagrams"
    )
    print(
        f"wall {wall:.1f} s with {args.workers} workers ({wall / distinct:.2f} s per diagram), "
        f"CPU {cpu:.1f} s; goal ≤ {GOAL_S:g} s: {'met' if wall <= GOAL_S else 'not met'}; "
        f"load average now {os.getloadavg()[0]:.2f}"
    )
    for name, per in study.tornado().items():
        print(f"  {name}: mean |A shift| " + ", ".join(f"leg {k} cm {v}" for k, v in per.items()))


if __name__ == "__main__":
    main()
