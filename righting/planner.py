r"""The planner: a righting plan from the toolkit's predictions, made offline (a few seconds).

**Predictions read** (nothing re-derived): the predicted behaviour diagram with its trial
measures (:func:`landscape.diagram.predict_diagram` with ``efficiency``: P_sr, and per cell
the medians of the predicted time to right, servo work and peak holding torque of
:mod:`landscape.efficiency`, whose torques are :mod:`landscape.statics`' rest torques) over a
small grid of candidate gaits (:data:`PLAN_AMPLITUDES` × :data:`PLAN_XIS`), and the same for
the one-shot strategy (half a cycle of ξ = 0; a trial succeeds when it rights once in it, as
in :func:`landscape.diagram.one_shot_minimal_amplitude`). A*(ξ) is the diagram's minimal
righting amplitude (:meth:`reduced.diagram.table.Diagram.minimal_amplitudes`). Every prediction is
made for the start the controller meets: the protocol's ``straight`` start (the body at rest
straight, then moved into the gait's first posture at the servos' speed, as the controller's
blend does), inverted with the protocol's perturbations, and — :func:`side_times` — the same
trials rolled onto a side (γ = π ± π/2).

**Candidates.** Per ξ (and for the one-shot) the planned amplitude is the smallest grid
amplitude A ≥ A*(ξ) + :data:`MARGIN_RAD` at which every predicted trial rights (P_sr = 1)
from inverted and from a side, and the predicted peak torque is at most
:data:`TORQUE_FRACTION` of the servos' stall torque; when none is that far above A*, the
largest such amplitude. A ξ with no such amplitude is no candidate.

**Choice rule** (the first attempt): the candidate whose slower start (inverted or side) has
the shortest predicted time to right, ties to the lower predicted work. So one-shot is chosen
when curling once is predicted to be quicker, from where the robot will lie, than a travelling
wave at its own safe amplitude; sequential (or rolling) otherwise. Its roll direction is
chosen on the robot from the measured γ (the short way back from a side; the planned
direction when inverted) and its start phase from the measured posture and the predicted
time to right from each of :data:`START_PHASES` (:mod:`righting.controller`).

**Escalation ladder** (attempts 2…): the same ξ at the next amplitude ≥ A + MARGIN_RAD with
P_sr = 1 (larger amplitude), the best candidate at another ξ, the other strategy (one-shot ↔
the best travelling or rolling wave), and the first attempt in the other roll direction.
Each attempt's deadline is its strategy's span (T/2 one-shot, T otherwise) plus twice its
predicted time to right; it is given up earlier when a whole period passes without |γ|
getting :data:`PROGRESS_RAD` nearer upright.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from landscape.diagram import predict_diagram
from landscape.efficiency import trial_measures
from landscape.rollout import rollouts
from reduced.diagram.table import first_righting
from reduced.errors import InvalidValue
from reduced.gait import phase_indices
from reduced.model.robot import RobotModel
from reduced.protocol import STANDARD, Grid, Protocol
from reduced.run.files import json_safe
from righting.plan import PLAN_VERSION, Attempt, Detection, Plan, PlanRobot

PLAN_AMPLITUDES = tuple(math.pi / 24 * k for k in range(2, 13))  # [rad] π/12 … π/2
PLAN_XIS = (0.0, 0.2, 0.4, 0.6, 0.8)
MARGIN_RAD = math.pi / 12  # [rad] above A*(ξ): two grid steps of the behaviour diagram
TORQUE_FRACTION = 0.8  # of stall torque, the most a planned gait may need (predicted)
PROGRESS_RAD = math.pi / 8  # [rad] improvement of |γ| that counts as progress
TICK_S = 1.0 / 80.0  # [s] nominal servo rate of the controller (80 Hz)
SPEED_FRACTION = 0.9  # of each servo's no-load speed, the most a command asks
NEUTRAL_SPEED_FRACTION = 0.2  # of that, the return to neutral (unbending slowly)
FULL = 1.0 - 1e-9  # P_sr at which every predicted trial rights
START_PHASES = tuple(math.pi / 4 * k for k in range(8))  # [rad] start phases ψ0 predicted


def plan_robot(model: RobotModel, protocol: Protocol) -> PlanRobot:
    """The controller's kinematics and limits exported from ``model`` (dorsal axis: link z)."""
    rots, trans, axes = model.joint_frames
    return PlanRobot(
        joint_names=tuple(model.joint_names),
        roles=tuple(model.roles),
        joint_rotations=np.asarray(rots, dtype=float),
        joint_translations=np.asarray(trans, dtype=float),
        joint_axes=np.asarray(axes, dtype=float),
        dorsal_axes=np.tile([0.0, 0.0, 1.0], (model.n_links, 1)),
        head_link=0,
        tail_link=model.n_links - 1,
        joint_lower=np.asarray(model.joint_lower, dtype=float),
        joint_upper=np.asarray(model.joint_upper, dtype=float),
        velocity_limit=np.asarray(model.velocity_limit, dtype=float),
        effort_limit=np.asarray(model.effort_limit, dtype=float),
        phase_index=phase_indices(model.roles, protocol.index_from, protocol.phase_index),
        vertical_sign=protocol.vertical_sign,
        n_lateral=sum(r == "lateral" for r in model.roles),
    )


