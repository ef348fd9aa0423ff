"""The quasi-static limit: same-class agreement of prediction and PyBullet against the period T.

The quasi-static rollout does not depend on T; the dynamics should approach it as T grows.
The cells studied are the *boundary cells*: per leg and ξ, the cells within one grid step in A
of the predicted A*(ξ), plus every cell where the predicted diagram and the simulated one at
T = 4 s disagree (both read from the diagram.csv files given on the command line; copies of
a full ``landscape diagram`` and ``validate sweep``). Those cells are simulated at T = 2, 8
and 16 s (5 trials, MISSION's perturbations) while T = 4 s uses the given sweep's trials of
those cells (copied into the cache); agreement = fraction of the cells in the same class
(P_sr ≥ SUCCESS_P_SR) as the prediction, per T and leg.

Trials are journaled under ``CACHE/sim/<condition>/trials.csv`` (validation.store.Journal),
so a rerun only prints. ``benchmarks/transition.py`` reuses :func:`boundary_cells` and
:func:`simulate` (loaded from this file).

Run: ``python benchmarks/quasistatic_limit.py [--cache /tmp/selfright-study-r2]
[--predicted PRED/diagram.csv] [--simulated SIM/diagram.csv] [--workers 2]``.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

from reduced.diagram.table import Diagram
from reduced.model.morphology import Morphology
from reduced.model.robot import RobotModel
from reduced.protocol import FULL_GRID, STANDARD, SUCCESS_P_SR, Cell, Grid, Protocol
from reduced.run.engine import LocalEngine
from validation.sim import REVISION
from validation.store import Journal, TrialRow, cell_p_sr, read_rows, trial_key
from validation.trial_jobs import cell_jobs, failed_row, run_job

PERIODS = (2.0, 4.0, 8.0, 16.0)  # [s]
CACHE = Path(f"/tmp/selfright-study-r{REVISION}")  # a new simulation, a new cache
PREDICTED = Path("/tmp/pred_full")  # a landscape diagram --out folder (read only)
SIMULATED = Path("/tmp/sim_full")  # a validate sweep --out folder at T = 4 s (read only)
STEP = math.pi / 24  # [rad] grid step in A
SLIDING_SPEED = 0.01  # [m/s] a floor contact point moving faster than this slides


def angle(a: float) -> str:
    """An amplitude in units of the grid step, e.g. ``7π/24``."""
    return f"{round(a / STEP)}π/24"


def robots(legs: np.ndarray) -> dict[float, RobotModel]:
    """The reference robot at each leg length [cm]."""
    ref = Morphology.reference()
    return {float(leg): RobotModel.from_morphology(ref.with_leg_length(leg / 100)) for leg in legs}


def near_boundary(pred: Diagram, i: int) -> set[tuple[int, int]]:
    """(amplitude index, ξ index) within one grid step in A of leg ``i``'s predicted A*(ξ)."""
    nA = len(pred.amplitudes)
    return {
        (j, k)
        for k, b in enumerate(pred.boundary(i))
        if b is not None
        for j in (b - 1, b, b + 1)
        if 0 <= j < nA
    }


def boundary_cells(pred: Diagram, sim: Diagram) -> dict[float, list[tuple[int, int]]]:
    """Per leg, the (amplitude index, ξ index) of the boundary cells (module docstring)."""
    out = {}
    for i, leg in enumerate(pred.legs_cm):
        differ = (pred.p_sr[i] >= SUCCESS_P_SR) != (sim.p_sr[i] >= SUCCESS_P_SR)
        out[float(leg)] = sorted(near_boundary(pred, i) | {tuple(c) for c in np.argwhere(differ)})
    return out


def condition(proto: Protocol) -> str:
    """The cache folder name of a protocol's runs."""
    return f"T{proto.period:g}_scale{proto.perturbation_scale:g}"


