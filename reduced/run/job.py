"""The one shape of a job, whichever side runs it, and the one context a run is given.

A :class:`Job` is (robot reference, cell or cells, protocol, config): everything one unit of
independent work depends on, picklable and small, so an engine (:mod:`reduced.run.engine`)
may run it in any process or on any machine and get the same result. Its robot travels as a
:class:`RobotRef` — the digest of its URDF text and what rebuilds it (a generated robot's
:class:`~reduced.model.morphology.Morphology`, or a user's normal-form URDF text with its joint
roles) — never as a pickled Pinocchio model; a worker builds each robot once
(:meth:`RobotRef.model`) and checks that it is the robot the digest names. ``config`` is the
side's own settings: the simulator's for a PyBullet trial, the rollout's for a quasi-static
chunk of cells, an axis and its values for a margin search.

A :class:`RunContext` holds what a run is given besides its work — the engine, whether to show
progress, whether gaits faster than the servos may run — and every function that runs jobs
takes it by keyword (``run=``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Generic, TypeVar

from reduced.errors import InvalidRobot
from reduced.model.morphology import Morphology
from reduced.protocol import STANDARD, Cell, Protocol

if TYPE_CHECKING:
    from reduced.model.robot import RobotModel
    from reduced.run.engine import Engine

C = TypeVar("C")

_BUILT: dict[str, RobotModel] = {}  # this process's robots by digest (a worker builds each once)


@dataclass(frozen=True)
class RobotRef:
    """A robot as a job carries it.

    Attributes:
        urdf_sha256: SHA-256 of its URDF text (:attr:`reduced.model.robot.RobotModel.urdf_sha256`).
        morphology: A generated robot's morphology (its URDF is written again), or ``None``.
        urdf: A user's robot: its normal-form URDF text (``None`` for a generated robot).
        roles: A user's robot: (joint name, role) of every spine joint.
        base_link: A user's robot: its head link.
    """

    urdf_sha256: str
    morphology: Morphology | None = None
    urdf: str | None = None
    roles: tuple[tuple[str, str], ...] = ()
    base_link: str = ""

    @classmethod
    def of(cls, model: RobotModel) -> RobotRef:
        """The reference of ``model`` (it is also this process's built robot of that digest)."""
        _BUILT.setdefault(model.urdf_sha256, model)
        if model.morphology is not None:
            return cls(model.urdf_sha256, morphology=model.morphology)
        roles = tuple(zip(model.joint_names, model.roles, strict=True))
        return cls(model.urdf_sha256, urdf=model.urdf, roles=roles, base_link=model.chain.base_link)

    def model(self) -> RobotModel:
        """The robot, built once per process; :class:`~reduced.errors.InvalidRobot` if what
        rebuilds it is not the robot of the digest (a changed morphology or URDF writer)."""
        from reduced.model.robot import RobotModel

        built = _BUILT.get(self.urdf_sha256)
        if built is None:
            if self.morphology is not None:
                built = RobotModel.from_morphology(self.morphology)
            else:
                built = RobotModel.from_urdf_text(self.urdf, dict(self.roles), self.base_link)
            if built.urdf_sha256 != self.urdf_sha256:
                raise InvalidRobot(
                    "job", f"its robot rebuilds as {built.urdf_sha256[:12]}…, not the "
                    f"{self.urdf_sha256[:12]}… it was made for"
                )  # fmt: skip
            _BUILT[self.urdf_sha256] = built
        return built


@dataclass(frozen=True)
class Job(Generic[C]):
    """One unit of independent work (module docstring).

    Attributes:
        robot: The robot.
        cells: The cells it runs (one for a trial or a margin, a chunk for the rollout).
        protocol: How they are run (trials, cycles, seeds, perturbations, period, conventions).
        config: The side's own settings.
    """

    robot: RobotRef
    cells: tuple[Cell, ...]
    protocol: Protocol = STANDARD
    config: C | None = None


@dataclass(frozen=True)
class RunContext:
    """What a run is given besides its jobs.

    Attributes:
        engine: Where the jobs run (``None``: one after another in this process).
        quiet: No progress bar (it is shown on stderr, and only when that is a terminal).
        allow_overspeed: Run gaits whose peak commanded joint speed exceeds the servos'
            no-load speed (warned about and marked) instead of refusing them.
    """

    engine: Engine | None = field(default=None, compare=False)
    quiet: bool = True
    allow_overspeed: bool = False