class _Predicted:
    """One strategy's predicted cells (amplitudes × ξ): P_sr, measures, rolls, what is usable."""

    def __init__(
        self, strategy: str, diagram: object, torque_cap: float, once: bool, sides: np.ndarray
    ) -> None:
        self.strategy = strategy
        self.amps, self.xis = diagram.amplitudes, diagram.xis
        self.rolls = diagram.rolls[0]
        p = np.mean(self.rolls != 0, axis=-1) if once else diagram.p_sr[0]
        self.measures = {"P_sr": p} | {k: v[0] for k, v in diagram.measures.items()}
        self.measures["side_time_to_right_s"] = sides
        self.ok = (p >= FULL) & (self.measures["peak_torque_Nm"] <= torque_cap)
        self.ok &= np.isfinite(sides)
        self.a_star = first_righting(p, self.amps)

    def name(self, k: int) -> str:
        """The strategy's name in column k (ξ = 0 travelling waves are the rolling gait)."""
        if self.strategy == "one-shot":
            return "one-shot"
        return "rolling" if self.xis[k] == 0 else "sequential"

    def record(self, i: int | None, k: int) -> dict:
        """The candidate record of amplitude index ``i`` (None: no usable one) at ξ index k."""
        record = {
            "strategy": self.name(k),
            "xi": float(self.xis[k]),
            "A_star_rad": json_safe(self.a_star[k]),
            "source": (self, k),
            "index": i,
        }
        if i is not None:
            sign = np.sign(np.median(self.rolls[i, k]))
            record.update(
                A_rad=float(self.amps[i]),
                P_sr=float(self.measures["P_sr"][i, k]),
                time_to_right_s=json_safe(self.measures["time_to_right_s"][i, k]),
                work_J=json_safe(self.measures["work_J"][i, k]),
                peak_torque_Nm=json_safe(self.measures["peak_torque_Nm"][i, k]),
                side_time_to_right_s=json_safe(self.measures["side_time_to_right_s"][i, k]),
                roll_sign=int(sign) if sign != 0 else 1,
            )
        return record

    def above(self, k: int, amplitude: float) -> int | None:
        """The smallest usable amplitude index ≥ ``amplitude`` + MARGIN_RAD at ξ index k, else
        the largest usable one above ``amplitude`` (None when there is none)."""
        good = np.flatnonzero(self.ok[:, k] & (self.amps > amplitude + 1e-9))
        far = good[self.amps[good] >= amplitude + MARGIN_RAD - 1e-9]
        return int(far[0]) if len(far) else (int(good[-1]) if len(good) else None)

    def candidates(self) -> list[dict]:
        """Per ξ the candidate at A*(ξ) + margin (module docstring)."""
        out = []
        for k in range(len(self.xis)):
            finite = math.isfinite(self.a_star[k])
            out.append(self.record(self.above(k, self.a_star[k] - 1e-6) if finite else None, k))
        return out


def side_times(model: RobotModel, leg: float, grid: Grid, protocol: Protocol) -> np.ndarray:
    """Per cell (A, ξ) of ``grid``, the median predicted time to right [s] from a side: the
    protocol's perturbed trials rolled by ±π/2 from inverted (γ = π ± π/2), the gait played
    forward, the quicker side. The controller rolls the short way from either side by playing
    the gait backwards, the mirror image of forward play from the other side, so the quicker
    side is the one it meets. NaN where no side has every trial right (at least once: the
    controller stops at the first righting)."""
    cells = grid.cells(leg)
    gaits = [protocol.gait(cell) for cell in cells]
    best = np.full(len(cells), math.inf)
    for side in (math.pi / 2, -math.pi / 2):
        perts = [
            [replace(p, roll_offset=p.roll_offset + side) for p in protocol.perturbations(cell)]
            for cell in cells
        ]
        runs = rollouts(
            model,
            gaits,
            perts,
            protocol.cycles,
            start=protocol.start,
            start_phase=protocol.start_phase,
        )
        for c, (gait, ps, rs) in enumerate(zip(gaits, perts, runs, strict=True)):
            if all(r.count.rightings != 0 for r in rs):
                times = [
                    trial_measures(model, gait, r, p)["time_to_right_s"]
                    for r, p in zip(rs, ps, strict=True)
                ]
                best[c] = min(best[c], float(np.median(times)))
    return np.where(np.isfinite(best), best, np.nan).reshape(grid.shape)


def _phase_times(
    model: RobotModel, leg: float, c: dict, protocol: Protocol
) -> tuple[tuple[float, ...], tuple[float | None, ...]]:
    """Start phases of candidate ``c`` and the median predicted time to right from each [s]
    (None where not every predicted trial from it rights); the one-shot starts at ψ = 0."""
    one_shot = c["strategy"] == "one-shot"
    phases = (0.0,) if one_shot else START_PHASES
    grid = Grid((c["A_rad"],), (c["xi"],))
    times: list[float | None] = []
    for phase in phases:
        proto = replace(protocol, start_phase=phase, cycles=0.5 if one_shot else protocol.cycles)
        d = predict_diagram([(leg, model)], grid, proto, efficiency=True)
        rights = np.all(d.rolls[0, 0, 0] != 0) if one_shot else d.p_sr[0, 0, 0] >= FULL
        ttr = float(d.measures["time_to_right_s"][0, 0, 0])
        times.append(ttr if rights and math.isfinite(ttr) else None)
    return phases, tuple(times)