def simulate(
    cache: Path,
    models: dict[float, RobotModel],
    grid: Grid,
    cells: dict[float, list[tuple[int, int]]],
    protocols: list[Protocol],
    workers: int,
) -> dict[str, dict[tuple[float, int, int], list[TrialRow]]]:
    """Rows of every protocol's trials of the cells, run now where the journals lack them.

    Returns:
        Per :func:`condition` name, the rows (trial order) of each (leg, A index, ξ index).
    """
    journals = {}
    todo = []
    for proto in protocols:
        folder = cache / "sim" / condition(proto)
        folder.mkdir(parents=True, exist_ok=True)
        journal = journals.setdefault(condition(proto), Journal(folder / "trials.csv"))
        for leg, mine in cells.items():
            for j, k in mine:
                cell = Cell.two_wave(leg, grid.amplitudes[j], grid.xis[k])
                for job in cell_jobs(models[leg], cell, proto):
                    key = trial_key(job.leg_cm, job.A_lat, job.xi, job.trial, job.seed)
                    if key not in journal.done:
                        todo.append(job)
    if todo:
        print(f"running {len(todo)} trials on {workers} workers", file=sys.stderr)
        with LocalEngine(workers) as engine:
            for n, out in enumerate(engine.outcomes(run_job, todo), start=1):
                job = out.job
                row = out.result if out.ok else failed_row(job, out.error)
                name = f"T{job.period:g}_scale{job.perturbation_scale:g}"
                journals[name].append(row)
                if n % 50 == 0:
                    print(f"  {n}/{len(todo)}", file=sys.stderr)
    result = {}
    for proto in protocols:
        rows = journals[condition(proto)].rows
        by_cell: dict[tuple[float, int, int], list[TrialRow]] = {}
        index_a = {round(a, 9): j for j, a in enumerate(grid.amplitudes)}
        index_x = {round(x, 9): k for k, x in enumerate(grid.xis)}
        for r in sorted(rows, key=lambda r: r.trial):
            if r.trial < proto.trials:
                key = (r.leg_cm, index_a[round(r.A_rad, 9)], index_x[round(r.xi, 9)])
                by_cell.setdefault(key, []).append(r)
        result[condition(proto) + f"_n{proto.trials}"] = by_cell
    return result


def adopt(cache: Path, trials_csv: Path, cells: dict[float, list[tuple[int, int]]]) -> int:
    """Copy the given T = 4 s sweep's trials of the cells into the cache (they need no rerun).

    Returns:
        The number of rows copied.
    """
    if not trials_csv.exists():
        return 0
    wanted = {
        (leg, round(FULL_GRID.amplitudes[j], 9), round(FULL_GRID.xis[k], 9))
        for leg, mine in cells.items()
        for j, k in mine
    }
    folder = cache / "sim" / condition(STANDARD)
    folder.mkdir(parents=True, exist_ok=True)
    journal = Journal(folder / "trials.csv")
    rows = [
        r for r in read_rows(trials_csv) if (r.leg_cm, round(r.A_rad, 9), round(r.xi, 9)) in wanted
    ]
    return sum(journal.append(r) for r in rows)


def trials_csv(simulated: Path) -> Path:
    """The journal (trials.csv) of a sweep given by its folder or its diagram.csv."""
    return (simulated if simulated.is_dir() else simulated.parent) / "trials.csv"


def p_sr_of(rows: dict[tuple[float, int, int], list[TrialRow]], key: tuple) -> float:
    """P_sr of one cell's rows (NaN when absent)."""
    return cell_p_sr(rows[key]) if key in rows else math.nan


