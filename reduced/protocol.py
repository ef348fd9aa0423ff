r"""The experiment protocol shared by the quasi-static prediction and the dynamic simulation.

Grid, trial perturbations and roll counting are defined once, here, so the two diagrams are
comparable cell for cell.

**Protocol.** Start inverted at rest in the gait's initial shape, run the gait for
:data:`CYCLES` cycles (ωt ∈ [0, 6π]), :data:`TRIALS` trials per grid point.

**Start state** (:attr:`Protocol.start`, one of :data:`STARTS`). ``settled`` (the default):
the body settles inverted in the gait's starting posture q(ψ0). ``straight``: it lies
inverted with the straight body (q = 0), settles, and then moves every joint linearly to
q(ψ0) at the servos' no-load speed (the slowest joint sets the ramp time
max_j |q_j(ψ0)| / v_max,j), as a robot switched on lying flat would; the gait then runs from
ψ0. The roll count starts at the beginning of that ramp, so a roll during the ramp counts:
the count's first state is then always the inverted one the trial was put down in, and a
ramp that tips the body over is part of what the hardware would see. ψ0 =
:attr:`Protocol.start_phase` + φ0 is the gait phase at which the run begins (the run covers
ωt ∈ [start_phase, start_phase + 2π·cycles]).

**Perturbations.** Trial ``k`` of a cell draws, from a generator seeded by
:func:`trial_seed` (the base seed and the cell's parameters), independent uniform values:

- initial roll offset in ±:data:`ROLL_OFFSET_MAX` [rad] about the body axis,
- initial pitch offset in ±:data:`PITCH_OFFSET_MAX` [rad],
- gait phase offset φ0 in ±:data:`PHASE_OFFSET_MAX` [rad],
- friction scale in 1 ± :data:`FRICTION_SPREAD` (the dynamic side multiplies its friction
  coefficient by it; the quasi-static side has no friction and ignores it).

**Counting.** The unwrapped body roll γ(t) is first reduced to a *state*: the nearest multiple
of π that γ has come within :data:`CAPTURE` of (hysteresis; the state keeps its value while γ
is farther than that from every multiple). Even states are upright, odd ones inverted. The net
number of rightings is the signed count of upright states between the initial and the final
state (a roll that comes back cancels itself; rocking that never reaches within CAPTURE of
upright counts nothing). Rolls per cycle = net rightings / cycles. Because every complete roll
from inverted contains exactly one righting, a body that starts from rest and loses part of
its first cycle (≈ ¾ of a roll instead of 1) still counts one roll per cycle; it is not called
a partial failure. A trial rights (succeeds) when it rolls once per cycle.

.. math:: P_\text{sr} = \operatorname{clip}\Big(\tfrac{1}{n}\sum_\text{trials}
          \frac{|\Delta\gamma_\text{net}|}{2\pi\,\text{cycles}},\ 0,\ 1\Big),
          \qquad |\Delta\gamma_\text{net}| = 2\pi\,|\text{net rightings}|
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from reduced.errors import InvalidValue
from reduced.gait import CONVENTIONS, DEFAULT_PERIOD, Gait
from reduced.schema import Array, Choice, Integer, Number, Rule, Spec, validate

CYCLES = 3
TRIALS = 5
GRID_AMPLITUDES = math.pi / 24 * np.arange(1, 13)  # [rad] π/24 … π/2
GRID_XIS = np.round(0.1 * np.arange(16), 12)  # 0 … 1.5
GRID_AMPLITUDES_TUPLE = tuple(float(a) for a in GRID_AMPLITUDES)
GRID_XIS_TUPLE = tuple(float(x) for x in GRID_XIS)
GRID_LEGS_CM = (0.0, 11.0)  # [cm]
SUCCESS_P_SR = 0.5  # a cell is in the righting class when P_sr ≥ this

ROLL_OFFSET_MAX = math.radians(5.0)  # [rad]
PITCH_OFFSET_MAX = math.radians(2.0)  # [rad]
PHASE_OFFSET_MAX = math.pi / 12  # [rad]
FRICTION_SPREAD = 0.1  # relative
CAPTURE = math.pi / 4  # [rad] hysteresis band of the roll state
STARTS = ("settled", "straight")  # start states of a trial (see the module docstring)
START: dict[str, Spec] = {
    "start": Choice(STARTS),
    "start_phase": Number(unit="rad"),
}  # the start of a trial, declared once for the protocol and the two sides' trial functions


@dataclass(frozen=True)
class Perturbation:
    """The seeded perturbation of one trial's initial condition.

    Attributes:
        roll_offset: Initial roll about the body axis added to the inverted start [rad].
        pitch_offset: Initial pitch added to the start [rad].
        phase_offset: Gait phase offset φ0 [rad].
        friction_scale: Multiplier of the floor friction coefficient (dynamic side only).
        seed: The seed it was drawn from.
    """

    roll_offset: float
    pitch_offset: float
    phase_offset: float
    friction_scale: float
    seed: int

    @classmethod
    def none(cls) -> Perturbation:
        """No perturbation (the nominal trial)."""
        return cls(0.0, 0.0, 0.0, 1.0, -1)


def trial_seed(seed: int, leg_cm: float, amplitude: float, xi: float, trial: int) -> int:
    """Deterministic 63-bit seed of one trial from the base seed and the cell's parameters.

    Parameters are rounded (leg to 1 µm, angles and ξ to 1e-9) so that the same cell typed
    in another notation gets the same seed.
    """
    key = [
        int(seed) & 0xFFFFFFFF,
        round(leg_cm * 1e4) & 0xFFFFFFFF,
        round(amplitude * 1e9) & 0xFFFFFFFFFFFF,
        round(xi * 1e9) & 0xFFFFFFFFFFFF,
        int(trial) & 0xFFFFFFFF,
    ]
    return int(np.random.SeedSequence(key).generate_state(1, dtype=np.uint64)[0] >> np.uint64(1))


def perturbation(seed: int, scale: float = 1.0) -> Perturbation:
    """The perturbation drawn from ``seed`` (see the module docstring for the distributions).

    ``scale`` multiplies every half-width (roll, pitch, phase, friction spread); 1 is the
    protocol's, and the draws themselves do not depend on it.
    """
    rng = np.random.default_rng(seed)
    u = rng.uniform(-1.0, 1.0, size=4)
    return Perturbation(
        roll_offset=float(u[0] * (ROLL_OFFSET_MAX * scale)),
        pitch_offset=float(u[1] * (PITCH_OFFSET_MAX * scale)),
        phase_offset=float(u[2] * (PHASE_OFFSET_MAX * scale)),
        friction_scale=float(1.0 + u[3] * (FRICTION_SPREAD * scale)),
        seed=int(seed),
    )


@dataclass(frozen=True)
class Cell:
    """One cell of the behaviour diagram: a robot (by its leg label) and a two-wave gait.

    Attributes:
        leg_cm: Leg length label of the robot [cm] (it enters the trials' seeds).
        A_lat: Lateral amplitude [rad].
        A_vert: Vertical amplitude [rad].
        xi: Spatial frequency ξ.
    """

    leg_cm: float
    A_lat: float
    A_vert: float
    xi: float

    @classmethod
    def two_wave(cls, leg_cm: float, amplitude: float, xi: float) -> Cell:
        """The cell of the equal-amplitude gait A_lat = A_vert = ``amplitude`` [rad]."""
        return cls(float(leg_cm), float(amplitude), float(amplitude), float(xi))

    @property
    def amplitude(self) -> float:
        """The cell's amplitude on the diagram's axis: the lateral one [rad]."""
        return self.A_lat


@dataclass(frozen=True)
class Protocol:
    r"""How a cell is run: trials, cycles, base seed, perturbation size, gait period.

    Trial ``k`` of a cell is seeded by :func:`trial_seed` from the base seed, the cell's leg
    label, its lateral amplitude, ξ and ``k`` — the one definition both the quasi-static
    and the dynamic side use, so trial k is the same experiment on both.

    Attributes:
        trials: Trials per cell (≥ 1).
        cycles: Gait cycles per trial (> 0; ½ is the one-shot strategy).
        seed: Base seed.
        perturbation_scale: Multiplier of every perturbation half-width (≥ 0; 1 = MISSION's).
        period: Gait period T [s] (> 0; the quasi-static side does not depend on it).
        index_from: Gait convention: the end joint 1 is (``head``/``tail``, reduced.gait).
        phase_index: Gait convention: a joint's phase index (``role``/``position``).
        vertical_sign: Gait convention: the sign of the vertical wave (+1/−1).
        start: Start state, ``settled`` (at rest in the gait's starting posture) or
            ``straight`` (at rest straight, then a ramp to it at the servos' speed).
        start_phase: Gait phase ωt at which the run begins [rad] (finite).
    """

    trials: int = TRIALS
    cycles: float = CYCLES
    seed: int = 0
    perturbation_scale: float = 1.0
    period: float = DEFAULT_PERIOD  # [s]
    index_from: str = "head"
    phase_index: str = "role"
    vertical_sign: int = 1
    start: str = "settled"
    start_phase: float = 0.0  # [rad]

    _parameter_constraints: ClassVar[dict[str, Spec]] = {
        "trials": Integer(ge=1),
        "cycles": Number(gt=0),
        "seed": Integer(),
        "perturbation_scale": Number(ge=0),
        "period": Number(gt=0, unit="s"),
        **CONVENTIONS,
        **START,
    }

    def __post_init__(self) -> None:
        validate(self)

    def seeds(self, cell: Cell) -> list[int]:
        """The seeds of the cell's trials, trial 0 first."""
        return [
            trial_seed(self.seed, cell.leg_cm, cell.A_lat, cell.xi, k) for k in range(self.trials)
        ]

    def perturbations(self, cell: Cell) -> list[Perturbation]:
        """The seeded perturbations of the cell's trials, trial 0 first."""
        return [perturbation(s, self.perturbation_scale) for s in self.seeds(cell)]

    def gait(self, cell: Cell) -> Gait:
        """The cell's gait at this protocol's period and gait conventions."""
        return Gait(cell.A_lat, cell.A_vert, cell.xi, self.period, 0.0, **self.conventions())

    def conventions(self) -> dict[str, str | int]:
        """The gait conventions, as :class:`reduced.gait.Gait` keyword arguments."""
        return {
            "index_from": self.index_from,
            "phase_index": self.phase_index,
            "vertical_sign": self.vertical_sign,
        }

    def constants(self) -> dict[str, float | int]:
        """This protocol and the shared constants, for the metadata of every file written."""
        return {
            "trials": self.trials,
            "cycles": self.cycles,
            "seed": self.seed,
            "perturbation_scale": self.perturbation_scale,
            "period_s": self.period,
            **self.conventions(),
            "start": self.start,
            "start_phase": self.start_phase,
            "SUCCESS_P_SR": SUCCESS_P_SR,
            "ROLL_OFFSET_MAX": ROLL_OFFSET_MAX,
            "PITCH_OFFSET_MAX": PITCH_OFFSET_MAX,
            "PHASE_OFFSET_MAX": PHASE_OFFSET_MAX,
            "FRICTION_SPREAD": FRICTION_SPREAD,
            "CAPTURE": CAPTURE,
        }


@dataclass(frozen=True)
class Grid:
    """The (A, ξ) grid of a behaviour diagram; every robot runs every cell of it.

    Attributes:
        amplitudes: Amplitudes A = A_lat = A_vert [rad], sorted, unique, ≥ 0.
        xis: Spatial frequencies ξ, sorted, unique.
    """

    amplitudes: tuple[float, ...] = GRID_AMPLITUDES_TUPLE
    xis: tuple[float, ...] = GRID_XIS_TUPLE

    _parameter_constraints: ClassVar[dict[str, Spec]] = {
        "amplitudes": Array(("a",), ge=0, unit="rad"),
        "xis": Array(("x",)),
    }
    _rules: ClassVar[tuple[Rule, ...]] = (
        Rule("amplitudes", lambda v, _: len(v["amplitudes"]) > 0, "must be a non-empty list"),
        Rule("xis", lambda v, _: len(v["xis"]) > 0, "must be a non-empty list"),
    )

    def __post_init__(self) -> None:
        validate(self)
        for name in ("amplitudes", "xis"):  # a grid is sorted and names each value once
            object.__setattr__(self, name, tuple(float(v) for v in np.unique(getattr(self, name))))

    def cells(self, leg_cm: float) -> list[Cell]:
        """The grid's cells for one robot, amplitude-major (A, then ξ)."""
        return [Cell.two_wave(leg_cm, a, x) for a in self.amplitudes for x in self.xis]

    @property
    def shape(self) -> tuple[int, int]:
        """(number of amplitudes, number of ξ)."""
        return len(self.amplitudes), len(self.xis)


@dataclass
class RollCount:
    """Rolls counted from one γ(t) series.

    Attributes:
        start_state: Initial roll state (multiple of π; odd = inverted).
        end_state: Final roll state.
        rightings: Net signed rightings (positive for γ increasing).
        cycles: Gait cycles the series spans.
    """

    start_state: int
    end_state: int
    rightings: int
    cycles: float

    @property
    def rolls_per_cycle(self) -> float:
        """Signed net rolls per cycle (net rightings / cycles)."""
        return self.rightings / self.cycles

    @property
    def net_roll(self) -> float:
        """Net roll |Δγ_net| credited to the series, 2π per righting [rad]."""
        return 2.0 * math.pi * abs(self.rightings)

    def succeeded(self) -> bool:
        """Whether the body rolled (at least) once per cycle (once in a part-cycle run)."""
        return abs(self.rightings) >= math.ceil(self.cycles - 1e-9)


def roll_states(gamma: np.ndarray, capture: float = CAPTURE) -> np.ndarray:
    """The hysteretic roll state (integer multiple of π) at each sample of unwrapped γ [rad]."""
    gamma = np.asarray(gamma, dtype=float)
    if gamma.ndim != 1 or len(gamma) == 0:
        raise InvalidValue("gamma", np.shape(gamma), "must be a non-empty 1-D series")
    if not np.isfinite(gamma).all():
        raise InvalidValue("gamma", "NaN", "has undefined samples: unwrap it with unwrap_roll")
    nearest = np.rint(gamma / math.pi)
    captured = np.abs(gamma - nearest * math.pi) < capture
    state = np.where(captured, nearest, np.nan)
    if np.isnan(state[0]):
        state[0] = nearest[0]
    idx = np.where(np.isfinite(state), np.arange(len(state)), 0)
    np.maximum.accumulate(idx, out=idx)
    return state[idx].astype(int)


def count_rolls(gamma: np.ndarray, cycles: float = CYCLES, capture: float = CAPTURE) -> RollCount:
    """Net rightings and rolls per cycle of an unwrapped γ(t) [rad] spanning ``cycles`` cycles."""
    if cycles <= 0:
        raise InvalidValue("cycles", cycles, "must be > 0")
    states = roll_states(gamma, capture)
    s0, s1 = int(states[0]), int(states[-1])
    return RollCount(s0, s1, int(_net_rightings(s0, states[-1:])[0]), float(cycles))


def _net_rightings(s0: int, states: np.ndarray) -> np.ndarray:
    """Net signed rightings from the state ``s0`` to each of ``states`` (multiples of π)."""
    up = states // 2 - s0 // 2  # even integers in (s0, s], for s ≥ s0
    down = -((s0 + 1) // 2 - (states + 1) // 2)  # even integers in [s, s0), negated
    return np.where(states >= s0, up, down)


def first_righting_sample(gamma: np.ndarray, capture: float = CAPTURE) -> int | None:
    """Index of the first sample of an unwrapped γ(t) [rad] at which :func:`count_rolls`
    counts a righting: the first at which the count of γ up to it is non-zero (the body has
    reached an upright state other than the one it started in). ``None`` when there is none."""
    states = roll_states(gamma, capture)
    hits = np.flatnonzero(_net_rightings(int(states[0]), states) != 0)
    return int(hits[0]) if len(hits) else None


def p_sr(rolls_per_cycle: Sequence[float]) -> float:
    """Self-righting probability from the trials' rolls per cycle (mean |·|, clipped to [0, 1])."""
    values = np.asarray(list(rolls_per_cycle), dtype=float)
    if len(values) == 0:
        return float("nan")
    return float(np.clip(np.mean(np.abs(values)), 0.0, 1.0))


FULL_GRID = Grid()  # the behaviour diagram's grid of MISSION.md
STANDARD = Protocol()  # MISSION.md's protocol: 5 trials, 3 cycles, seed 0, ×1 perturbations
