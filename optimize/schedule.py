"""What a real robot can play: the optimum as plain data, a servo schedule and two plots.

- ``gait.json``: the optimum (:func:`optimum_record`), SI units, angles in [rad]; its
  ``joint_waves`` (:class:`reduced.joint_waves.JointWaves`), ``leg_cm`` and ``urdf_sha256``
  let ``validate run --gait`` play it on the robot it was made for
  (:data:`reduced.joint_waves.GAIT_FILE` declares what it reads).
- ``schedule.csv``: ``time_s`` then one column per servo, ``<joint name>_deg`` (the URDF
  joint names, head to tail), with the commanded angle in degrees, sampled at ``rate`` [Hz]
  over whole cycles: ready to stream to position-controlled servos.
- ``joint_angles.png`` (angles over time) and ``barrier.png`` (the inverted → upright barrier
  of :func:`landscape.barrier.gait_barriers` over the gait phase).
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from landscape.barrier import gait_barriers
from optimize.optimum import Optimum
from reduced.joint_waves import JointWaves
from reduced.model.robot import RobotModel
from reduced.protocol import roll_states

BARRIER_PHASES = 48  # gait phases of the barrier plot


def righting_phase(opt: Optimum) -> float | None:
    """Gait phase ωt [rad] at which the shown trial first reaches upright, or None."""
    states = roll_states(opt.rollout.gamma)
    upright = np.flatnonzero(states % 2 == 0)
    return float(opt.rollout.phase[upright[0]]) if len(upright) else None


def optimum_record(opt: Optimum, model: RobotModel) -> dict[str, Any]:
    """The optimum as one JSON-ready dictionary (SI units, angles [rad] and [deg])."""
    gait, fam = opt.gait, opt.family
    params = fam.describe(gait.theta)
    xi = params.get("xi", fam.xi)
    limit = opt.torque_limit_Nm
    return {
        "family": fam.name,
        "conventions": {
            "index_from": fam.index_from,
            "phase_index": fam.phase_index,
            "vertical_sign": fam.vertical_sign,
        },
        "A_star_rad": opt.peak_rad,
        "A_star_deg": math.degrees(opt.peak_rad),
        "xi": float(xi),
        "rights_in_rollout": bool(opt.rights_in_rollout),
        "P_sr": opt.verdict.p_sr,
        "trial_seeds": [int(x) for x in opt.verdict.seeds],
        "trial_rolls_per_cycle": opt.verdict.rolls_per_cycle,
        # the same under their names of 0.1.0, kept one release (CHANGELOG)
        "replica_seeds": [int(x) for x in opt.verdict.seeds],
        "replica_rolls_per_cycle": opt.verdict.rolls_per_cycle,
        "rolls_per_cycle": opt.rollout.count.rolls_per_cycle,
        "righting_phase_rad": righting_phase(opt),
        "parameters": params,
        "period_s": gait.period,
        "peak_speed_rad_s": gait.peak_speed(),
        "nlp_A_rad": opt.nlp_peak_rad,
        "nlp_status": opt.nlp.status,
        "nlp_fold_phase_rad": opt.fold_phase_rad if math.isfinite(opt.fold_phase_rad) else None,
        "refine_rounds": opt.refine_rounds,
        "fallback_to_two_wave": opt.fallback,
        "torque_peak_Nm": float(opt.torque_peak_Nm.max()),
        "torque_peak_per_joint_Nm": [float(x) for x in opt.torque_peak_Nm],
        "torque_limit_Nm": None if limit is None else float(limit.max()),
        "torque_binds": opt.torque_binds,
        "torque_within_limit_in_rollout": None if limit is None else opt.torque_held,
        "joint_names": list(model.joint_names),
        "joint_waves": JointWaves.fit(gait, model.roles).to_dict(),
        "leg_cm": model.leg_cm,
        "urdf_sha256": model.urdf_sha256,
        "robot_sha256": model.urdf_sha256,  # its name in 0.2.0, kept one release (CHANGELOG)
        "seconds": opt.seconds,
    }


def write_gait_json(record: dict[str, Any], path: Path) -> None:
    """Write the record as indented JSON."""
    path.write_text(json.dumps(record, indent=2) + "\n")


def write_schedule(opt: Optimum, model: RobotModel, path: Path, rate: float, cycles: int) -> int:
    """Write ``schedule.csv`` (``time_s``, one ``<joint>_deg`` column per servo); returns the
    row count."""
    n = round(rate * opt.gait.period * cycles)
    t = np.arange(n + 1) / rate
    q = np.degrees(opt.gait.angles(t, model.roles))
    with path.open("w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(["time_s", *(f"{name}_deg" for name in model.joint_names)])
        for ti, row in zip(t, q, strict=True):
            writer.writerow([f"{ti:.4f}", *(f"{x:.3f}" for x in row)])
    return len(t)


def plot_joint_angles(opt: Optimum, model: RobotModel, path: Path) -> None:
    """Joint angles [deg] over one period of the optimum."""
    t = np.linspace(0.0, opt.gait.period, 400)
    q = np.degrees(opt.gait.angles(t, model.roles))
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for j, name in enumerate(model.joint_names):
        ax.plot(t, q[:, j], label=name, ls="-" if model.roles[j] == "lateral" else "--")
    ax.set_xlabel("time t [s]")
    ax.set_ylabel("joint angle [deg]")
    ax.set_title(
        f"{opt.family.name} optimum: peak {math.degrees(opt.peak_rad):.1f}° "
        f"(lateral solid, vertical dashed)"
    )
    ax.legend(ncol=5, fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.15))
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_barrier(opt: Optimum, model: RobotModel, path: Path) -> None:
    """The inverted → upright barrier [J] over the gait phase, with the NLP's fold phase."""
    bars = gait_barriers(model, opt.gait, BARRIER_PHASES)
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(np.degrees(bars.phase), 1000 * bars.barrier_J, "o-", ms=3, label="barrier")
    fold = math.degrees(opt.fold_phase_rad)
    if math.isfinite(fold):
        label = f"NLP fold of the inverted rest state ({fold:.0f}°)"
        ax.axvline(fold, color="C3", ls=":", label=label)
    rp = righting_phase(opt)
    if rp is not None:
        ax.axvline(math.degrees(rp) % 360, color="C2", ls="--", label="rollout reaches upright")
    ax.set_xlabel("gait phase ωt [deg]")
    ax.set_ylabel("barrier inverted → upright [mJ]")
    ax.set_title(f"{opt.family.name} optimum: barrier along the gait (exact hull)")
    ax.set_xlim(0, 360)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