class ContactObserver:
    """Contacts of a running PyBullet trial (``Simulator.trial(observer=…)``), every few steps.

    Per sample: self-contact points, floor contact points, and the largest tangential
    (sliding) speed of a floor contact point [m/s].
    """

    def __init__(self, every: int = 8) -> None:
        self.every = every
        self.t: list[float] = []
        self.self_points: list[int] = []
        self.floor_points: list[int] = []
        self.slip: list[float] = []

    def __call__(self, sim: object, t: float) -> None:
        """Record the contacts at time ``t`` [s]."""
        p, cid, body = sim.p, sim.client, sim.body
        own = p.getContactPoints(bodyA=body, bodyB=body, physicsClientId=cid)
        floor = p.getContactPoints(bodyA=body, bodyB=sim.floor, physicsClientId=cid)
        links = sorted({c[3] for c in floor})
        speeds = {}
        for link in links:
            if link == -1:
                v, w = p.getBaseVelocity(body, physicsClientId=cid)
                com = p.getBasePositionAndOrientation(body, physicsClientId=cid)[0]
            else:
                s = p.getLinkState(body, link, computeLinkVelocity=1, physicsClientId=cid)
                com, v, w = s[0], s[6], s[7]
            speeds[link] = (np.array(com), np.array(v), np.array(w))
        slip = 0.0
        for c in floor:
            com, v, w = speeds[c[3]]
            u = v + np.cross(w, np.array(c[5]) - com)  # velocity of the contact point
            slip = max(slip, float(np.hypot(u[0], u[1])))
        self.t.append(float(t))
        self.self_points.append(len(own))
        self.floor_points.append(len(floor))
        self.slip.append(slip)


def inspect(model: RobotModel, cell: Cell, proto: Protocol) -> dict[str, float]:
    """Trial 0 of a cell with its contacts: γ range, self-contact and sliding figures."""
    from validation.sim import Simulator

    obs = ContactObserver()
    with Simulator(model) as sim:
        trial = sim.trial(
            proto.gait(cell), proto.perturbations(cell)[0], proto.cycles, observer=obs
        )
    slip = np.array(obs.slip)
    return {
        "rolls_per_cycle": trial.rolls_per_cycle,
        "gamma_end": float(trial.gamma[-1]) if trial.valid else math.nan,
        "self_contact_fraction": float(np.mean(np.array(obs.self_points) > 0)),
        "slip_median": float(np.median(slip)),
        "slip_p90": float(np.percentile(slip, 90)),
        "sliding_fraction": float(np.mean(slip > SLIDING_SPEED)),
        "tracking_error": trial.tracking_error,
    }


def inspected(
    cache: Path, models: dict[float, RobotModel], keys: list[tuple[float, int, int]], T: float
) -> dict[str, dict[str, float]]:
    """:func:`inspect` of trial 0 of each (leg, A index, ξ index) at period T [s], with the
    quasi-static trial 0's rolls per cycle (cached in ``CACHE/inspect_T<T>.json``)."""
    from landscape.rollout import rollout

    path = cache / f"inspect_T{T:g}.json"
    cache.mkdir(parents=True, exist_ok=True)
    done = json.loads(path.read_text()) if path.exists() else {}
    proto = replace(STANDARD, period=T)
    for leg, j, k in keys:
        name = f"{leg:g} cm, A={angle(FULL_GRID.amplitudes[j])}, ξ={FULL_GRID.xis[k]:.1f}"
        if name not in done:
            cell = Cell.two_wave(leg, FULL_GRID.amplitudes[j], FULL_GRID.xis[k])
            done[name] = inspect(models[leg], cell, proto)
            run = rollout(models[leg], proto.gait(cell), proto.cycles, proto.perturbations(cell)[0])
            done[name]["qs_rolls_per_cycle"] = run.count.rolls_per_cycle
            path.write_text(json.dumps(done, indent=1))
    return done


def load(args: argparse.Namespace) -> tuple[Diagram, Diagram, dict]:
    """The predicted and simulated diagrams (on MISSION's full grid) and their boundary cells."""
    pred, sim = Diagram.read_csv(args.predicted), Diagram.read_csv(args.simulated)
    for d in (pred, sim):
        # the files hold A and ξ rounded: run the grid's exact values (the trials' seeds agree)
        if not (
            np.allclose(d.amplitudes, FULL_GRID.amplitudes, atol=1e-9)
            and np.allclose(d.xis, FULL_GRID.xis, atol=1e-9)
        ):
            raise SystemExit("the diagrams must be on the full grid (landscape diagram defaults)")
    return pred, sim, boundary_cells(pred, sim)


