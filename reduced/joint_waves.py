r"""Any periodic gait as per-joint sine waves and harmonics: what a saved gait plays.

Every gait family of :mod:`optimize.families` (and the two-wave :class:`reduced.gait.Gait`) is a
sum of a few harmonics of the gait phase per joint, with no constant term. With
:math:`\omega = 2\pi/T`, harmonic k = 1 … K, joint j:

.. math::

    q_j(t) = \sum_{k=1}^{K} a_{kj} \sin(k(\omega t + \varphi_0) + \psi_{kj})

:class:`JointWaves` holds :math:`a_{kj}` [rad] and :math:`\psi_{kj}` [rad]; it is what
``gait.json`` stores (``joint_waves``) so that the dynamic side can play an optimum of any
family without importing the optimizer. :meth:`JointWaves.fit` finds the coefficients of a
gait from its angles at evenly spaced phases (a discrete Fourier transform: exact for a
trigonometric polynomial of degree below half the samples) and checks the reconstruction.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar, Protocol

import numpy as np

from reduced.errors import InvalidValue
from reduced.gait import DEFAULT_PERIOD, PhaseClock
from reduced.schema import (
    MISSING,
    Array,
    Number,
    Opt,
    Rule,
    Spec,
    Table,
    Text,
    check,
    read_json,
    validate,
)

FIT_SAMPLES = 64  # phases per cycle of the fit: harmonics up to 31 are exact
FIT_ATOL = 1e-9  # [rad] largest reconstruction error the fit accepts
NEGLIGIBLE = 1e-12  # [rad] harmonics with all amplitudes below this are dropped


class _PhaseGait(Protocol):
    period: float

    def angles_at_phase(self, phase: np.ndarray, roles: Sequence[str]) -> np.ndarray: ...


HARMONICS = Array(("k", "n"), unit="rad")  # K harmonics × n joints, amplitudes and phases


def _some(name: str) -> Rule:
    """``name`` (K × n) must hold at least one harmonic of one joint."""
    return Rule(name, lambda v, _: v[name].size > 0, "must be K ≥ 1 rows of n ≥ 1 joints")


@dataclass(frozen=True)
class JointWaves(PhaseClock):
    """A periodic gait as per-joint harmonics, usable wherever a :class:`reduced.gait.Gait`
    is played (angles and velocities at times or phases).

    Attributes:
        amplitudes: a_kj, one row per harmonic k = 1 … K, one column per joint [rad].
        phases: ψ_kj, same shape [rad].
        period: Period T [s].
        phase: Phase offset φ0 [rad] added to the gait phase.
    """

    amplitudes: tuple[tuple[float, ...], ...]
    phases: tuple[tuple[float, ...], ...]
    period: float = DEFAULT_PERIOD  # [s]
    phase: float = 0.0  # [rad]

    _parameter_constraints: ClassVar[dict[str, Spec]] = {
        "amplitudes": HARMONICS,
        "phases": HARMONICS,
        "period": Number(gt=0, unit="s"),
        "phase": Number(unit="rad"),
    }
    _rules: ClassVar[tuple[Rule, ...]] = (_some("amplitudes"),)

    def __post_init__(self) -> None:
        validate(self)
        for name in ("amplitudes", "phases"):  # rows of floats: hashable, equal by value
            object.__setattr__(self, name, tuple(map(tuple, getattr(self, name).tolist())))

    @property
    def n_joints(self) -> int:
        """Number of joints n."""
        return len(self.amplitudes[0])

    def _argument(self, phase: np.ndarray | float, roles: Sequence[str]) -> np.ndarray:
        """k(φ + φ0) + ψ_kj, shape (len(phase), K, n) [rad]."""
        if len(roles) != self.n_joints:
            raise InvalidValue("roles", tuple(roles), f"must name {self.n_joints} joints")
        phase = np.atleast_1d(np.asarray(phase, dtype=float)) + self.phase
        k = np.arange(1, len(self.amplitudes) + 1, dtype=float)
        return k[None, :, None] * phase[:, None, None] + np.asarray(self.phases)[None]

    def angles_at_phase(self, phase: np.ndarray | float, roles: Sequence[str]) -> np.ndarray:
        """Joint angles [rad], shape (len(phase), n_joints), at gait phases ωt [rad]."""
        a = np.asarray(self.amplitudes)[None]
        return (a * np.sin(self._argument(phase, roles))).sum(axis=1)

    def velocities_at_phase(self, phase: np.ndarray | float, roles: Sequence[str]) -> np.ndarray:
        r"""Joint velocities [rad/s], shape (len(phase), n_joints), at gait phases ωt [rad]:
        :math:`\dot q_j = \omega \sum_k k\, a_{kj} \cos(\cdot)`."""
        k = np.arange(1, len(self.amplitudes) + 1, dtype=float)
        ka = (k[:, None] * np.asarray(self.amplitudes))[None]
        return self.omega * (ka * np.cos(self._argument(phase, roles))).sum(axis=1)

    def peak_speed(self) -> float:
        r"""Largest commanded joint speed :math:`\max_j \max_\varphi |\dot q_j|` [rad/s],
        exact (no sampling).

        Per joint, :math:`|\dot q_j|` peaks where its derivative
        :math:`-\omega \sum_k k^2 a_{kj} \sin(k\varphi + \psi_{kj})` vanishes. With
        :math:`z = e^{i\varphi}` that derivative times :math:`2i z^K` is a polynomial of
        degree 2K in z, whose roots on the unit circle are the critical phases: the peak is
        the largest :math:`|\dot q_j|` at the roots' angles.
        """
        a, psi = np.asarray(self.amplitudes), np.asarray(self.phases)
        K = len(a)
        k = np.arange(1, K + 1)
        peak = 0.0
        for j in range(self.n_joints):
            w = k**2 * a[:, j]
            if not w.any():
                continue  # a joint that does not move
            coefficients = np.zeros(2 * K + 1, dtype=complex)  # highest power z^{2K} first
            coefficients[K - k] = -w * np.exp(1j * psi[:, j])  # z^{K+k}
            coefficients[K + k] = w * np.exp(-1j * psi[:, j])  # z^{K-k}
            phases = np.angle(np.roots(coefficients))
            rate = (k * a[:, j] * np.cos(np.outer(phases, k) + psi[:, j])).sum(axis=1)
            peak = max(peak, float(np.abs(rate).max()))
        return self.omega * peak

    @classmethod
    def fit(cls, gait: _PhaseGait, roles: Sequence[str]) -> JointWaves:
        """The harmonics of ``gait`` (anything with ``angles_at_phase`` and ``period``),
        its phase offset included (φ0 of the result is 0).

        Raises:
            InvalidValue: The gait is not a zero-mean sum of harmonics below
                FIT_SAMPLES / 2 (reconstruction error above FIT_ATOL).
        """
        phases = 2.0 * math.pi * np.arange(FIT_SAMPLES) / FIT_SAMPLES
        q = np.asarray(gait.angles_at_phase(phases, roles), dtype=float)
        # q = a sin(kφ + ψ) has the DFT coefficient X_k = M a e^{iψ} / (2i)
        c = 2j * np.fft.rfft(q, axis=0)[1 : FIT_SAMPLES // 2] / FIT_SAMPLES
        kept = np.flatnonzero(np.abs(c).max(axis=1) > NEGLIGIBLE)
        c = c[: kept[-1] + 1] if len(kept) else c[:1]
        waves = cls(
            tuple(map(tuple, np.abs(c).tolist())),
            tuple(map(tuple, np.angle(c).tolist())),
            float(gait.period),
        )
        check = np.linspace(0.0, 2.0 * math.pi, 4 * FIT_SAMPLES + 1)
        error = float(
            np.abs(waves.angles_at_phase(check, roles) - gait.angles_at_phase(check, roles)).max()
        )
        if error > FIT_ATOL:
            raise InvalidValue("gait", gait, f"is no sum of harmonics (fit off by {error:.2g} rad)")
        return waves

    def to_dict(self) -> dict[str, Any]:
        """Plain data for JSON: ``amplitudes_rad`` and ``phases_rad`` (K × n), ``period_s``."""
        return {
            "amplitudes_rad": [list(row) for row in self.amplitudes],
            "phases_rad": [list(row) for row in self.phases],
            "period_s": self.period,
        }

    @classmethod
    def from_dict(cls, data: object) -> JointWaves:
        """The inverse of :meth:`to_dict`, checked as :data:`TABLE` declares (``period_s``
        may be absent: :data:`reduced.gait.DEFAULT_PERIOD`); an
        :class:`~reduced.errors.InvalidField` naming ``joint_waves.<key>`` otherwise."""
        return cls.from_table(check(TABLE, data, path="joint_waves"))

    @classmethod
    def from_table(cls, values: dict[str, Any]) -> JointWaves:
        """The waves of values :data:`TABLE` has checked."""
        return cls(values["amplitudes_rad"], values["phases_rad"], values["period_s"])


TABLE = Table(
    {
        "amplitudes_rad": HARMONICS,
        "phases_rad": HARMONICS,
        "period_s": Opt(JointWaves._parameter_constraints["period"], DEFAULT_PERIOD),
    },
    rules=(_some("amplitudes_rad"),),
)  # JointWaves.to_dict's layout: the ``joint_waves`` of gait.json

GAIT_FILE = Table(
    {
        "family": Text(nonempty=True),
        "A_star_rad": Number(ge=0, unit="rad"),
        "xi": Number(),
        "period_s": Opt(Number(gt=0, unit="s"), DEFAULT_PERIOD),
        "joint_waves": TABLE,
        "leg_cm": Number(ge=0, unit="cm"),
        "urdf_sha256": Opt(Text(nonempty=True), MISSING),
        "robot_sha256": Opt(Text(nonempty=True), MISSING),  # its name before 0.3.0
    },
    extra="keep",  # the optimum's other fields: for a person, a trial does not need them
    rules=(
        Rule(
            "urdf_sha256",
            lambda v, _: "urdf_sha256" in v or "robot_sha256" in v,
            "is missing (and so is robot_sha256, its name before 0.3.0)",
        ),
    ),
)  # gait.json, which optimal-gait writes (optimize.schedule) and validate run --gait plays


def read_gait_file(path: str | Path) -> dict[str, Any]:
    """The ``gait.json`` that ``optimal-gait`` wrote (``path``, or ``path/gait.json`` when
    ``path`` is a folder), checked as :data:`GAIT_FILE` declares.

    Returns:
        Its fields, with ``joint_waves`` as :class:`JointWaves`, ``urdf_sha256`` the digest
        of the robot it was made for (from ``robot_sha256`` in a file of 0.2.0, which has
        only that name) and ``file`` the file read.

    Raises:
        InvalidField: The file cannot be read, is not JSON, or a field is missing or wrong
            (one line naming the file and the field).
    """
    file = Path(path) / "gait.json" if Path(path).is_dir() else Path(path)
    record = read_json(file, GAIT_FILE)
    record["urdf_sha256"] = record.get("urdf_sha256", record.get("robot_sha256"))
    record["joint_waves"] = JointWaves.from_table(record["joint_waves"])
    record["file"] = str(file)
    return record
