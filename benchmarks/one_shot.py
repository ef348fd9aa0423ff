"""Benchmark: the one-shot A* (half a cycle of ξ = 0) per leg, start state and vertical sign,
quasi-static and simulated side by side, and the start phase at A = π/4 on the 11 cm robot.

A trial *rights* when it rights at least once in its half cycle (net rightings ≠ 0; an invalid
simulated trial does not); A* is the smallest grid amplitude π/24 … π/2 at which at least
``SUCCESS_P_SR`` of the protocol's 5 trials do (``landscape.diagram.one_shot_minimal_amplitude``
on the quasi-static side, ``validation.cell.run_cells`` with ``Protocol(cycles=0.5, …)`` on the
simulated side). At ξ = 0 the gait conventions ``index_from`` and ``phase_index`` do not enter
the joint angles; the script checks that first.

Run: ``python benchmarks/one_shot.py [--workers 2]`` (about 1000 PyBullet trials of half a
cycle; a few minutes on 2 cores).
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from landscape.diagram import one_shot_minimal_amplitude
from landscape.trials import cell_rolls
from reduced.gait import INDEX_FROM, PHASE_INDEX, Gait
from reduced.model.morphology import Morphology
from reduced.model.robot import RobotModel
from reduced.model.units import format_angle
from reduced.protocol import (
    GRID_AMPLITUDES_TUPLE,
    GRID_LEGS_CM,
    STARTS,
    SUCCESS_P_SR,
    Cell,
    Protocol,
)
from reduced.run.engine import LocalEngine
from reduced.run.job import RunContext
from validation.cell import run_cells

SIGNS = (1, -1)
START_PHASES = {"0": 0.0, "π/2": math.pi / 2, "π": math.pi, "3π/2": 3 * math.pi / 2}  # [rad]
REFERENCE_LEG_CM = 11.0
REFERENCE_A = math.pi / 4  # [rad]


def check_conventions_irrelevant(model: RobotModel) -> None:
    """At ξ = 0 every (index_from, phase_index) gives the same joint angles, and the same
    quasi-static one-shot A*; raise otherwise."""
    phases = np.linspace(0.0, 2.0 * math.pi, 97)
    ref = Gait.two_wave(REFERENCE_A).angles_at_phase(phases, model.roles)
    for index_from in INDEX_FROM:
        for phase_index in PHASE_INDEX:
            gait = Gait.two_wave(REFERENCE_A, index_from=index_from, phase_index=phase_index)
            if not np.array_equal(gait.angles_at_phase(phases, model.roles), ref):
                raise SystemExit(f"ξ = 0 angles differ with {index_from}/{phase_index}")
    a = one_shot_minimal_amplitude(model, REFERENCE_LEG_CM)
    b = one_shot_minimal_amplitude(
        model, REFERENCE_LEG_CM, protocol=Protocol(index_from="tail", phase_index="position")
    )
    if a != b:
        raise SystemExit(f"one-shot A* differs with tail/position: {a} vs {b}")
    print("check: at ξ = 0, index_from and phase_index change neither q(t) nor the one-shot A*")


def simulated_fractions(
    models: dict[float, RobotModel], amplitudes: tuple[float, ...], proto: Protocol, engine
) -> tuple[dict[float, np.ndarray], int]:
    """Per leg, the fraction of trials righting once per amplitude; and the invalid trials."""
    cells = [(a, a, 0.0) for a in amplitudes]
    results = run_cells(models, cells, proto, run=RunContext(engine))
    frac = {leg: np.zeros(len(amplitudes)) for leg in models}
    invalid = 0
    for res in results:
        i = amplitudes.index(res.A_lat)
        frac[res.leg_cm][i] = np.mean([r.valid and r.rightings != 0 for r in res.rows])
        invalid += sum(not r.valid for r in res.rows)
    return frac, invalid


def a_star(frac: np.ndarray, amplitudes: tuple[float, ...]) -> float | None:
    """The smallest amplitude [rad] whose fraction of righting trials is ≥ SUCCESS_P_SR."""
    hits = np.flatnonzero(frac >= SUCCESS_P_SR)
    return None if hits.size == 0 else amplitudes[int(hits[0])]


def _show(a: float | None) -> str:
    return "none" if a is None else format_angle(a)


def main() -> None:
    """Measure and print the tables."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    models = {
        float(leg): RobotModel.from_morphology(Morphology.reference(leg)) for leg in GRID_LEGS_CM
    }
    amps = GRID_AMPLITUDES_TUPLE
    check_conventions_irrelevant(models[REFERENCE_LEG_CM])
    wall0 = time.perf_counter()
    rows = []
    with LocalEngine(args.workers) as engine:
        for start in STARTS:
            for sign in SIGNS:
                proto = Protocol(cycles=0.5, start=start, vertical_sign=sign)
                sim, invalid = simulated_fractions(models, amps, proto, engine)
                for leg, model in models.items():
                    qs = one_shot_minimal_amplitude(model, leg, amps, proto)
                    rows.append((leg, start, sign, qs, a_star(sim[leg], amps), sim[leg], invalid))
        print(
            f"\none-shot A* (½ cycle of ξ = 0, ≥ {SUCCESS_P_SR:.0%} of 5 trials right once), "
            f"grid π/24 … π/2 ({time.perf_counter() - wall0:.0f} s)"
        )
        print(f"{'leg':>6}  {'start':8}  {'sign':>4}  {'quasi-static':>20}  {'PyBullet':>20}")
        for leg, start, sign, qs, sm, _, _ in sorted(rows, key=lambda r: (r[0], r[1], -r[2])):
            print(f"{leg:4g}cm  {start:8}  {sign:+4d}  {_show(qs):>20}  {_show(sm):>20}")
        print("\nPyBullet fraction of trials righting once per amplitude (k·π/24, k = 1 … 12):")
        for leg, start, sign, _, _, frac, invalid in sorted(
            rows, key=lambda r: (r[0], r[1], -r[2])
        ):
            line = " ".join(f"{f:.1f}" for f in frac)
            print(
                f"{leg:4g}cm  {start:8}  {sign:+d}  {line}   ({invalid} invalid trials, both legs)"
            )

        print(
            f"\nstart phase, leg {REFERENCE_LEG_CM:g} cm, A = π/4, one shot: trials righting once"
        )
        print(f"{'start':8}  {'start_phase':>12}  {'quasi-static':>12}  {'PyBullet':>8}")
        cell = Cell.two_wave(REFERENCE_LEG_CM, REFERENCE_A, 0.0)
        model = models[REFERENCE_LEG_CM]
        for start in STARTS:
            for name, phase in START_PHASES.items():
                proto = Protocol(cycles=0.5, start=start, start_phase=phase)
                rolls = cell_rolls(model, [cell], proto).rolls
                qs = int(np.sum(rolls != 0))
                (res,) = run_cells(
                    {REFERENCE_LEG_CM: model},
                    [(REFERENCE_A, REFERENCE_A, 0.0)],
                    proto,
                    run=RunContext(engine),
                )
                sm = sum(r.valid and r.rightings != 0 for r in res.rows)
                print(f"{start:8}  {name:>12}  {qs:>10}/5  {sm:>6}/5")


if __name__ == "__main__":
    main()
