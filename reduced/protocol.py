r"""The experiment protocol shared by the quasi-static prediction and the dynamic simulation.

Grid, trial perturbations and roll counting are defined once, here, so the two diagrams are
comparable cell for cell.

**Protocol.** Start inverted at rest in the gait's initial shape, run the gait for
:data:`CYCLES` cycles (ωt ∈ [0, 6π]), :data:`TRIALS` trials per grid point.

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

import numpy as np

from reduced.errors import InvalidValue

CYCLES = 3
TRIALS = 5
GRID_AMPLITUDES = math.pi / 24 * np.arange(1, 13)  # [rad] π/24 … π/2
GRID_XIS = np.round(0.1 * np.arange(16), 12)  # 0 … 1.5
GRID_LEGS_CM = (0.0, 11.0)  # [cm]
SUCCESS_P_SR = 0.5  # a cell is in the righting class when P_sr ≥ this

ROLL_OFFSET_MAX = math.radians(5.0)  # [rad]
PITCH_OFFSET_MAX = math.radians(2.0)  # [rad]
PHASE_OFFSET_MAX = math.pi / 12  # [rad]
FRICTION_SPREAD = 0.1  # relative
CAPTURE = math.pi / 4  # [rad] hysteresis band of the roll state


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


def perturbation(seed: int) -> Perturbation:
    """The perturbation drawn from ``seed`` (see the module docstring for the distributions)."""
    rng = np.random.default_rng(seed)
    u = rng.uniform(-1.0, 1.0, size=4)
    return Perturbation(
        roll_offset=float(u[0] * ROLL_OFFSET_MAX),
        pitch_offset=float(u[1] * PITCH_OFFSET_MAX),
        phase_offset=float(u[2] * PHASE_OFFSET_MAX),
        friction_scale=float(1.0 + u[3] * FRICTION_SPREAD),
        seed=int(seed),
    )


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
    if s1 >= s0:
        rightings = s1 // 2 - s0 // 2  # even integers in (s0, s1]
    else:
        rightings = -((s0 + 1) // 2 - (s1 + 1) // 2)  # even integers in [s1, s0), negated
    return RollCount(s0, s1, int(rightings), float(cycles))


def p_sr(rolls_per_cycle: Sequence[float]) -> float:
    """Self-righting probability from the trials' rolls per cycle (mean |·|, clipped to [0, 1])."""
    values = np.asarray(list(rolls_per_cycle), dtype=float)
    if len(values) == 0:
        return float("nan")
    return float(np.clip(np.mean(np.abs(values)), 0.0, 1.0))