def _attempt(
    c: dict, phase_times: tuple, period: float, reason: str, direction: str = "auto"
) -> Attempt:
    """The :class:`Attempt` of candidate record ``c`` with its start phases and times."""
    ttr = c["time_to_right_s"]
    span = period / 2 if c["strategy"] == "one-shot" else period
    predicted = {
        k: c[k] for k in ("P_sr", "time_to_right_s", "work_J", "peak_torque_Nm", "A_star_rad")
    }
    return Attempt(
        strategy=c["strategy"],
        A_lat=c["A_rad"],
        A_vert=c["A_rad"],
        xi=c["xi"],
        period_s=period,
        start_phases_rad=phase_times[0],
        phase_times_s=phase_times[1],
        roll_sign=c["roll_sign"],
        direction=direction,
        deadline_s=span + 2.0 * (ttr if ttr is not None else period),
        stall_s=period,
        predicted=predicted,
        reason=reason,
    )


def build_plan(
    model: RobotModel, leg_cm: float | None = None, protocol: Protocol = STANDARD
) -> Plan:
    """The righting plan of ``model`` (module docstring for the rule).

    Args:
        model: The robot.
        leg_cm: Leg label [cm] for the predicted trials' seeds (default: the model's).
        protocol: Trials, seed, perturbations, period and gait conventions of the predictions.

    Raises:
        InvalidValue: When no candidate gait is predicted to right the robot.
    """
    leg = model.leg_cm if leg_cm is None else float(leg_cm)
    protocol = replace(protocol, start="straight")  # the controller blends from where it lies
    reach = min(float(np.min(-model.joint_lower)), float(np.min(model.joint_upper)))
    amps = np.array([a for a in PLAN_AMPLITUDES if a <= reach + 1e-12])
    torque_cap = TORQUE_FRACTION * float(np.min(model.effort_limit))
    tables = []
    for strategy, proto, xis in (
        ("wave", protocol, PLAN_XIS),
        ("one-shot", replace(protocol, cycles=0.5), (0.0,)),
    ):
        grid = Grid(tuple(amps), xis)
        d = predict_diagram([(leg, model)], grid, proto, efficiency=True)
        sides = side_times(model, leg, grid, proto)
        tables += _Predicted(strategy, d, torque_cap, strategy == "one-shot", sides).candidates()
    usable = [c for c in tables if c["index"] is not None]
    if not usable:
        raise InvalidValue("robot", f"leg {leg:g} cm", "no candidate gait is predicted to right it")

    def key(c: dict) -> tuple[float, float]:  # the slower of inverted and side starts, then work
        slowest = max(c["time_to_right_s"] or math.inf, c["side_time_to_right_s"] or math.inf)
        return slowest, c["work_J"] or math.inf

    usable.sort(key=key)
    first = usable[0]
    rungs = [(first, "shortest predicted time to right of the candidates", "auto")]
    source, k = first["source"]
    bigger = source.above(k, first["A_rad"])
    if bigger is not None:
        rungs.append((source.record(bigger, k), "larger amplitude, same ξ", "auto"))
    other_xi = [c for c in usable if c["xi"] != first["xi"] and c["strategy"] != "one-shot"]
    if other_xi:
        rungs.append((other_xi[0], "another ξ: the next quickest", "auto"))
    if first["strategy"] == "one-shot":
        other = [c for c in usable if c["strategy"] != "one-shot"]
    else:
        other = [c for c in usable if c["strategy"] == "one-shot"] or [
            c for c in usable if c["strategy"] == "rolling" and first["strategy"] != "rolling"
        ]
    if other and (not other_xi or other[0] is not other_xi[0]):
        rungs.append((other[0], "the other strategy", "auto"))
    rungs.append((first, "the first attempt, the other roll direction", "reverse"))
    phase_times = {}
    ladder = []
    for c, reason, direction in rungs:
        key = (c["strategy"], c["xi"], c["A_rad"])
        if key not in phase_times:
            phase_times[key] = _phase_times(model, leg, c, protocol)
        ladder.append(_attempt(c, phase_times[key], protocol.period, reason, direction))
    table = tuple({k: v for k, v in c.items() if k not in ("source", "index")} for c in tables)
    return Plan(
        version=PLAN_VERSION,
        leg_cm=leg,
        urdf_sha256=model.urdf_sha256,
        robot=plan_robot(model, protocol),
        neutral=np.zeros(model.n_joints),
        tick_s=TICK_S,
        speed_fraction=SPEED_FRACTION,
        neutral_speed_fraction=NEUTRAL_SPEED_FRACTION,
        progress_rad=PROGRESS_RAD,
        detection=Detection(),
        attempts=tuple(ladder),
        table=table,
    )
