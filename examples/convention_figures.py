"""The two pictures of the README's gait conventions: the phase index of every joint under each
convention, and the t = 0 arch of the rolling gait for each vertical sign, the body inverted.

Run ``python examples/convention_figures.py [OUT_DIR]`` (default ``docs``).
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from reduced import Gait, Morphology, RobotModel
from reduced.gait import phase_indices

AMPLITUDE = math.pi / 12  # [rad] of the arch picture (small: the arch, not a coil)


def phase_figure(model: RobotModel, path: Path) -> None:
    """Phase index i of each joint (head to tail) for the four index conventions."""
    roles = model.roles
    joints = np.arange(1, len(roles) + 1)
    lateral = np.array([r == "lateral" for r in roles])
    fig, axes = plt.subplots(1, 2, figsize=(10.0, 4.0), sharey=True, layout="constrained")
    for ax, index_from in zip(axes, ("head", "tail"), strict=True):
        for phase_index, style in (("role", "-"), ("position", "--")):
            i = phase_indices(roles, index_from, phase_index)
            ax.plot(joints, i, style, color="0.6", lw=1)
            ax.plot(joints[~lateral], i[~lateral], "o", color="tab:blue", ms=7)
            ax.plot(joints[lateral], i[lateral], "s", color="tab:orange", ms=7)
            for j, v in zip(joints, i, strict=True):
                ax.annotate(
                    f"{v:g}",
                    (j, v),
                    textcoords="offset points",
                    xytext=(0, 7),
                    ha="center",
                    fontsize=7,
                )
        ax.set_title(f"index_from = {index_from} (joint 1 = the {index_from} end)", fontsize=10)
        ax.set_xticks(joints, [f"{j}\n{r[0]}" for j, r in zip(joints, roles, strict=True)])
        ax.set_xlabel("joint j of the chain, head → tail (v = vertical, l = lateral)")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("phase index i  (argument 2πξ·i/N)")
    handles = [
        plt.Line2D([], [], color="0.6", ls="-", label="phase_index = role (default)"),
        plt.Line2D([], [], color="0.6", ls="--", label="phase_index = position (j/2)"),
        plt.Line2D([], [], marker="o", color="tab:blue", ls="none", label="vertical joint"),
        plt.Line2D([], [], marker="s", color="tab:orange", ls="none", label="lateral joint"),
    ]
    fig.legend(handles=handles, loc="outside lower center", ncol=4, fontsize=8)
    fig.suptitle("Phase index per joint; a ξ > 0 wave travels towards joint 1", fontsize=11)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def arch_figure(model: RobotModel, path: Path) -> None:
    """Side view of the inverted body at t = 0 of the rolling gait, for each vertical sign."""
    fig, axes = plt.subplots(2, 1, figsize=(9.0, 4.5), sharex=True, layout="constrained")
    flip = np.diag([1.0, -1.0, -1.0])  # inverted: dorsal (z) down, a half turn about x
    for ax, sign in zip(axes, (1, -1), strict=True):
        q = Gait.two_wave(AMPLITUDE, 0.0, vertical_sign=sign).angles_at_phase(0.0, model.roles)[0]
        points = model.body_points(q) @ flip.T
        link = model.point_link
        chord = points[link == model.n_links - 1].mean(axis=0) - points[link == 0].mean(axis=0)
        tilt = math.atan2(chord[2], chord[0])  # turn the head → tail chord level (about y)
        c, s = math.cos(tilt), -math.sin(tilt)
        points = points @ np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])
        points[:, 2] -= points[:, 2].min()  # on the floor
        for k in range(model.n_links):
            mine = points[link == k]
            ax.plot(
                mine[:, 0] * 1000,
                mine[:, 2] * 1000,
                ".",
                ms=2,
                color=plt.cm.viridis(k / (model.n_links - 1)),
            )
        centres = np.array([points[link == k].mean(axis=0) for k in range(model.n_links)])
        ax.plot(centres[:, 0] * 1000, centres[:, 2] * 1000, "k-", lw=1.5)
        ax.axhline(0.0, color="0.4", lw=2)
        middle = centres[model.n_links // 2, 2]
        ends = (centres[0, 2] + centres[-1, 2]) / 2
        bow = (
            "∩: middle lifted, ends on the floor"
            if middle > ends
            else "∪: middle on the floor, ends lifted"
        )
        ax.set_title(f"vertical_sign = {sign:+d}: the arch bows {bow}", fontsize=10)
        ax.set_ylabel("height [mm]")
        ax.set_aspect("equal")
    axes[1].set_xlabel("x along the straight body, head (left) → tail [mm]")
    fig.suptitle(
        "Inverted body (dorsal side down) at t = 0 of the rolling gait, A = π/12, seen from the "
        "side",
        fontsize=10,
    )
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main() -> None:
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "docs")
    out.mkdir(parents=True, exist_ok=True)
    model = RobotModel.from_morphology(Morphology.reference(0.0))
    phase_figure(model, out / "phase_per_joint.png")
    arch_figure(model, out / "vertical_sign.png")
    print(f"wrote {out / 'phase_per_joint.png'}, {out / 'vertical_sign.png'}")


if __name__ == "__main__":
    main()
