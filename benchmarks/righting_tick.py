"""Benchmark: the righting controller's tick, ``Controller.step``, median and p99 [µs].

The plan of the 11 cm robot (``righting plan``); ticks at 80 Hz over a scripted episode that
visits every state: upright (``watch``), inverted (dwell, ``blend``, ``roll``, a stalled
attempt, escalation), then upright again (``recover`` back to neutral, ``watch``), with a noisy
IMU and a bent posture. Each tick is timed alone with ``time.perf_counter_ns``.

Run: ``python benchmarks/righting_tick.py [--ticks 20000]``.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from reduced.model.floor import GRAVITY
from reduced.model.loading import load_robot
from reduced.model.roll import roll_frame, up_direction
from righting.controller import Controller, Imu
from righting.planner import build_plan

TICK = 1.0 / 80.0  # [s]


def main() -> None:
    """Print the tick's median and p99 time and the states it visited."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ticks", type=int, default=20000)
    args = parser.parse_args()
    model = load_robot(None, 0.11)
    plan = build_plan(model)
    rng = np.random.default_rng(0)
    q = rng.uniform(-0.5, 0.5, model.n_joints)
    R, o = model.link_placements(q)
    frame = roll_frame(R, o[0], o[-1])
    episode = [0.0] * 200 + [math.pi] * 2000 + [0.05] * 1000  # upright, inverted, upright
    times, states = [], set()
    controller = Controller(plan)
    for k in range(args.ticks):
        gamma = episode[k % len(episode)]
        if k % len(episode) == 0:
            controller = Controller(plan)
        g = -GRAVITY * up_direction(gamma, 0.0, frame) + rng.normal(0.0, 0.3, 3)
        imu = Imu(g, rng.normal(0.0, 0.02, 3))
        start = time.perf_counter_ns()
        controller.step(imu, q, (k % len(episode)) * TICK)
        times.append(time.perf_counter_ns() - start)
        states.add(controller.state)
    us = np.array(times) / 1000.0
    print(f"Controller.step over {args.ticks} ticks ({', '.join(sorted(states))}):")
    print(
        f"  median {np.median(us):.1f} µs, p99 {np.percentile(us, 99):.1f} µs, "
        f"max {us.max():.0f} µs"
    )


if __name__ == "__main__":
    main()
