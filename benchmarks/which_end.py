"""Which end starts rolling: the first link to turn π/2, per gait convention, both sides.

For the 11 cm robot at A = π/4, ξ = 0.6, one trial (trial 0 of the cell: its seeded
perturbation) per gait convention (index_from × phase_index × vertical_sign = 8) in PyBullet
and in the quasi-static rollout. The per-link roll γ_k(t) (:func:`reduced.model.roll.link_rolls`:
each link's dorsal axis about the body axis, in the body roll's frame) is read in PyBullet
from the link frames every few steps by an observer of :meth:`validation.sim.Simulator.trial`,
and in the rollout from the model's forward kinematics at each sample's shape and
orientation. The first link to pass π/2 (|γ_k − γ_k(0)| ≥ π/2,
:func:`reduced.model.roll.first_turned`; γ_k(0) = the settled inverted start) is printed with its
time, and the end it belongs to (head = link 0, tail = link 9). ``--plot PNG`` draws γ_k(t) − γ_k(0)
of the default convention and of (head, position, −1) on both sides. Where no link reaches π/2 the
link with the largest turn in the first cycle is printed too (the end that leads the rocking).

Results are cached in ``CACHE/which_end.npz``.

Run: ``python benchmarks/which_end.py [--cache /tmp/selfright-study-r2]
[--plot docs/which_end.png]``.
"""

from __future__ import annotations

import argparse
import itertools
import math
from dataclasses import replace
from pathlib import Path

import numpy as np

from landscape.rollout import rollout
from reduced.model.morphology import Morphology
from reduced.model.robot import RobotModel
from reduced.model.roll import first_turned, link_rolls, rotation_from_up
from reduced.protocol import STANDARD, Cell, Protocol
from validation.sim import REVISION, Simulator

LEG_CM = 11.0  # [cm]
AMPLITUDE = math.pi / 4  # [rad]
XI = 0.6
TURN = math.pi / 2  # [rad] a link has turned when its roll moved this far
CONVENTIONS = list(itertools.product(("head", "tail"), ("role", "position"), (1, -1)))
PLOTTED = (("head", "role", 1), ("head", "position", -1))
CACHE = Path(f"/tmp/selfright-study-r{REVISION}")  # a new simulation, a new cache


class FrameObserver:
    """Samples the link frames of a running PyBullet trial (``Simulator.trial(observer=…)``).

    Attributes:
        every: Physics steps between samples.
    """

    def __init__(self, every: int = 4) -> None:
        self.every = every
        self.t: list[float] = []
        self.R: list[np.ndarray] = []
        self.o: list[np.ndarray] = []

    def __call__(self, sim: Simulator, t: float) -> None:
        """Record the link rotations and origins at time ``t`` [s]."""
        R, o, _ = sim.state.frames()
        self.t.append(float(t))
        self.R.append(R)
        self.o.append(o)

    def link_rolls(self) -> tuple[np.ndarray, np.ndarray]:
        """Sample times (S,) [s] and per-link roll (S, K) [rad]."""
        o = np.array(self.o)
        return np.array(self.t), link_rolls(np.array(self.R), o[:, 0], o[:, -1])


