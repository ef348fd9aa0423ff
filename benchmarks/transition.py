"""The transition zone: how many cells have an intermediate P_sr, and where, on both sides.

A cell is *fractional* when 0 < P_sr < 1. Its place is its offset from the predicted
boundary A*(ξ) (MISSION's protocol, 5 trials, ×1 perturbations) in grid steps of A
(π/24); ξ without a predicted A* are counted apart. Measured against the perturbation
scale (×1, ×2, ×4 of every half-width of reduced.protocol) and the number of trials (5, 20):

- quasi-static: the full grid, both legs, scales 1, 2, 4 × trials 5, 20 (predict_diagram);
- PyBullet: the boundary cells of ``benchmarks/quasistatic_limit.py`` at T = 4 s, scales
  1, 2, 4 at 5 trials and scale 1 at 20 trials. The prediction's counts are also given on
  those cells alone, so the two sides are compared on the same cells.

A fractional cell can come from trials that differ (some right, some do not) or from every
trial rolling part of the time (e.g. 2 rolls in 3 cycles: 0.67); the table separates them:
``mixed`` = cells whose trials do not all have the same rolls per cycle.

Results are cached under ``CACHE/pred/`` and ``CACHE/sim/``.

Run: ``python benchmarks/transition.py [--cache /tmp/selfright-study-r2] [--predicted …]
[--simulated …] [--workers 2]``.
"""

from __future__ import annotations

import importlib.util
from collections import Counter
from dataclasses import replace
from pathlib import Path

import numpy as np

from landscape.diagram import predict_diagram
from landscape.rollout import rollouts
from reduced.protocol import FULL_GRID, STANDARD, Cell, Protocol, p_sr

_spec = importlib.util.spec_from_file_location(
    "quasistatic_limit", Path(__file__).with_name("quasistatic_limit.py")
)
ql = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(ql)

SCALES = (1.0, 2.0, 4.0)
TRIALS = (5, 20)


def predicted(cache: Path, models: dict, proto: Protocol) -> tuple[np.ndarray, np.ndarray]:
    """P_sr (L, nA, nX) and 'mixed' flags of the full-grid prediction (cached)."""
    path = cache / "pred" / f"scale{proto.perturbation_scale:g}_n{proto.trials}.npz"
    if not path.exists():
        d = predict_diagram(list(models.items()), FULL_GRID, proto)
        path.parent.mkdir(parents=True, exist_ok=True)
        np.savez(path, p_sr=d.p_sr, rolls=d.rolls)
    data = np.load(path)
    rolls = data["rolls"]
    return data["p_sr"], np.ptp(rolls, axis=-1) > 0


def split_perturbations(
    cache: Path, models: dict, cells: dict[float, list[tuple[int, int]]], scale: float
) -> dict[str, dict[float, np.ndarray]]:
    """Quasi-static P_sr and mixed flags of the boundary cells (5 trials) with only the
    start-orientation (roll, pitch) or only the gait-phase part of the ×scale perturbations
    (cached in ``CACHE/pred/split_scale<scale>.npz``)."""
    path = cache / "pred" / f"split_scale{scale:g}.npz"
    if not path.exists():
        proto = replace(STANDARD, perturbation_scale=scale)
        out = {}
        for part in ("orientation", "phase"):
            for leg, mine in cells.items():
                mine_cells = [
                    Cell.two_wave(leg, FULL_GRID.amplitudes[j], FULL_GRID.xis[k]) for j, k in mine
                ]
                perts = [
                    [
                        replace(p, phase_offset=0.0)
                        if part == "orientation"
                        else replace(p, roll_offset=0.0, pitch_offset=0.0)
                        for p in proto.perturbations(c)
                    ]
                    for c in mine_cells
                ]
                gaits = [proto.gait(c) for c in mine_cells]
                runs = rollouts(models[leg], gaits, perts, proto.cycles)
                rolls = np.array([[r.count.rolls_per_cycle for r in cell] for cell in runs])
                out[f"{part}_{leg:g}"] = rolls
        path.parent.mkdir(parents=True, exist_ok=True)
        np.savez(path, **out)
    data = np.load(path)
    return {
        part: {leg: data[f"{part}_{leg:g}"] for leg in cells} for part in ("orientation", "phase")
    }