def parser(doc: str) -> argparse.ArgumentParser:
    """The command line both studies take."""
    ap = argparse.ArgumentParser(description=doc.splitlines()[0])
    ap.add_argument("--cache", type=Path, default=CACHE, help="folder of the cached trials")
    ap.add_argument(
        "--predicted", type=Path, default=PREDICTED, help="predicted diagram (folder or csv)"
    )
    ap.add_argument(
        "--simulated", type=Path, default=SIMULATED, help="simulated one, T = 4 s (folder or csv)"
    )
    ap.add_argument("--workers", type=int, default=2, help="worker processes")
    return ap


def main() -> None:
    """Print agreement per period and leg, and the cells that still disagree at the longest."""
    args = parser(__doc__).parse_args()
    pred, _, cells = load(args)
    models = robots(pred.legs_cm)
    adopt(args.cache, trials_csv(args.simulated), cells)
    protos = [replace(STANDARD, period=T) for T in PERIODS]
    runs = simulate(args.cache, models, FULL_GRID, cells, protos, args.workers)
    names = [condition(p) + f"_n{p.trials}" for p in protos]
    print(f"boundary cells: {', '.join(f'{leg:g} cm {len(c)}' for leg, c in cells.items())}")
    print("same-class agreement with the prediction: all boundary cells | the ±1-step ones")
    print("leg [cm]  " + "  ".join(f"   T={T:>4g} s  " for T in PERIODS))
    for leg, mine in cells.items():
        i = pred.index(leg)
        near = near_boundary(pred, i)
        line = []
        for name in names:
            same = {
                (j, k): (pred.p_sr[i, j, k] >= SUCCESS_P_SR)
                == (p_sr_of(runs[name], (leg, j, k)) >= SUCCESS_P_SR)
                for j, k in mine
            }
            close = [v for c, v in same.items() if c in near]
            line.append(f"{np.mean(list(same.values())):5.2f} | {np.mean(close):4.2f}   ")
        print(f"{leg:8g}  " + "".join(line) + f"(cells {len(mine)} | {len(near)})")
    print("(T = 4 s: the given sweep's trials of these cells, copied into the cache)")
    print("cell-by-cell P_sr (pred | T = 2, 4, 8, 16 s); * = class differs from prediction")
    for leg, mine in cells.items():
        i = pred.index(leg)
        for j, k in mine:
            p = pred.p_sr[i, j, k]
            vals = [p_sr_of(runs[n], (leg, j, k)) for n in names]
            marks = "".join(
                f" {v:4.2f}{'*' if (v >= SUCCESS_P_SR) != (p >= SUCCESS_P_SR) else ' '}"
                for v in vals
            )
            print(
                f"  {leg:4g} cm A={angle(pred.amplitudes[j]):>7} ξ={pred.xis[k]:.1f}: "
                f"{p:4.2f} |{marks}"
            )
    longest = names[-1]
    stuck = [
        (leg, j, k)
        for leg, mine in cells.items()
        for j, k in mine
        if (pred.p_sr[pred.index(leg), j, k] >= SUCCESS_P_SR)
        != (p_sr_of(runs[longest], (leg, j, k)) >= SUCCESS_P_SR)
    ]
    print(f"trial 0 of the cells that disagree at T = {PERIODS[-1]:g} s, with its contacts")
    print(f"(sliding: a floor contact point faster than {SLIDING_SPEED:g} m/s)")
    for name, r in inspected(args.cache, models, stuck, PERIODS[-1]).items():
        print(
            f"  {name}: rolls/cycle sim {r['rolls_per_cycle']:+.2f}, quasi-static "
            f"{r['qs_rolls_per_cycle']:+.2f}; self-contact in {r['self_contact_fraction']:.0%} "
            f"of samples; sliding in {r['sliding_fraction']:.0%}, median slip "
            f"{100 * r['slip_median']:.1f} cm/s; tracking {r['tracking_error']:.3f} rad"
        )


if __name__ == "__main__":
    main()