def rollout_link_rolls(
    model: RobotModel, proto: Protocol, cell: Cell
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Times (S,) [s], per-link roll (S, K) [rad] and rolls per cycle of the cell's
    quasi-static trial 0."""
    gait, pert = proto.gait(cell), proto.perturbations(cell)[0]
    run = rollout(model, gait, proto.cycles, pert)
    R, p = model.link_placements_batch(
        gait.angles_at_phase(run.phase + pert.phase_offset, model.roles)
    )
    turn = rotation_from_up(run.up)  # world ← head at each sample
    world = turn[:, None] @ R
    ends = np.einsum("sij,skj->ski", turn, p[:, [0, -1]])
    rolls = np.array(run.count.rolls_per_cycle)
    return run.t, link_rolls(world, ends[:, 0], ends[:, 1]), rolls


def measure(cache: Path) -> dict[str, np.ndarray]:
    """Per convention, both sides' (t, γ_k) series (cached)."""
    path = cache / "which_end.npz"
    if path.exists():
        return dict(np.load(path))
    model = RobotModel.from_morphology(Morphology.reference().with_leg_length(LEG_CM / 100))
    cell = Cell.two_wave(LEG_CM, AMPLITUDE, XI)
    out = {}
    with Simulator(model) as sim:
        for conv in CONVENTIONS:
            proto = replace(
                STANDARD, index_from=conv[0], phase_index=conv[1], vertical_sign=conv[2]
            )
            obs = FrameObserver()
            trial = sim.trial(
                proto.gait(cell), proto.perturbations(cell)[0], proto.cycles, observer=obs
            )
            name = "_".join(map(str, conv))
            out[f"sim_t_{name}"], out[f"sim_links_{name}"] = obs.link_rolls()
            out[f"sim_rolls_{name}"] = np.array(trial.rolls_per_cycle)
            t, links, rolls = rollout_link_rolls(model, proto, cell)
            out[f"qs_t_{name}"], out[f"qs_links_{name}"], out[f"qs_rolls_{name}"] = t, links, rolls
    cache.mkdir(parents=True, exist_ok=True)
    np.savez(path, **out)
    return out


def _end(link: int, n_links: int) -> str:
    return "head" if link < n_links / 2 else "tail"


def first(t: np.ndarray, links: np.ndarray) -> str:
    """'link k (end) at t s' of the first link past TURN, or 'none'."""
    hit = first_turned(links, TURN)
    if hit is None:
        return "none"
    k, s = hit
    return f"link {k} ({_end(k, links.shape[1])}) at {t[s]:5.2f} s"


def leading(t: np.ndarray, links: np.ndarray, period: float) -> str:
    """'link k ±x.xx' of the largest |γ_k − γ_k(0)| in the first cycle [rad]."""
    turn = (links - links[0])[t <= period]
    s, k = np.unravel_index(np.argmax(np.abs(turn)), turn.shape)
    return f"{k} {turn[s, k]:+.2f}"


def plot(data: dict[str, np.ndarray], path: Path) -> None:
    """γ_k(t) − γ_k(0) of the PLOTTED conventions on both sides, links coloured head → tail."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(10, 6.5), sharex=True, sharey=True)
    for row, conv in zip(axes, PLOTTED, strict=True):
        name = "_".join(map(str, conv))
        for ax, side, title in zip(row, ("sim", "qs"), ("PyBullet", "quasi-static"), strict=True):
            t, links = data[f"{side}_t_{name}"], data[f"{side}_links_{name}"]
            turn = links - links[0]
            colours = plt.cm.viridis(np.linspace(0, 1, links.shape[1]))
            for k in range(links.shape[1]):
                ax.plot(t, turn[:, k], color=colours[k], lw=1.2, label=f"link {k}")
            for sign in (1, -1):
                ax.axhline(sign * TURN, color="0.5", ls="--", lw=0.8)
            ax.set_title(
                f"{title}: index_from={conv[0]}, phase_index={conv[1]}, s={conv[2]:+d}", fontsize=9
            )
            ax.grid(alpha=0.3)
    for ax in axes[:, 0]:
        ax.set_ylabel("γ_k(t) − γ_k(0) [rad]")
    for ax in axes[1]:
        ax.set_xlabel("t [s]")
    axes[0, 1].legend(fontsize=7, ncol=2, loc="best")
    fig.suptitle(f"Per-link roll, legs {LEG_CM:g} cm, A = π/4, ξ = {XI} (head = link 0)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main() -> None:
    """Print, per convention, the first link to turn π/2 on both sides."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cache", type=Path, default=CACHE, help="folder of the cached series")
    ap.add_argument("--plot", type=Path, help="PNG of γ_k(t) for two conventions")
    args = ap.parse_args()
    data = measure(args.cache)
    print(f"legs {LEG_CM:g} cm, A = π/4, ξ = {XI}, trial 0; first link with |γ_k − γ_k(0)| ≥ π/2")
    print("(lead: the link with the largest turn in cycle 1 and that turn [rad])")
    print(
        f"{'index_from':>10} {'phase_index':>11} {'s':>3} | {'PyBullet':<26} {'lead':>8} | "
        f"{'quasi-static':<26} {'lead':>8} | same | rolls/cycle sim, qs"
    )
    for conv in CONVENTIONS:
        name = "_".join(map(str, conv))
        sim = first(data[f"sim_t_{name}"], data[f"sim_links_{name}"])
        qs = first(data[f"qs_t_{name}"], data[f"qs_links_{name}"])
        same = sim.split(" (")[0] == qs.split(" (")[0]
        end_same = sim.split("(")[-1][:4] == qs.split("(")[-1][:4]
        rolls = float(data[f"sim_rolls_{name}"])
        lead_sim = leading(data[f"sim_t_{name}"], data[f"sim_links_{name}"], STANDARD.period)
        lead_qs = leading(data[f"qs_t_{name}"], data[f"qs_links_{name}"], STANDARD.period)
        print(
            f"{conv[0]:>10} {conv[1]:>11} {conv[2]:+3d} | {sim:<26} {lead_sim:>8} | "
            f"{qs:<26} {lead_qs:>8} | "
            f"{'link' if same else ('end' if end_same else 'no'):>4} | {rolls:+.2f}, "
            f"{float(data[f'qs_rolls_{name}']):+.2f}"
        )
    if args.plot:
        plot(data, args.plot)
        print(f"plot: {args.plot}")


if __name__ == "__main__":
    main()
