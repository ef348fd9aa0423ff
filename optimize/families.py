r"""Gait families: joint angles q(θ, φ) [rad] as CasADi functions of parameters θ and phase φ.

Each family contains the paper's two-wave gait (:class:`reduced.gait.Gait`) at equal
amplitudes, so its optimum can never be worse than the two-wave optimum (the search starts from
it). With i the joint's 1-based index within its role, N the number of lateral joints and
:math:`\psi^0_j = 2\pi\xi i/N + (\pi/2 \text{ if vertical})`:

- ``two-wave`` (θ = A, ξ fixed): :math:`q_j = A \sin(\varphi + \psi^0_j)`.
- ``separate`` (θ = A_lat, A_vert, ξ): the two-wave gait with its own amplitude per role.
- ``per-joint`` (θ = a_j, ψ_j): :math:`q_j = a_j \sin(\varphi + \psi_j)`.
- ``harmonic`` (θ = a_j, ψ_j, b_j, χ_j): per-joint plus a second harmonic
  :math:`b_j \sin(2\varphi + \chi_j)`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cache
from typing import ClassVar

import casadi as ca
import numpy as np

from reduced.errors import InvalidValue
from reduced.gait import CONVENTIONS, DEFAULT_PERIOD, PhaseClock, phase_indices, role_indices
from reduced.joint_waves import JointWaves
from reduced.schema import Choice, Spec, check, validate

FAMILIES = ("two-wave", "separate", "per-joint", "harmonic")
XI_RANGE = (-1.5, 1.5)  # bounds on a free ξ


@dataclass(frozen=True)
class Family:
    """One gait family for a robot's joint roles.

    Attributes:
        name: One of :data:`FAMILIES`.
        roles: Joint roles head to tail.
        xi: The fixed ξ of ``two-wave`` (and the start of ``separate``'s free ξ).
        index_from: Gait convention of the travelling-wave families (reduced.gait).
        phase_index: Gait convention: what a joint's phase index counts.
        vertical_sign: Gait convention: the sign of the vertical wave.
    """

    name: str
    roles: tuple[str, ...]
    xi: float = 0.0
    index_from: str = "head"
    phase_index: str = "role"
    vertical_sign: int = 1

    _parameter_constraints: ClassVar[dict[str, Spec]] = dict(CONVENTIONS)

    def __post_init__(self) -> None:
        check(Choice(FAMILIES), self.name, path="family")  # named as the CLI's --family
        validate(self)

    @property
    def n_joints(self) -> int:
        """Number of joints."""
        return len(self.roles)

    def _offsets(self, xi: ca.SX | float) -> tuple[list, np.ndarray]:
        _, is_lat = role_indices(self.roles)
        index = phase_indices(self.roles, self.index_from, self.phase_index)
        n_lat = int(is_lat.sum())
        if n_lat == 0:
            raise InvalidValue("roles", self.roles, "need at least one lateral joint (N ≥ 1)")
        vertical = self.vertical_sign * math.pi / 2  # s·cos(x) = sin(x + s·π/2)
        psi = [
            2.0 * math.pi * xi * i / n_lat + (0.0 if lat else vertical)
            for i, lat in zip(index, is_lat, strict=True)
        ]
        return psi, is_lat

    @property
    def n_params(self) -> int:
        """Length of θ."""
        n = self.n_joints
        return {"two-wave": 1, "separate": 3, "per-joint": 2 * n, "harmonic": 4 * n}[self.name]

    def angles_expr(self, theta: ca.SX, phi: ca.SX, xi: ca.SX | None = None) -> ca.SX:
        """Joint angles q (n,) [rad] as an expression of θ and the phase φ [rad]; ``xi``
        replaces the fixed ξ of ``two-wave`` (e.g. by a symbol: one NLP for every ξ)."""
        n = self.n_joints
        if self.name == "two-wave":
            psi, _ = self._offsets(self.xi if xi is None else xi)
            return ca.vertcat(*[theta[0] * ca.sin(phi + p) for p in psi])
        if self.name == "separate":
            psi, is_lat = self._offsets(theta[2])
            amps = [theta[0] if lat else theta[1] for lat in is_lat]
            return ca.vertcat(*[a * ca.sin(phi + p) for a, p in zip(amps, psi, strict=True)])
        q = [theta[j] * ca.sin(phi + theta[n + j]) for j in range(n)]
        if self.name == "harmonic":
            q = [q[j] + theta[2 * n + j] * ca.sin(2 * phi + theta[3 * n + j]) for j in range(n)]
        return ca.vertcat(*q)

    @property
    def single_sinusoid(self) -> bool:
        """Whether every joint follows one sinusoid of φ: then its peak |q_j| is exactly its
        amplitude, and its peak speed amplitude × ω."""
        return self.name != "harmonic"

    @property
    def amplitude_indices(self) -> list[int]:
        """Indices of θ that are amplitudes [rad] (every sinusoid's, the second harmonic's
        included): scaling them scales every joint's wave."""
        n = self.n_joints
        return {
            "two-wave": [0],
            "separate": [0, 1],
            "per-joint": list(range(n)),
            "harmonic": list(range(n)) + list(range(2 * n, 3 * n)),
        }[self.name]

    def peak(self, theta: Sequence[float]) -> float:
        """Peak amplitude max |q_j(φ)| of θ [rad]: its largest amplitude parameter for a
        single-sinusoid family (exact), the densely sampled peak otherwise."""
        theta = np.asarray(theta, dtype=float)
        if not self.single_sinusoid:
            return FamilyGait(self, tuple(float(x) for x in theta)).peak_amplitude()
        return float(np.max(np.abs(theta[self.amplitude_indices])))

    def scaled(self, theta: Sequence[float], scale: float) -> np.ndarray:
        """θ with every amplitude parameter multiplied by ``scale`` (phases and ξ kept)."""
        theta = np.array(theta, dtype=float)
        theta[self.amplitude_indices] *= scale
        return theta

    def amplitudes_expr(self, theta: ca.MX) -> ca.MX | None:
        """Per-joint amplitude (n,) [rad] for single-sinusoid families, else ``None``.

        For those, the peak |q_j| is the amplitude and the peak speed is amplitude × ω.
        """
        if not self.single_sinusoid:
            return None
        if self.name == "per-joint":
            return theta[: self.n_joints]
        _, is_lat = self._offsets(self.xi)
        if self.name == "two-wave":
            return ca.repmat(theta[0], self.n_joints, 1)
        return ca.vertcat(*[theta[0] if lat else theta[1] for lat in is_lat])

    def angles_function(self) -> ca.Function:
        """``(θ, φ) -> q``: the family as a CasADi function (built once per family)."""
        return _angles_function(self)

    def angles_batch(self, thetas: np.ndarray, phases: np.ndarray) -> np.ndarray:
        """Joint angles (G, M, n) [rad] of G parameter vectors (G, p) at phases (M,) [rad]."""
        thetas = np.atleast_2d(np.asarray(thetas, dtype=float))
        G, M = len(thetas), len(phases)
        f = self.angles_function().map(G * M)
        q = f(np.repeat(thetas, M, axis=0).T, np.tile(np.asarray(phases, dtype=float), G)[None])
        return np.array(q).T.reshape(G, M, self.n_joints)

    def from_two_wave(self, amplitude: float, xi: float | None = None) -> np.ndarray:
        """θ of this family that reproduces the two-wave gait (A, ξ) [rad]."""
        xi = self.xi if xi is None else xi
        if self.name == "two-wave":
            return np.array([amplitude])
        if self.name == "separate":
            return np.array([amplitude, amplitude, xi])
        psi, _ = self._offsets(xi)
        theta = [np.full(self.n_joints, amplitude), np.array(psi)]
        if self.name == "harmonic":
            theta += [np.zeros(self.n_joints), np.zeros(self.n_joints)]
        return np.concatenate(theta)

    def bounds(self, a_max: float) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper bounds of θ for amplitudes within [0, a_max] [rad]."""
        n = self.n_joints
        if self.name == "two-wave":
            return np.array([0.0]), np.array([a_max])
        if self.name == "separate":
            return np.array([0.0, 0.0, XI_RANGE[0]]), np.array([a_max, a_max, XI_RANGE[1]])
        amp_lo, amp_hi = np.zeros(n), np.full(n, a_max)
        ph_lo, ph_hi = np.full(n, -4 * math.pi), np.full(n, 4 * math.pi)
        lo, hi = [amp_lo, ph_lo], [amp_hi, ph_hi]
        if self.name == "harmonic":
            lo += [amp_lo, ph_lo]
            hi += [amp_hi, ph_hi]
        return np.concatenate(lo), np.concatenate(hi)

    def describe(self, theta: Sequence[float]) -> dict[str, object]:
        """Named parameters of θ (amplitudes [rad], phases [rad], ξ) as plain data."""
        t = [float(x) for x in theta]
        n = self.n_joints
        if self.name == "two-wave":
            return {"A_rad": t[0], "xi": self.xi}
        if self.name == "separate":
            return {"A_lat_rad": t[0], "A_vert_rad": t[1], "xi": t[2]}
        out: dict[str, object] = {"amplitudes_rad": t[:n], "phases_rad": t[n : 2 * n]}
        if self.name == "harmonic":
            out["second_amplitudes_rad"] = t[2 * n : 3 * n]
            out["second_phases_rad"] = t[3 * n :]
        return out


@cache
def _angles_function(family: Family) -> ca.Function:
    theta, phi = ca.SX.sym("theta", family.n_params), ca.SX.sym("phi")
    return ca.Function("angles", [theta, phi], [family.angles_expr(theta, phi)])


@cache
def _rates_function(family: Family) -> ca.Function:
    theta, phi = ca.SX.sym("theta", family.n_params), ca.SX.sym("phi")
    rate = ca.jacobian(family.angles_expr(theta, phi), phi)
    return ca.Function("rates", [theta, phi], [rate])


@dataclass(frozen=True)
class FamilyGait(PhaseClock):
    """A gait of a family: a :class:`reduced.gait.GaitLike`, usable wherever a gait is read.

    Attributes:
        family: The family.
        theta: Its parameters.
        period: Period T [s].
        phase: Phase offset φ0 [rad] added to the gait phase.
    """

    family: Family
    theta: tuple[float, ...]
    period: float = DEFAULT_PERIOD  # [s]
    phase: float = 0.0  # [rad]

    def angles_at_phase(self, phase: np.ndarray | float, roles: Sequence[str]) -> np.ndarray:
        """Joint angles [rad], shape (len(phase), n_joints), at gait phases ωt [rad]."""
        if tuple(roles) != self.family.roles:
            raise InvalidValue("roles", tuple(roles), "differ from the family's roles")
        phase = np.atleast_1d(np.asarray(phase, dtype=float)) + self.phase
        f = self.family.angles_function().map(len(phase))
        return np.array(f(np.array(self.theta), phase[None, :])).T

    def velocities_at_phase(self, phase: np.ndarray | float, roles: Sequence[str]) -> np.ndarray:
        """Joint velocities ω ∂q/∂φ [rad/s], shape (len(phase), n_joints), at phases ωt [rad]
        (CasADi's exact derivative)."""
        if tuple(roles) != self.family.roles:
            raise InvalidValue("roles", tuple(roles), "differ from the family's roles")
        phase = np.atleast_1d(np.asarray(phase, dtype=float)) + self.phase
        f = _rates_function(self.family).map(len(phase))
        return self.omega * np.array(f(np.array(self.theta), phase[None, :])).T

    def peak_amplitude(self, samples: int = 720) -> float:
        """Largest |q_j(φ)| over the cycle [rad] (dense sampling)."""
        phases = np.linspace(0.0, 2.0 * math.pi, samples, endpoint=False)
        return float(np.abs(self.angles_at_phase(phases, self.family.roles)).max())

    def peak_speed(self) -> float:
        """Largest commanded joint speed max_j max_φ |dq_j/dt| [rad/s], exact (no sampling):
        every family is a sum of harmonics of φ, so the gait's own
        (:meth:`reduced.joint_waves.JointWaves.fit`) give it from the roots of each joint's
        acceleration (:meth:`reduced.joint_waves.JointWaves.peak_speed`)."""
        return JointWaves.fit(self, self.family.roles).peak_speed()
