"""A job carries its robot as a reference: small, rebuilt once per process, checked by digest."""

from __future__ import annotations

import pickle
from dataclasses import replace

import numpy as np
import pytest

from reduced.errors import InvalidRobot
from reduced.model.morphology import Morphology
from reduced.model.robot import RobotModel
from reduced.protocol import STANDARD, Cell
from reduced.run import job as job_module
from reduced.run.job import Job, RobotRef, RunContext


def test_a_generated_robot_travels_as_its_morphology(legged: RobotModel) -> None:
    """The reference of the reference robot holds its morphology, not its URDF, and pickles
    to a small fraction of the URDF text."""
    ref = RobotRef.of(legged)
    assert ref.morphology == legged.morphology and ref.urdf is None
    assert len(pickle.dumps(ref)) < len(legged.urdf) / 4


def test_a_rebuilt_robot_is_the_same_robot(legged: RobotModel, robots: object, tmp_path) -> None:
    """In a fresh process (no robot built yet) the reference rebuilds a robot with the same
    digest, masses and joints, for a generated robot and for a user's URDF."""
    snake_file = tmp_path / "snake.urdf"
    snake_file.write_text(robots.snake_urdf())
    snake = RobotModel.from_urdf(snake_file)
    for model in (legged, snake):
        ref = pickle.loads(pickle.dumps(RobotRef.of(model)))
        job_module._BUILT.clear()
        built = ref.model()
        assert built.urdf_sha256 == model.urdf_sha256
        assert built.joint_names == model.joint_names and built.roles == model.roles
        np.testing.assert_array_equal(built.link_masses, model.link_masses)
        assert ref.model() is built  # built once per process


def test_a_reference_that_rebuilds_another_robot_is_refused(legged: RobotModel) -> None:
    """A digest that the morphology does not give (the robot changed since the job was made)
    is an InvalidRobot, not a trial of another robot."""
    ref = replace(RobotRef.of(legged), urdf_sha256="0" * 64)
    with pytest.raises(InvalidRobot, match="0000"):
        ref.model()


def test_a_job_pickles_and_compares_by_value(legged: RobotModel) -> None:
    """Two jobs of the same robot, cells and protocol are equal, also after a round trip."""
    cell = Cell.two_wave(11.0, 0.5, 0.3)
    a = Job(RobotRef.of(legged), (cell,), STANDARD, None)
    assert pickle.loads(pickle.dumps(a)) == a == Job(RobotRef.of(legged), (cell,))
    assert RunContext() == RunContext(engine=object())  # the engine is not part of the value
    assert Morphology.reference(11.0) == legged.morphology