def sim_split_perturbations(
    cache: Path, model: object, leg: float, mine: list[tuple[int, int]], scale: float
) -> dict[str, np.ndarray]:
    """PyBullet rolls per cycle (C, 5) of the boundary cells of one leg with only one part of
    the ×scale perturbations: orientation (roll, pitch), phase, friction (run serially here;
    cached in ``CACHE/sim/split_leg<leg>_scale<scale>.npz``)."""
    from validation.sim import Simulator

    path = cache / "sim" / f"split_leg{leg:g}_scale{scale:g}.npz"
    if not path.exists():
        proto = replace(STANDARD, perturbation_scale=scale)
        keep = {
            "orientation": lambda p: replace(p, phase_offset=0.0, friction_scale=1.0),
            "phase": lambda p: replace(p, roll_offset=0.0, pitch_offset=0.0, friction_scale=1.0),
            "friction": lambda p: replace(p, roll_offset=0.0, pitch_offset=0.0, phase_offset=0.0),
        }
        out = {}
        with Simulator(model) as sim:
            for part, only in keep.items():
                rolls = []
                for j, k in mine:
                    cell = Cell.two_wave(leg, FULL_GRID.amplitudes[j], FULL_GRID.xis[k])
                    gait = proto.gait(cell)
                    trials = [
                        sim.trial(gait, only(p), proto.cycles) for p in proto.perturbations(cell)
                    ]
                    rolls.append([t.rolls_per_cycle for t in trials])
                out[part] = np.array(rolls)
        np.savez(path, **out)
    return dict(np.load(path))


def offsets(frac: np.ndarray, boundary: list[int | None]) -> Counter:
    """Counter of the fractional cells' offsets from A*(ξ) [grid steps] ('-' = no A*)."""
    out: Counter = Counter()
    for j, k in np.argwhere(frac):
        b = boundary[k]
        out["-" if b is None else f"{j - b:+d}"] += 1
    return out


def _fmt(count: Counter) -> str:
    keys = sorted((k for k in count if k != "-"), key=int) + (["-"] if "-" in count else [])
    return " ".join(f"{k}:{count[k]}" for k in keys) or "—"


def main() -> None:
    """Print the band width per side, leg, scale and trials, and where the band lies."""
    args = ql.parser(__doc__).parse_args()
    pred, _, cells = ql.load(args)
    models = ql.robots(pred.legs_cm)
    ql.adopt(args.cache, ql.trials_csv(args.simulated), cells)
    sim_protos = [replace(STANDARD, perturbation_scale=s) for s in SCALES]
    sim_protos.append(replace(STANDARD, trials=20))
    runs = ql.simulate(args.cache, models, FULL_GRID, cells, sim_protos, args.workers)
    print("fractional cells (0 < P_sr < 1): count [mixed trials] and offsets from the")
    print("predicted A*(ξ) in steps of π/24 ('-' = ξ without a predicted A*)")
    for i, leg in enumerate(pred.legs_cm):
        boundary = pred.boundary(i)
        mine = cells[float(leg)]
        on_cells = np.zeros(pred.p_sr.shape[1:], dtype=bool)
        for j, k in mine:
            on_cells[j, k] = True
        print(f"leg {leg:g} cm ({len(mine)} boundary cells)")
        for scale in SCALES:
            for n in TRIALS:
                p, mixed = predicted(
                    args.cache, models, replace(STANDARD, perturbation_scale=scale, trials=n)
                )
                frac = (p[i] > 0) & (p[i] < 1)
                sub = frac & on_cells
                print(
                    f"  quasi-static ×{scale:g} {n:2d} trials: full grid {frac.sum():2d} "
                    f"[{(frac & mixed[i]).sum():2d}] {_fmt(offsets(frac, boundary)):<28} "
                    f"boundary cells {sub.sum():2d} [{(sub & mixed[i]).sum():2d}]"
                )
        for proto in sim_protos:
            rows = runs[ql.condition(proto) + f"_n{proto.trials}"]
            frac = np.zeros_like(on_cells)
            mixed = np.zeros_like(on_cells)
            for j, k in mine:
                p = ql.p_sr_of(rows, (float(leg), j, k))
                frac[j, k] = 0 < p < 1
                valid = [r.rolls_per_cycle for r in rows[(float(leg), j, k)] if r.valid]
                mixed[j, k] = len(set(valid)) > 1
            print(
                f"  PyBullet     ×{proto.perturbation_scale:g} {proto.trials:2d} trials: boundary "
                f"cells {frac.sum():2d} [{(frac & mixed).sum():2d}] {_fmt(offsets(frac, boundary))}"
            )

    print("quasi-static, boundary cells, 5 trials, one part of the perturbation only:")
    print("fractional [mixed] cells")
    for scale in SCALES:
        parts = split_perturbations(args.cache, models, cells, scale)
        line = []
        for part, by_leg in parts.items():
            for leg, rolls in by_leg.items():
                frac = sum(0 < p_sr(r) < 1 for r in rolls)
                mixed = sum(np.ptp(r) > 0 for r in rolls)
                line.append(f"{part} {leg:g} cm {frac:2d} [{mixed:2d}]")
        print(f"  ×{scale:g}: " + ", ".join(line))

    leg = max(cells)
    print(f"PyBullet, {leg:g} cm boundary cells, 5 trials, ×4, one part only: fractional [mixed]")
    parts = sim_split_perturbations(args.cache, models[leg], leg, cells[leg], 4.0)
    counts = [
        f"{part} {sum(0 < p_sr(r) < 1 for r in rolls):2d} [{sum(np.ptp(r) > 0 for r in rolls):2d}]"
        for part, rolls in parts.items()
    ]
    print("  " + ", ".join(counts))


if __name__ == "__main__":
    main()
