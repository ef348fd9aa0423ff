r"""The two-wave gait: a lateral and a vertical travelling wave along the body.

For a lateral joint and a vertical joint with phase index i, N the number of lateral joints,
:math:`\omega = 2\pi/T`, s the vertical sign:

.. math::

    \alpha_\text{lat}(t, i) = A_\text{lat} \sin(\omega t + 2\pi\xi i / N + \varphi_0)

    \alpha_\text{vert}(t, i) = s\,A_\text{vert} \cos(\omega t + 2\pi\xi i / N + \varphi_0)

**Conventions** (the seed paper fixes neither; each is a field of :class:`Gait`):

- ``index_from`` = ``head`` (default) | ``tail``: which end joint 1 is. Joints are counted from
  that end, so a ξ > 0 wave travels towards it: joint i + 1 shows now what joint i will show
  ξT/N later. With ``head``, a ξ > 0 wave travels from the tail to the head.
- ``phase_index`` = ``role`` (default) | ``position``: i is the joint's 1-based index within
  its role (vertical i and lateral i share a phase), or its position along the chain in units
  of the lateral-joint spacing: joint j of the chain (1-based, from ``index_from``) has
  i = j/2, so a vertical joint sits half a step from its lateral neighbours.
- ``vertical_sign`` s = +1 (default) | −1: which way a positive vertical angle bends the body.
  +1 is a positive rotation about the link's y (lateral, left) axis, which turns the next link
  ventrally (−z, ventral flexion); −1 flexes it dorsally.

ξ = 0 is the rolling gait (all joints of a role share one angle); half a cycle of it
(ωt ∈ [0, π]) is the one-shot strategy; ξ > 0 is the sequential strategy, and ξ → −ξ reverses
the wave's direction of travel (equivalently: time reversed, lateral wave mirrored).

Default period :data:`DEFAULT_PERIOD` = 4 s: the fastest joint moves at A·ω, so at the largest
amplitude of the behaviour diagram (A = π/2) the peak commanded speed is π²/4 ≈ 2.47 rad/s,
41 % of the servo's no-load speed (57 rpm = 5.97 rad/s); a loaded servo can follow it. Longer
periods approach the quasi-static limit.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import ClassVar, Protocol

import numpy as np

from reduced.errors import InvalidValue
from reduced.schema import Choice, Integer, Number, Spec, check, validate

DEFAULT_PERIOD = 4.0  # [s]
INDEX_FROM = ("head", "tail")
PHASE_INDEX = ("role", "position")
VERTICAL_SIGN = (1, -1)
CONVENTIONS: dict[str, Spec] = {
    "index_from": Choice(INDEX_FROM),
    "phase_index": Choice(PHASE_INDEX),
    "vertical_sign": Integer(choices=VERTICAL_SIGN),
}  # the gait conventions, declared once for every configuration that carries them


class GaitLike(Protocol):
    """What the rollout, the simulator and the optimiser read from a gait.

    :class:`Gait` implements it (and its jittered form,
    :class:`reduced.experiment.robustness.JitteredGait`), and so do the saved harmonics
    (:class:`reduced.joint_waves.JointWaves`) and the optimiser's family gaits
    (:class:`optimize.families.FamilyGait`); one contract suite (``tests/test_contracts.py``)
    checks every class the tree plays as a gait. Implementations are frozen dataclasses with a
    ``phase`` field: the simulator adds a trial's phase offset with :func:`dataclasses.replace`.
    """

    @property
    def period(self) -> float:
        """Period T [s]."""
        ...

    @property
    def phase(self) -> float:
        """Phase offset φ0 [rad] added to the gait phase."""
        ...

    @property
    def omega(self) -> float:
        """Angular frequency ω = 2π/T [rad/s]."""
        ...

    def angles(self, t: np.ndarray | float, roles: Sequence[str]) -> np.ndarray:
        """Joint angles [rad], shape (len(t), n_joints), model order, at times ``t`` [s]."""
        ...

    def angles_at_phase(self, phase: np.ndarray | float, roles: Sequence[str]) -> np.ndarray:
        """Joint angles [rad], shape (len(phase), n_joints), at gait phases ωt [rad]."""
        ...

    def velocities(self, t: np.ndarray | float, roles: Sequence[str]) -> np.ndarray:
        """Joint velocities dq/dt [rad/s], shape (len(t), n_joints), at times ``t`` [s]."""
        ...

    def peak_speed(self) -> float:
        """Largest commanded joint speed [rad/s]."""
        ...


class PhaseClock:
    """The time side of a gait written by its phase: ω, ωt, and the angles and velocities at
    times from those at phases. Every :class:`GaitLike` implementation inherits it (they have
    ``period`` [s], ``angles_at_phase`` and ``velocities_at_phase``)."""

    @property
    def omega(self) -> float:
        """Angular frequency ω = 2π/T [rad/s]."""
        return 2.0 * math.pi / self.period

    def phase_at(self, t: np.ndarray | float) -> np.ndarray:
        """Gait phase ωt [rad] at times ``t`` [s] (φ0 not included)."""
        return self.omega * np.asarray(t, dtype=float)

    def angles(self, t: np.ndarray | float, roles: Sequence[str]) -> np.ndarray:
        """Joint angles [rad], shape (len(t), n_joints), model order, at times ``t`` [s]."""
        return self.angles_at_phase(self.phase_at(np.atleast_1d(t)), roles)

    def velocities(self, t: np.ndarray | float, roles: Sequence[str]) -> np.ndarray:
        """Joint velocities dq/dt [rad/s], shape (len(t), n_joints), at times ``t`` [s]."""
        return self.velocities_at_phase(self.phase_at(np.atleast_1d(t)), roles)


@dataclass(frozen=True)
class Gait(PhaseClock):
    """Parameters of the two-wave gait.

    Attributes:
        A_lat: Lateral wave amplitude [rad].
        A_vert: Vertical wave amplitude [rad].
        xi: Spatial frequency ξ [waves per N lateral joints]; 0 = rolling gait.
        period: Period T [s].
        phase: Phase offset φ0 [rad] added to every joint.
        index_from: ``head`` or ``tail``: the end joint 1 is (see the module docstring).
        phase_index: ``role`` or ``position``: what a joint's phase index counts.
        vertical_sign: +1 or −1: the sign of the vertical wave.
    """

    A_lat: float
    A_vert: float
    xi: float = 0.0
    period: float = DEFAULT_PERIOD  # [s]
    phase: float = 0.0  # [rad]
    index_from: str = "head"
    phase_index: str = "role"
    vertical_sign: int = 1

    _parameter_constraints: ClassVar[dict[str, Spec]] = {
        "A_lat": Number(unit="rad"),
        "A_vert": Number(unit="rad"),
        "xi": Number(),
        "period": Number(gt=0, unit="s"),
        "phase": Number(unit="rad"),
        **CONVENTIONS,
    }

    def __post_init__(self) -> None:
        validate(self)

    @classmethod
    def two_wave(cls, amplitude: float, xi: float = 0.0, **kwargs: float) -> Gait:
        """Equal lateral and vertical amplitudes ``amplitude`` [rad]."""
        return cls(A_lat=amplitude, A_vert=amplitude, xi=xi, **kwargs)

    def _argument(
        self, phase: np.ndarray | float, roles: Sequence[str]
    ) -> tuple[np.ndarray, np.ndarray]:
        """The waves' argument ωt + 2πξi/N + φ0 (len(phase), n_joints) [rad] and which
        joints are lateral."""
        phase = np.atleast_1d(np.asarray(phase, dtype=float))
        index = phase_indices(roles, self.index_from, self.phase_index)
        is_lat = np.array([r == "lateral" for r in roles])
        n_lat = int(is_lat.sum())
        if n_lat == 0:
            raise InvalidValue("roles", tuple(roles), "need at least one lateral joint (N ≥ 1)")
        arg = phase[:, None] + 2.0 * math.pi * self.xi * index[None, :] / n_lat + self.phase
        return arg, is_lat

    def angles_at_phase(self, phase: np.ndarray | float, roles: Sequence[str]) -> np.ndarray:
        """Joint angles [rad], shape (len(phase), n_joints), at gait phases ωt [rad]."""
        arg, is_lat = self._argument(phase, roles)
        vert = self.vertical_sign * self.A_vert
        return np.where(is_lat, self.A_lat * np.sin(arg), vert * np.cos(arg))

    def velocities_at_phase(self, phase: np.ndarray | float, roles: Sequence[str]) -> np.ndarray:
        r"""Joint velocities [rad/s], shape (len(phase), n_joints), at gait phases ωt [rad].

        In closed form: :math:`\dot\alpha_\text{lat} = \omega A_\text{lat}\cos(\cdot)`,
        :math:`\dot\alpha_\text{vert} = -s\,\omega A_\text{vert}\sin(\cdot)`.
        """
        arg, is_lat = self._argument(phase, roles)
        vert = self.vertical_sign * self.A_vert
        rate = np.where(is_lat, self.A_lat * np.cos(arg), -vert * np.sin(arg))
        return self.omega * rate

    def peak_speed(self) -> float:
        """Largest commanded joint speed max(A_lat, A_vert)·ω [rad/s]."""
        return max(abs(self.A_lat), abs(self.A_vert)) * self.omega


def phase_indices(
    roles: Sequence[str], index_from: str = "head", phase_index: str = "role"
) -> np.ndarray:
    """Per joint (model order, head to tail), the phase index i of the wave argument 2πξi/N.

    ``role``: the 1-based index within the joint's role, counted from ``index_from``;
    ``position``: half the joint's 1-based position along the chain from ``index_from``.
    """
    check(CONVENTIONS["index_from"], index_from, path="index_from")
    check(CONVENTIONS["phase_index"], phase_index, path="phase_index")
    order = list(roles) if index_from == "head" else list(roles)[::-1]
    if phase_index == "role":
        index, _ = role_indices(order)
    else:
        role_indices(order)  # validates the role names
        index = np.arange(1, len(order) + 1, dtype=float) / 2.0
    return index if index_from == "head" else index[::-1].copy()


def role_indices(roles: Sequence[str]) -> tuple[np.ndarray, np.ndarray]:
    """Per joint: its 1-based index within its role, and whether it is lateral."""
    counts = {"vertical": 0, "lateral": 0}
    index = []
    for role in roles:
        if role not in counts:
            raise InvalidValue("role", role, "must be 'vertical' or 'lateral'")
        counts[role] += 1
        index.append(counts[role])
    return np.array(index, dtype=float), np.array([r == "lateral" for r in roles])


def rolling(amplitude: float, **kwargs: float) -> Gait:
    """The rolling gait (ξ = 0) with equal amplitudes [rad]."""
    return Gait.two_wave(amplitude, 0.0, **kwargs)


def one_shot(amplitude: float, **kwargs: float) -> tuple[Gait, float]:
    """The one-shot strategy: the rolling gait and its duration, half a period [s]."""
    gait = rolling(amplitude, **kwargs)
    return gait, gait.period / 2.0


def sequential(amplitude: float, xi: float, **kwargs: float) -> Gait:
    """The sequential strategy: the two-wave gait with spatial frequency ``xi`` ≠ 0."""
    if xi == 0:
        raise InvalidValue("xi", xi, "the sequential strategy needs ξ ≠ 0 (ξ = 0 is rolling)")
    return Gait.two_wave(amplitude, xi, **kwargs)
